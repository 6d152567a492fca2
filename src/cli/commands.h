// Each subcommand lives in its own cmd_*.cpp and registers itself on the app here. A command's
// callback only parses flags and calls the library; errors are thrown as choreo::Error and
// turned into exit codes by main.
#pragma once

#include <CLI/CLI.hpp>

namespace choreo::cli {

void register_inspect(CLI::App& app);
void register_convert(CLI::App& app);

}  // namespace choreo::cli
