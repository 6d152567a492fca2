// Each choreo-bench subcommand registers itself on the app; results are printed as one JSON
// line on stdout so that scripts (bench/run_ingest.sh) can compare runs.
#pragma once

#include <CLI/CLI.hpp>

namespace choreo::bench {

void register_ingest(CLI::App& app);
void register_write(CLI::App& app);

}  // namespace choreo::bench
