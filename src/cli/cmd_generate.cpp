// `choreo generate --model RNN [--prompt FILE [--start F]] --frames N [--count K] ... --out OUT`:
// new dance from the LSTM+MDN (src/generate/rnn_generate.h), K takes in one batch.
#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "cli/character_flags.h"
#include "cli/commands.h"
#include "cli/output_flags.h"
#include "motion/error.h"
#include "cli/read_flags.h"
#include "duet/duet_take.h"
#include "generate/rnn_generate.h"
#include "generate/take_output.h"
#include "models/partner_model.h"
#include "motion/io.h"

namespace choreo::cli {

namespace {

// `generate --model DUET --partner TAKE --role follow|lead`: the other dancer of TAKE
// (models/partner_model.h), as long as TAKE and in its room.
template <typename Args>
void generate_partner(const Args& a) {
  if (a.partner.empty() || a.role.empty())
    throw_bad_argument(a.model + " is a duet partner model: give --partner TAKE and --role follow|lead "
                                 "(the role to make)");
  const DuetRole role = parse_duet_role(a.role);
  if (!is_partner_model_file(a.model))
    throw_bad_argument(fmt::format("--partner needs a duet partner model (choreo train duet); {} is not one",
                                   a.model));
  if (!a.prompt.empty()) throw_bad_argument("--prompt does not apply to a duet partner; --partner is the input");
  const PartnerModel model = PartnerModel::load(a.model);
  Motion given = read_motion(a.partner, a.read);
  std::string what = a.partner;
  if (is_duet(given)) {
    given = split_duet(given, a.partner).dancer(other_role(role));
    what += fmt::format(" ({})", to_string(other_role(role)));
  }
  if (a.clean_feet) require_feet(model.meta().shape(role), a.model);
  Motion made = model.partner(given, other_role(role), what);
  GeneratedTakeRecord record;
  record.kind = TakeKind::Partner;
  record.model = std::filesystem::absolute(a.model).string();
  record.extra = {{"partner", std::filesystem::absolute(a.partner).string()},
                  {"role", to_string(role)}};
  std::vector<GeneratedTakeRecord> settings{record};
  std::vector<Motion> takes{std::move(made)};
  if (a.clean_feet) clean_takes_feet(takes, settings, a.model);
  const int frames = takes[0].frames;
  const float fps = takes[0].fps;
  if (a.as_duet)
    takes[0] = role == DuetRole::Follow ? join_duet(given, takes[0], what, "the partner")
                                        : join_duet(takes[0], given, "the partner", what);
  const auto paths = write_takes(a.out, a.format, takes, settings, character_options(a.character));
  fmt::print("made the {} of {}: {} frames at {:g} fps{}: {}\n", to_string(role), what, frames, fps,
             a.as_duet ? ", written with it as one duet take" : "", paths.front());
}

}  // namespace

void register_generate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "generate", "Generate dance with an LSTM+MDN model: continue a prompt, or start from the "
                  "training data");
  struct Args {
    std::string model, prompt, out, format = "npy", mode = "sample", device = "cpu";
    std::string partner, role;  // a duet partner model: the given dancer, and the role to make
    std::string with_partner;   // an rnn model: a duet partner answering each take
    bool as_duet = false;
    int start = 0;
    RnnGenerateOptions gen;
    bool stateful = false, windowed = false, clean_feet = false;
    ReadOptions read;
    CharacterFlags character;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--model", args->model, "An rnn model file, or a duet partner (choreo train duet)")->required();
  cmd->add_option("--partner", args->partner,
                  "Duet model: the dancer to make a partner for (a solo take, or a duet take whose "
                  "other dancer is replaced)");
  cmd->add_option("--role", args->role, "Duet model: the role to make, follow or lead");
  cmd->add_flag("--as-duet", args->as_duet,
                "Duet model: write the given dancer and the new partner as one duet take");
  cmd->add_option("--with-partner", args->with_partner,
                  "An rnn model: a duet partner model (choreo train duet) answers every generated "
                  "take, which is written as a duet take (--role: the partner's role, default follow)");
  cmd->add_option("--prompt", args->prompt, "A take to continue (default: start from the training data)");
  cmd->add_option("--start", args->start, "First frame of the prompt's context window")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--frames", args->gen.frames, "New frames per take")->capture_default_str();
  cmd->add_option("--count", args->gen.count, "Takes, generated together in one batch")->capture_default_str();
  cmd->add_option("--temperature", args->gen.temperature,
                  "Softmax temperature of the mixture-component pick (0 = most likely)")
      ->capture_default_str();
  cmd->add_option("--noise-seconds", args->gen.noise_seconds,
                  "How long the sampling noise drifts before it forgets itself, in seconds (0 = "
                  "fresh noise every frame, which trembles; default: the model's own, fitted when "
                  "it was trained; 0.15 for an older model)");
  cmd->add_option("--drift-seconds", args->gen.drift_seconds,
                  "A travelling RNN: its steps' mean over about this long is taken off, so that "
                  "it travels to and fro without drifting off (0 = walk by its steps as they are)")
      ->capture_default_str();
  cmd->add_option("--sigma-scale", args->gen.sigma_scale,
                  "Multiplies the chosen Gaussian's σ (default: the model's own, fitted when it "
                  "was trained; 0.65 for an older model)");
  cmd->add_option("--seed", args->gen.seed, "Take k uses seed + k")->capture_default_str();
  cmd->add_option("--mode", args->mode, "sample, or mean (the most likely component's mean)")
      ->capture_default_str()
      ->check(CLI::IsMember({"sample", "mean"}));
  cmd->add_flag("--free-body", [args](int64_t n) { args->gen.keep_body = n == 0; },
                "Keep the network's raw positions (default: every frame on the dancer's bone lengths)");
  cmd->add_flag("--free-joints", [args](int64_t n) { args->gen.keep_joints = n == 0; },
                "Keep the bone lengths only (default: also bend every joint no further than the "
                "dancer did in the training takes)");
  cmd->add_flag("--stateful", args->stateful, "Carry the LSTM state: one step per frame");
  cmd->add_flag("--windowed", args->windowed, "Re-read the last m frames per proposal");
  add_take_output_flags(cmd, args->out, args->format, args->device);
  add_rig_flags(cmd, args->character);
  add_clean_feet_flag(cmd, args->clean_feet);
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    if (!args->partner.empty() || (args->with_partner.empty() && !args->role.empty()) ||
        is_partner_model_file(args->model))
      return generate_partner(*args);
    // The partner that answers each take loads (and fails) before the RNN generates.
    std::optional<PartnerModel> partner;
    DuetRole partner_role = DuetRole::Follow;
    if (!args->with_partner.empty()) {
      if (!is_partner_model_file(args->with_partner))
        throw_bad_argument(fmt::format("--with-partner needs a duet partner model (choreo train duet); {} is not one",
                                       args->with_partner));
      if (!args->role.empty()) partner_role = parse_duet_role(args->role);
      partner.emplace(PartnerModel::load(args->with_partner));
    }
    if (args->as_duet) throw_bad_argument("--as-duet applies to a duet partner model only");
    if (args->stateful && args->windowed) throw_bad_argument("--stateful and --windowed exclude each other");
    if (args->stateful) args->gen.stateful = true;
    if (args->windowed) args->gen.stateful = false;
    args->gen.mean = args->mode == "mean";
    check_sampling_controls(args->gen);  // before the model loads
    const Model model = Model::load(args->model, args->device);
    if (args->clean_feet) require_feet(model.like(), args->model);
    std::optional<Motion> prompt;
    if (!args->prompt.empty()) prompt = read_motion(args->prompt, args->read);
    // Continuing a duet: the RNN continues the dancer of the other role, the partner answers.
    if (prompt && partner && is_duet(*prompt)) prompt = split_duet(*prompt, args->prompt).dancer(other_role(partner_role));
    RnnGenerated g = generate_rnn(model, prompt ? &*prompt : nullptr, args->start, args->gen);
    std::vector<GeneratedTakeRecord> settings;
    for (int k = 0; k < args->gen.count; ++k) {
      GeneratedTakeRecord r;
      r.kind = TakeKind::Continue;
      r.model = std::filesystem::absolute(args->model).string();
      r.seed = args->gen.seed + uint64_t(k);
      r.temperature = args->gen.temperature;
      r.extra = {
          {"sigma_scale", g.sigma_scale},
          {"noise_seconds", g.noise_seconds},
          {"travels", model.meta().travels()},
          {"drift_seconds", model.meta().travels() ? nlohmann::json(args->gen.drift_seconds)
                                                   : nlohmann::json(nullptr)},
          {"mode", args->mode},
          {"stateful", g.stateful},
          {"context", g.context},
          {"prompt", prompt ? nlohmann::json(std::filesystem::absolute(args->prompt).string())
                            : nlohmann::json(nullptr)},
          {"prompt_start", prompt ? nlohmann::json(args->start) : nlohmann::json(nullptr)}};
      settings.push_back(std::move(r));
    }
    if (args->clean_feet) clean_takes_feet(g.takes, settings, args->model);
    if (partner) {
      for (size_t k = 0; k < g.takes.size(); ++k) {
        g.takes[k] = duet_with_partner(*partner, g.takes[k], partner_role, fmt::format("generated take {}", k));
        settings[k].extra["partner_model"] = std::filesystem::absolute(args->with_partner).string();
        settings[k].extra["partner_role"] = to_string(partner_role);
      }
      fmt::print("the {} of every take made by {}\n", to_string(partner_role), args->with_partner);
    }
    auto paths = write_takes(args->out, args->format, g.takes, settings,
                             character_options(args->character));
    fmt::print("generated {} take(s) of {} frames at {:g} fps from {} ({} frames of context, {}): {}{}\n",
               g.takes.size(), args->gen.frames, model.like().fps, g.context, g.context_frames,
               g.stateful ? "stateful" : "sliding window", paths.front(),
               paths.size() > 1 ? fmt::format(" … ({} files)", paths.size()) : "");
  });
}

}  // namespace choreo::cli
