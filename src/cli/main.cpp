// The `choreo` executable: builds the subcommand tree, runs it, and maps errors to exit codes.
#include <cstdio>
#include <exception>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "models/model_file.h"  // kChoreoVersion, the one version
#include "motion/error.h"

int main(int argc, char** argv) {
  using namespace choreo::cli;
  CLI::App app{
      "choreo: learn a dancer's movement from motion capture and generate new choreography.\n"
      "Run `choreo SUBCOMMAND --help` for the flags of each subcommand."};
  app.set_version_flag("--version", std::string("choreo ") + choreo::kChoreoVersion);
  app.require_subcommand(1);
  app.get_formatter()->column_width(36);

  register_inspect(app);
  register_convert(app);
  register_train(app);
  register_info(app);
  register_eval(app);
  register_generate(app);
  register_sample(app);
  register_vary(app);
  register_fill(app);
  register_latent(app);
  register_eval_motion(app);
  register_duet(app);
  register_export(app);
  register_render(app);
  register_studio(app);
  register_live(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadArgument;
  } catch (const choreo::Error& e) {
    std::fprintf(stderr, "choreo: error: %s\n", e.what());
    return exit_code_for(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "choreo: internal error: %s\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}
