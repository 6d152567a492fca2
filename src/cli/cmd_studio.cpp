// `choreo studio`: opens (or creates) a workspace and serves the browser app over it until
// Ctrl-C. With --check it only verifies the workspace and lists what is dangling; a start
// (and --check --repair) first tidies what a killed studio left.
#include <fmt/format.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <cstdlib>
#include <thread>

#include "cli/commands.h"
#include "motion/error.h"
#include "studio/server.h"
#include "studio/workspace.h"

namespace choreo::cli {

namespace {

int g_stop_pipe[2] = {-1, -1};  // written by the SIGINT/SIGTERM handler, read by the waiter

struct StudioArgs {
  std::string workspace = "choreo-workspace";
  std::string host = "127.0.0.1";
  int port = 8765;
  bool check = false;
  bool repair = false;
  std::string open_browser = "auto";
  bool log = false;
};

void print_recovery(const std::vector<std::string>& actions) {
  for (const auto& a : actions) fmt::print("recovered: {}\n", a);
}

// Exit 0 when the catalogue is consistent, even with leftovers: what a kill leaves (a file
// without its row) loses nothing and is tidied by --repair or the next `choreo studio`.
void run_check(const std::string& dir, bool repair) {
  auto ws = Workspace::open(dir, /*create=*/false);
  if (repair) {
    ws->lock_for_serving();
    print_recovery(ws->recover());
  }
  const CheckReport report = ws->check();
  fmt::print("{}: {} takes, {} models\n", ws->root(), report.takes, report.models);
  if (report.serving_pid > 0 && !repair)
    fmt::print("note: a studio (pid {}) is serving this workspace; files it is writing show as "
               "leftovers\n", report.serving_pid);
  for (const auto& p : report.problems) fmt::print("  problem: {}\n", p);
  for (const auto& l : report.leftovers) fmt::print("  leftover: {}\n", l);
  if (!report.ok())
    throw Error(ErrorKind::BadInput,
                fmt::format("{}: {} problem{} found", ws->root(), report.problems.size(),
                            report.problems.size() == 1 ? "" : "s"));
  if (!report.leftovers.empty())
    fmt::print("ok: the catalogue is consistent; {} leftover{} of interrupted writes (run "
               "`choreo studio --check --repair --workspace {}` to tidy them)\n",
               report.leftovers.size(), report.leftovers.size() == 1 ? "" : "s", dir);
  else
    fmt::print("ok\n");
}

void maybe_open_browser(const std::string& mode, const std::string& url) {
  if (mode == "no") return;
  const bool desktop = std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY");
  if (mode == "auto" && !desktop) return;
  // Detached, output discarded: a missing xdg-open must not stop the server.
  const std::string cmd = "xdg-open '" + url + "' >/dev/null 2>&1 &";
  if (std::system(cmd.c_str()) != 0) fmt::print(stderr, "could not open a browser; open {}\n", url);
}

void run_studio(const StudioArgs& args) {
  auto ws = Workspace::open(args.workspace, /*create=*/true);
  ws->lock_for_serving();
  print_recovery(ws->recover());  // after a kill -9: nothing is lost, the catalogue is tidied
  StudioOptions options;
  options.host = args.host;
  options.port = args.port;
  options.log_requests = args.log;
  if (!is_loopback_host(args.host)) options.token = random_token();

  // Ctrl-C / SIGTERM may land on any thread, also ones that libraries started before this
  // function (OpenBLAS's workers), so masking them here is not enough: the handler only writes
  // a byte to a pipe, and the waiter below stops the server (which may not be called from a
  // signal handler). The server then stops training jobs at a checkpoint before exiting.
  if (::pipe2(g_stop_pipe, O_CLOEXEC) != 0) throw_io("choreo studio", "cannot create a pipe");
  struct sigaction on_stop {};
  on_stop.sa_handler = [](int) {
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = ::write(g_stop_pipe[1], &byte, 1);
  };
  sigemptyset(&on_stop.sa_mask);
  on_stop.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &on_stop, nullptr);
  ::sigaction(SIGTERM, &on_stop, nullptr);

  StudioServer server(*ws, options);
  const int port = server.bind();
  (void)port;
  fmt::print("choreo studio: workspace {}\n", ws->root());
  if (!server.serving_front_end())
    fmt::print(
        "note: the browser app is not built (web/dist is missing); run the setup command "
        "or `npm ci --prefix web && npm run build --prefix web`\n");
  if (!options.token.empty())
    fmt::print("access token (required off loopback): {}\n", options.token);
  fmt::print("open {}\n", server.url());
  std::fflush(stdout);
  maybe_open_browser(args.open_browser, server.url());

  std::thread waiter([&server] {
    char byte = 0;
    while (::read(g_stop_pipe[0], &byte, 1) < 0 && errno == EINTR) {
    }
    server.stop();
  });
  server.listen();
  // listen() also returns when the socket fails; wake the waiter so it can be joined.
  const char byte = 0;
  [[maybe_unused]] const ssize_t n = ::write(g_stop_pipe[1], &byte, 1);
  waiter.join();
  fmt::print("choreo studio: stopped\n");
}

}  // namespace

void register_studio(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "studio", "Serve the browser studio over a workspace folder (created on first run)");
  auto args = std::make_shared<StudioArgs>();
  cmd->add_option("--workspace", args->workspace, "Workspace folder (takes, models, catalogue)")
      ->capture_default_str();
  cmd->add_option("--port", args->port, "TCP port (0 = any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--host", args->host,
                  "Address to listen on; anything but loopback requires the printed access token")
      ->capture_default_str();
  cmd->add_flag("--check", args->check,
                "Verify the workspace (rows without files, files without rows) and exit");
  cmd->add_flag("--repair", args->repair,
                "With --check: tidy what an interrupted studio left (temporary files removed, "
                "files without rows moved to lost+found/, interrupted jobs marked)")
      ->needs("--check");
  cmd->add_option("--open-browser", args->open_browser, "Open the page in a browser: yes, no, auto")
      ->check(CLI::IsMember({"yes", "no", "auto"}))
      ->capture_default_str();
  cmd->add_flag("--log", args->log, "Print one line per request on stderr");
  cmd->callback([args] {
    if (args->check)
      run_check(args->workspace, args->repair);
    else
      run_studio(*args);
  });
}

}  // namespace choreo::cli
