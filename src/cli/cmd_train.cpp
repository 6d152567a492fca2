// `choreo train rnn|pose-ae|seq-vae --data ... --out MODEL`: parses flags, layers them
// (preset < --config FILE < explicit flags), and calls train_model(). Ctrl-C or SIGTERM stops
// it within a second in every phase, keeping the last complete model file, and exits with
// kExitInterrupted.
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/flag_errors.h"
#include "cli/read_flags.h"
#include "models/options.h"
#include "models/setting_switches.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "train/distributed_options.h"
#include "train/train_partner.h"
#include "train/trainer.h"

namespace choreo::cli {
namespace {

// Set by SIGINT and SIGTERM; the trainer reads it while preparing the data, after every step
// and during the σ fit.
std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

struct TrainFlags {
  std::string family;
  // The recipe that dances after minutes on a laptop (docs/benchmarks.md, "Quality"); the
  // paper's sizes need a GPU or hours, and after the same 10 minutes they have not learned.
  std::string preset = "quick";
  std::string config;
  std::vector<std::string> data;
  std::string out;
  std::string resume;
  std::string device;
  int threads = 0;
  double minutes = 0;
  double fit_share = SigmaFitOptions{}.training_share;
  ReadOptions read;
  std::map<std::string, std::string> values;  // by key: the value flags' text
  std::map<std::string, bool> switches;       // by flag: whether the switch was given
  DistributedFlags dist;  // unset fields fall back to WORLD_SIZE, RANK, ... (docs/distributed.md)
  float duet_fps = 0.0f;        // duet: the model's frame rate (0: PartnerTrainOptions' own)
  float window_seconds = 0.0f;  // duet: training window length (0: its own)
};

nlohmann::json parse_value(const SettingInfo& s, const std::string& text) {
  try {
    size_t used = 0;
    if (s.type == SettingType::Int) {
      long long v = std::stoll(text, &used);
      if (used == text.size()) return v;
    } else if (s.type == SettingType::Real) {
      double v = std::stod(text, &used);
      if (used == text.size()) return v;
    } else {
      return text;
    }
  } catch (const std::exception&) {
  }
  throw_bad_argument(fmt::format("--{} {}: expected {}", s.key, text,
                                 s.type == SettingType::Int ? "an integer" : "a number"));
}

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  int t = int(s + 0.5);
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60)
                   : fmt::format("{}m{:02}s", t / 60, t % 60);
}

// `choreo train duet`: the partner model (train/train_partner.h). It has no settings table of
// its own; the table's flags it shares (--steps, --hidden ...) are read, and any other refused.
void run_duet(TrainFlags& f, CLI::App* cmd) {
  PartnerTrainOptions o;
  const std::map<std::string, void (*)(PartnerTrainOptions&, const std::string&)> shared = {
      {"steps", [](PartnerTrainOptions& o, const std::string& v) { o.steps = std::stoi(v); }},
      {"hidden", [](PartnerTrainOptions& o, const std::string& v) { o.hidden = std::stoi(v); }},
      {"layers", [](PartnerTrainOptions& o, const std::string& v) { o.layers = std::stoi(v); }},
      {"batch", [](PartnerTrainOptions& o, const std::string& v) { o.batch = std::stoi(v); }},
      {"lr", [](PartnerTrainOptions& o, const std::string& v) { o.lr = std::stof(v); }},
      {"seed", [](PartnerTrainOptions& o, const std::string& v) { o.seed = std::stoull(v); }}};
  for (const SettingInfo& s : setting_keys()) {
    if (s.type == SettingType::Bool || !cmd->count("--" + s.key)) continue;
    const auto it = shared.find(s.key);
    if (it == shared.end())
      throw_bad_argument(fmt::format("--{} does not apply to a duet model (it reads --steps, --hidden, "
                                     "--layers, --batch, --lr, --seed, --fps, --window-seconds, --no-mirror)",
                                     s.key));
    const nlohmann::json v = parse_value(s, f.values[s.key]);
    if (v.is_number() && v.get<double>() <= 0 && s.key != "seed")
      throw_bad_argument(fmt::format("--{} {}: expected a positive number", s.key, f.values[s.key]));
    it->second(o, f.values[s.key]);
  }
  for (const SettingSwitch& s : setting_switches())
    if (f.switches[s.flag]) {
      if (s.flag == "no-mirror") o.mirror = false;
      else if (s.flag != "mirror")
        throw_bad_argument(fmt::format("--{} does not apply to a duet model", s.flag));
    }
  for (const char* flag : {"--resume", "--config", "--world-size", "--rank", "--master"})
    if (cmd->count(flag)) throw_bad_argument(fmt::format("{} does not apply to a duet model", flag));
  if (f.duet_fps > 0) o.fps = f.duet_fps;
  if (f.window_seconds > 0) o.window_seconds = f.window_seconds;
  o.threads = f.threads;
  o.max_seconds = f.minutes * 60;
  o.read = f.read;
  g_stop.store(false);
  auto previous = std::signal(SIGINT, on_sigint);
  auto previous_term = std::signal(SIGTERM, on_sigint);
  const PartnerTrainResult r = train_partner(f.data, f.out, o, &g_stop,
                                             [](const std::string& s) { fmt::print(stderr, "{}\n", s); });
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previous_term);
  if (r.interrupted && r.steps == 0) {
    fmt::print(stderr, "choreo: interrupted before the first step; nothing written\n");
    std::fflush(nullptr);
    std::exit(kExitInterrupted);
  }
  fmt::print("{}: duet partner, {} couples, {} steps in {:.1f} s on {} threads, loss {:.4g} -> {:.4g}\n",
             f.out, r.couples, r.steps, r.seconds, r.threads, r.first_loss, r.final_loss);
  if (r.interrupted) {
    std::fflush(nullptr);
    std::exit(kExitInterrupted);
  }
}

void run(TrainFlags& f, CLI::App* cmd) {
  if (f.family == "duet") return run_duet(f, cmd);
  for (const char* flag : {"--fps", "--window-seconds"})
    if (cmd->count(flag)) throw_bad_argument(fmt::format("{} applies to duet models only", flag));
  TrainRequest req;
  req.options = preset_options(parse_family(f.family), f.preset);
  if (!f.config.empty()) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(f.config));
    } catch (const nlohmann::json::parse_error& e) {
      throw_at_byte(f.config, e.byte, fmt::format("not valid JSON ({})", e.what()));
    }
    if (j.contains("preset")) {
      if (!j["preset"].is_string()) throw_bad_argument(f.config + ": key 'preset': expected a string");
      if (cmd->count("--preset") == 0)
        req.options = preset_options(req.options.family, j["preset"].get<std::string>());
    }
    apply_settings(req.options, j, f.config);
  }
  nlohmann::json explicit_settings = nlohmann::json::object();
  for (const SettingInfo& s : setting_keys())
    if (s.type != SettingType::Bool && cmd->count("--" + s.key))
      explicit_settings[s.key] = parse_value(s, f.values[s.key]);
  for (const SettingSwitch& s : setting_switches())
    if (f.switches[s.flag]) explicit_settings[s.key] = s.value;
  apply_settings(req.options, explicit_settings, "command line");
  req.data = f.data;
  req.read = f.read;
  req.out = f.out;
  req.resume = f.resume;
  req.device = f.device;
  req.threads = f.threads;
  req.max_seconds = f.minutes * 60;
  req.sampling_fit.training_share = f.fit_share;
  req.distributed = naming_flags({{"world_size", "--world-size"}, {"master", "--master"}},
                                 [&] { return resolve_distributed_options(f.dist); });

  const bool tty = isatty(fileno(stderr));
  auto last_draw = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  int last_epoch_printed = 0;
  TrainCallbacks cb;
  cb.stop = &g_stop;
  cb.on_log = [](const std::string& s) { fmt::print(stderr, "{}\n", s); };
  cb.on_progress = [&](const TrainProgress& p) {
    auto now = std::chrono::steady_clock::now();
    std::string val = p.val_loss < 0 && p.val_loss > -0.5 ? "-" : fmt::format("{:.5g}", p.val_loss);
    if (tty) {
      if (now - last_draw < std::chrono::milliseconds(200) && p.step != p.total_steps) return;
      last_draw = now;
      int width = 24, filled = int(width * double(p.step) / std::max(1LL, p.total_steps));
      fmt::print(stderr, "\r[{}{}] epoch {} step {}/{} loss {:.5g} val {} {:.0f} frames/s ETA {}   ",
                 std::string(size_t(filled), '#'), std::string(size_t(width - filled), '.'),
                 p.epoch, p.step, p.total_steps, p.loss, val, p.frames_per_second,
                 format_duration(p.eta_seconds));
      if (p.step == p.total_steps) fmt::print(stderr, "\n");
    } else if (p.validated && (p.epoch != last_epoch_printed || p.step == p.total_steps)) {
      last_epoch_printed = p.epoch;
      fmt::print(stderr, "epoch {} step {}/{} loss {:.5g} val {} {:.0f} frames/s ETA {}\n", p.epoch,
                 p.step, p.total_steps, p.loss, val, p.frames_per_second,
                 format_duration(p.eta_seconds));
    }
  };

  g_stop.store(false);
  // Ctrl-C, and SIGTERM (what `kill`, systemd, docker stop and cluster schedulers send), stop
  // after the current step with a checkpoint.
  auto previous = std::signal(SIGINT, on_sigint);
  auto previous_term = std::signal(SIGTERM, on_sigint);
  TrainResult r = naming_flags({{"device", "--device"}}, [&] { return train_model(req, cb); });
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previous_term);
  if (tty) fmt::print(stderr, "\n");
  switch (r.status) {
    case TrainStatus::Finished:
      fmt::print("{}: {} steps in {:.1f} s ({:.0f} frames/s), final loss {:.5g}, best validation "
                 "loss {:.5g} (saved in {})\n",
                 req.out, r.steps, r.seconds, r.frames_per_second, r.final_loss, r.best_val_loss,
                 r.best_path);
      return;
    case TrainStatus::Interrupted:
      if (r.steps > 0)
        fmt::print(stderr, "choreo: {}: choreo train ... --resume {}\n", r.message, req.out);
      else
        fmt::print(stderr, "choreo: {}\n", r.message);
      std::fflush(nullptr);
      std::exit(kExitInterrupted);  // the checkpoint is written; nothing is left half-done
    case TrainStatus::Diverged:
      throw Error(ErrorKind::BadInput, "training diverged: " + r.message);
  }
}

}  // namespace

void register_train(CLI::App& app) {
  auto f = std::make_shared<TrainFlags>();
  // The families from their descriptors (models/family.h), and the duet partner beside them.
  std::vector<std::string> names;
  std::string listed;
  for (const FamilyInfo& fam : families()) {
    names.push_back(fam.name);
    listed += fmt::format("{} | ", fam.name);
  }
  names.push_back("duet");
  CLI::App* cmd = app.add_subcommand(
      "train", fmt::format("Train a model ({} on takes; duet on duet takes) ", family_names()));
  cmd->add_option("family", f->family, listed + "duet (a partner: docs/duets.md)")
      ->required()
      ->check(CLI::IsMember(names));
  cmd->add_option("--data", f->data, "Motion files or directories")->required();
  cmd->add_option("--out", f->out, "Model file to write (also the latest checkpoint)")->required();
  cmd->add_option("--preset", f->preset,
                  "quick (minutes on a CPU) or paper (the paper's sizes, for a GPU or a long run)")
      ->capture_default_str()
      ->check(CLI::IsMember({"paper", "quick"}));
  cmd->add_option("--config", f->config, "JSON file of settings (same keys as the flags)");
  cmd->add_option("--resume", f->resume, "Continue training from this model file");
  cmd->add_option("--device", f->device, "cpu or cuda (default: cuda when available)")
      ->check(CLI::IsMember({"cpu", "cuda"}));
  cmd->add_option("--threads", f->threads,
                  "CPU threads (default: chosen from the model size and the machine's load)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--minutes", f->minutes,
                  "Time budget: stop with a checkpoint after this many minutes of training (a "
                  "usable model; --resume continues)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fit-share", f->fit_share,
                  "rnn: the time the σ scale and noise time fit after training may take, as a "
                  "share of the training's (0 = no limit; a run too short for one trial "
                  "generates at the defaults)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  // Every setting of the table (models/options.h) that takes a value is a flag of its own name;
  // the boolean ones are switches that spell their direction (--no-rotate, --residual).
  for (const SettingInfo& s : setting_keys())
    if (s.type != SettingType::Bool) cmd->add_option("--" + s.key, f->values[s.key], s.help);
  for (const SettingSwitch& s : setting_switches())
    cmd->add_flag("--" + s.flag, f->switches[s.flag], s.help);
  cmd->add_option("--world-size", f->dist.world_size,
                  "Data-parallel ranks in all (default: $WORLD_SIZE, else 1)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--rank", f->dist.rank, "This process's rank, 0 writes files (default: $RANK)")
      ->check(CLI::Range(0, 1 << 20));
  cmd->add_option("--local-rank", f->dist.local_rank, "GPU of this node (default: $LOCAL_RANK)")
      ->check(CLI::Range(0, 1 << 20));
  cmd->add_option("--master", f->dist.master,
                  "HOST:PORT of rank 0's rendezvous store (default: $MASTER_ADDR:$MASTER_PORT)");
  cmd->add_option("--dist-timeout", f->dist.timeout_s,
                  "Seconds to wait for a missing rank before failing (default 300)");
  cmd->add_option("--fps", f->duet_fps,
                  "duet: the frame rate it trains and generates at; takes are resampled (default 30)")
      ->check(CLI::Range(1.0f, 1000.0f));
  cmd->add_option("--window-seconds", f->window_seconds, "duet: length of a training window (default 4)")
      ->check(CLI::Range(0.1f, 600.0f));
  add_read_flags(cmd, f->read);
  cmd->callback([f, cmd] { run(*f, cmd); });
}

}  // namespace choreo::cli
