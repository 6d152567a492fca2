// `choreo live --model M --osc-out HOST:PORT [--layout aitoolbox|vmc|ram] [--fps F]
// [--osc-in [HOST:]PORT] [--prompt TAKE] [--input-osc [HOST:]PORT --input-layout L --partner]`:
// generates endlessly and streams one OSC bundle per frame until Ctrl-C / SIGTERM
// (src/live/live_stream.h; a performer's pose stream src/live/live_input.h; docs/live.md).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <optional>

#include "cli/commands.h"
#include "cli/flag_errors.h"
#include "edit/foot_contacts.h"
#include "generate/sampling_controls.h"
#include "live/generation_threads.h"
#include "live/live_control.h"
#include "live/live_input.h"
#include "live/live_stream.h"
#include "live/partner_live.h"
#include "motion/atomic_file.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

namespace {

// SIGINT and SIGTERM are blocked in the threads started from here on and taken with
// sigtimedwait, so that neither interrupts a send half-way and the stream always stops through
// stop(). Threads that libraries started earlier (OpenBLAS's pool) do not block them: a handler
// catches a signal delivered there, so that it cannot kill the process either.
volatile std::sig_atomic_t caught_signal = 0;

extern "C" void remember_signal(int sig) { caught_signal = sig; }

class StopSignals {
 public:
  StopSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    struct sigaction action {};
    action.sa_handler = remember_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
    pthread_sigmask(SIG_BLOCK, &set_, &previous_mask_);
  }
  ~StopSignals() {
    pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  // The signal received within `seconds`, 0 for none.
  int wait(double seconds) {
    timespec t{time_t(seconds), long((seconds - double(time_t(seconds))) * 1e9)};
    const int sig = sigtimedwait(&set_, nullptr, &t);
    if (sig > 0) return sig;
    return caught_signal;
  }

 private:
  sigset_t set_{}, previous_mask_{};
  struct sigaction previous_int_ {}, previous_term_ {};
};

// A duet partner model live: frame by frame against the performer (live/partner_live.h).
template <typename Args>
void run_partner_live(const Args& a, const LiveStreamOptions& o, const OscEndpoint& out,
                      const std::optional<OscEndpoint>& input_at, OscLayout input_layout,
                      StopSignals& signals) {
  if (!input_at || !a.partner)
    throw_bad_argument(a.model + " is a duet partner model: it answers a performer, with --input-osc PORT "
                                 "--partner");
  for (const auto& [given, flag] : {std::pair{!a.prompt.empty(), "--prompt"}, {!a.joints.empty(), "--joints"},
                                    {a.clean_feet, "--clean-feet"}, {a.rig != "source", "--rig"},
                                    {bool(a.sigma), "--sigma"}, {bool(a.temperature), "--temperature"},
                                    {!a.osc_in.empty(), "--osc-in"}})
    if (given) throw_bad_argument(fmt::format("{} does not apply to a duet partner model", flag));
  const DuetRole made = a.role.empty() ? DuetRole::Follow : parse_duet_role(a.role);
  const PartnerModel model = PartnerModel::load(a.model);
  PartnerLiveOptions p;
  p.layout = o.layout;
  p.convention = o.convention;
  p.fps = o.fps;
  p.performer = other_role(made);
  p.actor = o.actor;
  p.log = o.log;
  auto input = std::make_shared<LiveInput>(*input_at, "--input-osc", input_layout, default_convention(input_layout),
                                           model.meta().shape(p.performer), o.log);
  PartnerLive live(model, input, out, p);
  live.start();
  fmt::print("streaming the {} of the performer from {}:{} ({} layout) to {} ({} layout, {:g} fps); the "
             "duet partner '{}'; Ctrl-C to stop\n",
             to_string(made), input_at->host, input->port(), to_string(input_layout), out.text(),
             to_string(p.layout), live.fps(), a.model);
  std::fflush(stdout);
  const auto began = std::chrono::steady_clock::now();
  int sig = 0;
  while (!sig) {
    double wait = 0.2;
    if (a.seconds > 0) {
      const double left = a.seconds - std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
      if (left <= 0) break;
      wait = std::min(wait, left);
    }
    sig = signals.wait(wait);
  }
  live.stop();
  const PartnerLiveStats s = live.stats();
  fmt::print("stopped{}: {} bundles sent, {} dropped, {} send errors; {} partner frames, {:.3f} ms each "
             "(max {:.3f}); {} poses received, {} ignored, {} ticks waiting for the first\n",
             sig ? fmt::format(" by {}", sig == SIGINT ? "SIGINT" : "SIGTERM") : "", s.frames_sent, s.dropped,
             s.send_errors, s.partner_frames, s.mean_step_ms, s.max_step_ms, input->stats().frames,
             input->stats().ignored, s.waiting);
}

}  // namespace

void register_live(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "live", "Generate endlessly and stream one OSC bundle per frame (TouchDesigner, Max, Unity, "
              "Blender: docs/live.md) until Ctrl-C");
  struct Args {
    std::string model, prompt, osc_out, osc_in, layout = "aitoolbox", units, up, actor = "choreo";
    std::string input_osc, input_layout = "aitoolbox", rig = "source", rig_map;
    bool partner = false, clean_feet = false;
    std::string role;  // a duet partner model: the role it makes
    int start = 0;
    double fps = 0, seconds = 0;
    std::optional<float> sigma, temperature;
    std::string joints;
    uint64_t seed = 0;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--model", args->model, "A rnn or seq-vae model file, or a duet partner (with --partner)")->required();
  cmd->add_option("--osc-out", args->osc_out, "Where to send: HOST:PORT, e.g. 127.0.0.1:9000")
      ->required();
  cmd->add_option("--layout", args->layout, "OSC addresses: aitoolbox, vmc or ram")
      ->capture_default_str();
  cmd->add_option("--prompt", args->prompt, "A take to continue from (RNN) or to vary (VAE)");
  cmd->add_option("--start", args->start, "First frame of the prompt used")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--fps", args->fps, "Bundles per second (0 = the model's fps)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--osc-in", args->osc_in,
                  "Listen for /choreo/... control messages on PORT (127.0.0.1) or HOST:PORT "
                  "(0.0.0.0:PORT for a controller on another machine; port 0 picks a free one)");
  cmd->add_option("--input-osc", args->input_osc,
                  "Read a performer's pose stream on PORT (127.0.0.1) or HOST:PORT: "
                  "/choreo/respond continues from it");
  cmd->add_option("--input-layout", args->input_layout,
                  "The pose stream's OSC addresses: aitoolbox or vmc")
      ->capture_default_str();
  cmd->add_flag("--partner", args->partner,
                "Answer the performer (needs --input-osc): a duet partner model (choreo train duet) "
                "dances the other role frame by frame; a solo model answers every phrase, one "
                "phrase behind");
  cmd->add_option("--role", args->role,
                  "Duet partner model: the role it dances, follow (default: the performer leads) or lead");
  cmd->add_option("--units", args->units,
                  "The receiver's unit: m, cm or mm (default: cm for aitoolbox and ram, m for vmc)")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  cmd->add_option("--up", args->up, "The receiver's up axis: y or z (default: y)")
      ->check(CLI::IsMember({"y", "z"}));
  cmd->add_option("--sigma", args->sigma,
                  "Starting σ (RNN: scale of the sampled Gaussian, default the model's own; VAE: "
                  "latent noise, default 1)");
  cmd->add_option("--temperature", args->temperature,
                  "Starting temperature of the RNN's component pick (default 0.1)");
  cmd->add_option("--joints", args->joints,
                  "σ for this body region only (arms, left-arm, legs, head, upper ... or joint "
                  "names; see `choreo fill --help`); the rest moves at the default σ. "
                  "/choreo/joints s changes it while streaming");
  cmd->add_option("--seed", args->seed, "Seed of the generated dance")->capture_default_str();
  cmd->add_option("--actor", args->actor, "The performer's name in ram's /ram/skeleton")
      ->capture_default_str();
  cmd->add_option("--rig", args->rig,
                  "Joint names and T-pose rest the receiver's avatar has: source (the model's), "
                  "mixamo, vrm or ue5; with --layout vmc, vrm sends Unity's humanoid bone names")
      ->capture_default_str()
      ->check(CLI::IsMember({"source", "mixamo", "vrm", "ue5"}));
  cmd->add_option("--rig-map", args->rig_map,
                  "With --rig: a JSON file mapping the model's joints to rig bones")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--clean-feet", args->clean_feet,
                "Keep planted feet planted: a foot that stands is held where it is, the leg by "
                "two-bone IK, and let go with a ramp when it lifts (frame by frame: see "
                "docs/live.md); needs a model with legs");
  cmd->add_option("--seconds", args->seconds, "Stop after this many seconds (0 = run until Ctrl-C)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->callback([args] {
    // Everything that can be wrong with the flags fails here, before a model loads.
    LiveStreamOptions o;
    o.layout =
        naming_flags({{"layout", "--layout"}}, [&] { return parse_osc_layout(args->layout); });
    const OscEndpoint out = parse_osc_endpoint(args->osc_out, "--osc-out");
    std::optional<OscEndpoint> control;
    if (!args->osc_in.empty())
      control = parse_osc_endpoint(args->osc_in, "--osc-in", "127.0.0.1", /*allow_any_port=*/true);
    std::optional<OscEndpoint> input_at;
    OscLayout input_layout = OscLayout::AiToolbox;
    if (!args->input_osc.empty()) {
      input_at = parse_osc_endpoint(args->input_osc, "--input-osc", "127.0.0.1", /*allow_any_port=*/true);
      input_layout = naming_flags({{"input layout", "--input-layout"}},
                                  [&] { return parse_input_layout(args->input_layout); });
    }
    if (args->partner && !input_at)
      throw_bad_argument("--partner needs --input-osc PORT: the performer to answer");
    o.partner = args->partner;
    o.convention = default_convention(o.layout);
    if (!args->units.empty()) o.convention.unit = parse_unit(args->units);
    if (!args->up.empty()) o.convention.up = parse_up_axis(args->up);
    o.fps = args->fps;
    o.actor = args->actor;
    o.controls.sigma = args->sigma;
    o.controls.temperature = args->temperature;
    o.controls.seed = args->seed;
    o.log = [](const std::string& line) { std::fprintf(stderr, "choreo live: %s\n", line.c_str()); };
    if (o.controls.sigma) check_control(kSigma, *o.controls.sigma);
    if (o.controls.temperature) check_control(kTemperature, *o.controls.temperature);

    StopSignals signals;  // before the model loads: every thread started after inherits it
    set_generation_threads(1);
    if (is_partner_model_file(args->model)) return run_partner_live(*args, o, out, input_at, input_layout, signals);
    if (!args->role.empty()) throw_bad_argument("--role applies to a duet partner model only");
    auto model = std::make_shared<const Model>(Model::load(args->model, "cpu"));
    if (!args->joints.empty() && args->joints != "all") {
      resolve_region(model->like(), args->joints);  // an unknown region is an error here
      o.controls.joints = args->joints;
    }
    const Rig rig = parse_rig(args->rig);
    if (rig != Rig::Source) {
      auto on_rig = std::make_shared<LiveRig>();
      on_rig->map = find_rig_map(model->like(), rig,
                                 args->rig_map.empty() ? std::string() : read_file(args->rig_map),
                                 args->model, args->rig_map);
      on_rig->unity_names = o.layout == OscLayout::Vmc && rig == Rig::Vrm;
      o.rig = on_rig;
    } else if (!args->rig_map.empty()) {
      throw_bad_argument("--rig-map needs --rig mixamo, vrm or ue5 (the rig the map names bones of)");
    }
    if (args->clean_feet) legs_of(model->like(), args->model);  // a clear error before streaming
    o.clean_feet = args->clean_feet;
    std::optional<Motion> prompt;
    if (!args->prompt.empty()) {
      ReadOptions read;
      read.fps = model->like().fps;
      prompt = read_motion(args->prompt, read);
    }
    std::shared_ptr<LiveInput> input;
    if (input_at) {
      input = std::make_shared<LiveInput>(*input_at, "--input-osc", input_layout,
                                          default_convention(input_layout), model->like(), o.log);
      o.input = input;
    }
    LiveStream stream(model, std::move(prompt), args->start, out, o);
    std::unique_ptr<LiveControlServer> server;
    if (control) server = std::make_unique<LiveControlServer>(*control, "--osc-in", stream);
    stream.start();
    const LiveStats first = stream.stats();
    fmt::print("streaming {} model '{}' to {} ({} layout, {} fps){}{}; Ctrl-C to stop\n", first.model,
               args->model, out.text(), to_string(o.layout), first.stream_fps,
               server ? fmt::format(", control on {}:{}", control->host, server->port()) : "",
               input ? fmt::format(", {} from {}:{} ({} layout)", o.partner ? "partnering" : "input",
                                   input_at->host, input->port(), to_string(input_layout))
                     : "");
    std::fflush(stdout);
    const auto began = std::chrono::steady_clock::now();
    int sig = 0;
    while (!sig) {
      double wait = 0.2;
      if (args->seconds > 0) {
        const double left = args->seconds -
            std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
        if (left <= 0) break;
        wait = std::min(wait, left);
      }
      sig = signals.wait(wait);
    }
    server.reset();
    stream.stop();
    const LiveStats s = stream.stats();
    fmt::print("stopped{}: {} bundles sent, {} dropped, {} starved, {} send errors, {} control "
               "messages ignored{}\n",
               sig ? fmt::format(" by {}", sig == SIGINT ? "SIGINT" : "SIGTERM") : "",
               s.frames_sent, s.dropped, s.starved, s.send_errors, s.ignored_controls,
               input ? fmt::format("; {} poses received, {} ignored, {} responses",
                                   input->stats().frames, input->stats().ignored, s.responses)
                     : "");
  });
}

}  // namespace choreo::cli
