// Each subcommand lives in its own cmd_*.cpp and registers itself on the app here. A command's
// callback only parses flags and calls the library; errors are thrown as choreo::Error and
// turned into exit codes by main.
#pragma once

#include <CLI/CLI.hpp>

namespace choreo::cli {

void register_inspect(CLI::App& app);
void register_convert(CLI::App& app);

void register_studio(CLI::App& app);
void register_train(CLI::App& app);
void register_info(CLI::App& app);
void register_eval(CLI::App& app);

// Generation and its measures (docs/generation.md).
void register_generate(CLI::App& app);
void register_sample(CLI::App& app);
void register_vary(CLI::App& app);
void register_fill(CLI::App& app);
void register_latent(CLI::App& app);
void register_eval_motion(CLI::App& app);

// Couples: duet takes and the partner model (docs/duets.md).
void register_duet(CLI::App& app);

// Taking motion back to other tools (docs/export.md).
void register_export(CLI::App& app);
void register_render(CLI::App& app);

// Streaming generated dance over OSC (docs/live.md).
void register_live(CLI::App& app);

}  // namespace choreo::cli
