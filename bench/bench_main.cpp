// choreo-bench: builds the subcommand tree and maps errors to the same exit codes as `choreo`.
#include <cstdio>
#include <exception>

#include "bench_commands.h"
#include "cli/exit_codes.h"
#include "motion/error.h"

int main(int argc, char** argv) {
  using namespace choreo::cli;
  CLI::App app{"choreo-bench: in-process, single-threaded throughput of choreo's data layer.\n"
               "Each subcommand prints one JSON line; see docs/benchmarks.md."};
  app.require_subcommand(1);
  choreo::bench::register_ingest(app);
  choreo::bench::register_write(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadArgument;
  } catch (const choreo::Error& e) {
    std::fprintf(stderr, "choreo-bench: error: %s\n", e.what());
    return exit_code_for(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "choreo-bench: internal error: %s\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}
