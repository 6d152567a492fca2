// `choreo fill --model M --input TAKE --gap S:E [--gap ...] [--joints GROUP|NAME,...] [--keys FILE]
// [--path FILE.csv] [--count K] [--seed N] --out OUT`: directed generation (src/generate/fill.h).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>

#include "cli/character_flags.h"
#include "cli/commands.h"
#include "cli/output_flags.h"
#include "cli/read_flags.h"
#include "generate/fill.h"
#include "generate/sampling_controls.h"
#include "generate/take_output.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

namespace {

const char* kFillFooter = R"(Gaps: S:E makes frames S to E-1 anew (frames, or seconds: 4s:6s); give --gap again for
more. Everything outside the gaps is the input's, exactly.

Body regions (--joints, also on vary): a comma-separated list of groups and joint names.
  arms, left-arm, right-arm   the upper arm outward (a rig's Shoulder/Collar stays torso)
  legs, left-leg, right-leg   the thigh outward
  head                        the neck and the head
  torso                       hips, spine, chest, collars
  upper, lower                above the hips (arms, head, spine, collars); the legs and hips
  all                         every point
A joint name selects it and every joint below it (e.g. --joints lShldr). Only the region is
made anew; every other joint keeps the input's motion, and the region hangs from it.

Keys file (--keys): one key per line, '#' starts a comment:
  FRAME_OR_TIME, JOINT [, X, Y, Z]
  60, *                      the input's whole pose at frame 60 is kept (a pinned keyframe)
  2.0s, rHand, 0.4, 1.5, 0.1 the right hand is at (0.4, 1.5, 0.1) at 2.0 s (the input's room and unit)
  2.5s, rHand                the right hand is where the input has it at 2.5 s
Every key lies inside a gap; with --joints a key names a joint of the region.

Path file (--path): rows TIME, X, Z (seconds; the horizontal coordinates: x and z for a Y-up take,
x and y for a Z-up one), an optional header. Inside each gap the body's centre follows it.

Methods: a seq-vae model fits its latent to what is known; an rnn model continues the frames
before each stretch and keeps the best of --candidates rollouts; a pose-ae model walks its
latent space; --method linear or smooth draws straight lines or cross-fades without a model.)";

}  // namespace

void register_fill(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "fill", "Make gaps of a take anew with a model: in-betweening, a segment redone, keys, a "
              "body region, a floor path");
  struct Args {
    std::string model, input, out, format = "npy", device = "cpu", joints, keys, path;
    std::string method = "model";
    std::vector<std::string> gaps;
    FillOptions fill;
    ReadOptions read;
    CharacterFlags character;
    bool clean_feet = false;
  };
  auto args = std::make_shared<Args>();
  cmd->footer(kFillFooter);
  cmd->add_option("--model", args->model, "A seq-vae, rnn or pose-ae model file (not needed with --method linear|smooth)");
  cmd->add_option("--input", args->input, "The take to fill")->required();
  cmd->add_option("--gap", args->gaps, "S:E, frames (or seconds, 4s:6s) made anew; repeat for more gaps")
      ->required()
      ->take_all();
  cmd->add_option("--joints", args->joints,
                  "Make only this body region anew: groups and joint names, comma-separated (see below)");
  cmd->add_option("--keys", args->keys, "A keys file: poses and joint positions the fill passes through (see below)");
  cmd->add_option("--path", args->path, "A CSV of TIME, X, Z: the floor path the body's centre follows in the gaps");
  cmd->add_option("--count", args->fill.count, "Takes to choose from")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", args->fill.seed, "Take k uses seed + k")->capture_default_str();
  cmd->add_option("--method", args->method, "model (the model's own method), linear or smooth (no model)")
      ->capture_default_str()
      ->check(CLI::IsMember({"model", "linear", "smooth"}));
  cmd->add_option("--candidates", args->fill.candidates,
                  "rnn: rollouts tried per take and stretch; the one that meets what comes next best is kept")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--steps", args->fill.steps, "seq-vae: Adam steps on the latent")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--sigma", args->fill.sigma,
                  "seq-vae: how far the choices' starting points spread, in the dancer's latent "
                  "standard deviations (0: every take the same)")
      ->capture_default_str();
  cmd->add_option("--straight", args->fill.straight,
                  "How much the gap's straight line counts beside what is known (0: the model "
                  "alone; 1: as much as a known frame)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--sigma-scale", args->fill.rnn.sigma_scale,
                  "rnn: multiplies the chosen Gaussian's σ (default: a quarter of the model's own, "
                  "fitted when it was trained: a fill is steered, not free)");
  cmd->add_option("--temperature", args->fill.rnn.temperature,
                  "rnn: softmax temperature of the mixture-component pick")
      ->capture_default_str();
  add_take_output_flags(cmd, args->out, args->format, args->device);
  add_rig_flags(cmd, args->character);
  add_clean_feet_flag(cmd, args->clean_feet);
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    const Motion source = read_motion(args->input, args->read);
    FillRequest request;
    for (const std::string& g : args->gaps) request.gaps.push_back(parse_gap(g, source.fps));
    if (!args->joints.empty()) request.joints = resolve_region(source, args->joints);
    if (!args->keys.empty()) {
      request.keys = read_keys(args->keys, source);
      request.keys_file = args->keys;
    }
    if (!args->path.empty()) {
      request.path = read_path(args->path);
      request.path_file = args->path;
    }
    validate_fill_request(request, source);  // before the model loads
    check_control(kSigma, args->fill.sigma);
    check_sampling_controls(args->fill.rnn);
    if (args->clean_feet) require_feet(source, args->input);
    std::vector<Motion> takes;
    if (args->method == "model") {
      if (args->model.empty()) throw_bad_argument("--model is required (or --method linear|smooth draws the gaps without one)");
      const Model model = Model::load(args->model, args->device);
      takes = fill_motion(model, source, request, args->fill);
    } else {
      const Motion drawn = interpolate_motion(
          source, request, args->method == "linear" ? Interpolation::Linear : Interpolation::Smooth);
      takes.assign(size_t(args->fill.count), drawn);
    }
    std::vector<GeneratedTakeRecord> settings;
    nlohmann::json gaps = nlohmann::json::array();
    for (const Gap& g : request.gaps) gaps.push_back({g.start, g.end});
    for (int k = 0; k < int(takes.size()); ++k) {
      GeneratedTakeRecord r;
      r.kind = TakeKind::Fill;
      r.seed = args->fill.seed + uint64_t(k);
      r.source = std::filesystem::absolute(args->input).string();
      r.start = 0;
      if (!args->model.empty()) r.model = std::filesystem::absolute(args->model).string();
      r.extra = {{"method", args->method}, {"gaps", gaps}};
      if (!args->joints.empty()) r.extra["joints"] = args->joints;
      settings.push_back(std::move(r));
    }
    if (args->clean_feet) {
      // Only the gaps are made anew: the frames outside them stay the input's, feet and all.
      std::vector<std::pair<int, int>> spans;
      for (const Gap& g : request.gaps) spans.emplace_back(g.start, g.end);
      clean_takes_feet(takes, settings, args->input, spans);
    }
    const auto paths = write_takes(args->out, args->format, takes, settings,
                             character_options(args->character));
    std::vector<std::string> spans;
    for (const Gap& g : request.gaps) spans.push_back(fmt::format("{}:{}", g.start, g.end));
    fmt::print("{} take(s) of {} frames, gaps {} filled{}: {}\n", takes.size(), source.frames,
               fmt::join(spans, ", "), args->joints.empty() ? "" : " for " + args->joints, paths.front());
  });
}

}  // namespace choreo::cli
