// choreo-train-bench: training figures for docs/models.md (not a test; timings vary with load).
//   throughput   frames/s per family at the paper's sizes (a few steps each)
//   rnn-modes    seconds for the RNN to reach a held-out NLL in both training modes
//   memory       peak RSS when training on every Bandai-Namco take twice (~60k frames)
//   fit          the RNN's σ fit after training against the training's time: the quick preset
//                (--quick-steps N, default its own 1200) and the paper preset (--fit-steps N,
//                default 50)
//   peer         PirouNet's LSTM-VAE (../shared/peers/pirounet, PyTorch: Debian's python3-torch)
//                and choreo's paper-size seq-vae (--no-bf16, then the default bf16), back to back at the same
//                sizes and threads (OpenBLAS's own pool pinned to the same count on both
//                sides); prints each and the ratios (not part of "all": it needs the peer)
// Usage: choreo-train-bench [throughput|rnn-modes|memory|fit|peer|all] [--data DIR] [--threads N]
//        [--seconds S] [--steps N] [--rounds R] [--quick-steps N] [--fit-steps N] [--peer FILE]
//        [--python EXE]
//        S: time budget of the slower RNN mode, default 120. peer: N timed steps after 2
//        warm-up steps (default 4), R alternating rounds (default 2).
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "train/trainer.h"

using namespace choreo;

namespace {

std::string g_data = "../shared/data/bandai-namco-1";
int g_threads = 2;
double g_seconds = 120;
int g_steps = 4;
int g_rounds = 2;
int g_quick_steps = 0;  // 0: the quick preset's own
int g_fit_steps = 50;
std::string g_peer = "../shared/peers/pirounet/vae_train_step.py";
std::string g_python = "/usr/bin/python3";  // Debian's, where python3-torch installs

std::vector<std::string> g_log;  // the last run's log lines

struct Trace {
  std::vector<std::pair<double, double>> val;  // (seconds, validation loss)
};

// Seconds of the steps after `warmup` whose report did not follow a validation or checkpoint:
// the steady-state cost of a training step, as the peer measures its own.
struct StepClock {
  int warmup = 0;
  double seconds = 0;
  int steps = 0;
};

TrainResult run(ModelOptions o, const std::vector<std::string>& data, Trace* trace,
                double budget_s = 0, StepClock* clock = nullptr) {
  TrainRequest req;
  req.options = o;
  req.data = data;
  req.out = "/tmp/choreo-train-bench.choreo";
  req.device = "cpu";
  req.threads = g_threads;
  req.write_metrics = false;
  std::atomic<bool> stop{false};
  g_log.clear();
  auto t0 = std::chrono::steady_clock::now();
  double last_report = -1;
  TrainCallbacks cb;
  cb.stop = &stop;
  cb.on_log = [](const std::string& line) { g_log.push_back(line); };
  cb.on_progress = [&](const TrainProgress& p) {
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (trace && p.validated) trace->val.push_back({s, p.val_loss});
    if (budget_s > 0 && s > budget_s) stop = true;
    if (clock && p.step > clock->warmup && !p.validated && last_report >= 0) {
      clock->seconds += s - last_report;
      ++clock->steps;
    }
    last_report = s;
  };
  return train_model(req, cb);
}

void throughput() {
  fmt::print("# throughput at the paper's sizes ({} threads, {})\n", g_threads, g_data);
  for (Family f : {Family::Rnn, Family::PoseAe, Family::SeqVae}) {
    for (RnnMode mode : {RnnMode::Windows, RnnMode::TeacherForced}) {
      if (f != Family::Rnn && mode == RnnMode::TeacherForced) continue;
      ModelOptions o = preset_options(f, "paper");
      o.rnn.mode = mode;
      o.common.steps = f == Family::PoseAe ? 400 : f == Family::Rnn ? 10 : 3;
      o.common.checkpoint_every = 1000000;
      o.common.max_val_windows = 16;
      TrainResult r = run(o, {g_data}, nullptr);
      fmt::print("{:8} {:15} {:6} steps {:7.1f} s {:10.0f} frames/s\n", to_string(f),
                 f == Family::Rnn ? to_string(mode) : "", r.steps, r.seconds, r.frames_per_second);
    }
  }
}

// One run of the peer script; its seconds per step (after its own 2 warm-up steps).
double peer_step_seconds() {
  // PyTorch 1.13's set_num_threads does not reach OpenBLAS's own pool: without these the
  // peer's "1 thread" multiplied its matrices on every core (2.2 s per step pinned, 1.4 unpinned).
  std::string cmd = fmt::format("OPENBLAS_NUM_THREADS={0} OMP_NUM_THREADS={0} '{1}' '{2}' {0} {3} 22",
                                g_threads, g_python, g_peer, g_steps);
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run " + cmd);
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int rc = pclose(pipe);
  const size_t at = out.find("\"step_s\": ");
  if (rc != 0 || at == std::string::npos)
    throw std::runtime_error(fmt::format("the peer failed ({}; exit {}): install Debian's "
                                         "python3-torch, or give --peer / --python", cmd, rc));
  return std::atof(out.c_str() + at + 10);
}

// Seconds per step of choreo's paper-size VAE; with bf16, *bf16_ran says whether the trainer
// took the bf16 path (the CPU has the instructions) or fell back to fp32.
double choreo_step_seconds(bool bf16 = false, bool* bf16_ran = nullptr) {
  ModelOptions o = preset_options(Family::SeqVae, "paper");  // the peer's sizes (3 x 384, Z 256)
  o.seq_vae.bf16 = bf16;
  o.common.steps = 2 + g_steps + 1;                            // the last step checkpoints
  o.common.checkpoint_every = 1000000;
  o.common.max_val_windows = 16;
  StepClock clock;
  clock.warmup = 2;
  run(o, {g_data}, nullptr, 0, &clock);
  if (bf16_ran)
    *bf16_ran = std::any_of(g_log.begin(), g_log.end(),
                            [](const std::string& l) { return l.rfind("bf16:", 0) == 0; });
  return clock.seconds / std::max(1, clock.steps);
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void peer() {
  constexpr double kFrames = 32 * 128;  // batch x phrase, both sides
  fmt::print("# seq-vae at the paper's sizes (3 x 384 LSTM, latent 256, 128 frames, batch 32, 22 "
             "points): PirouNet (PyTorch) vs choreo (--no-bf16, then bf16), {} thread(s), {} timed "
             "steps, {} rounds\n",
             g_threads, g_steps, g_rounds);
  std::vector<double> fp32_ratios, bf16_ratios;
  for (int r = 0; r < g_rounds; ++r) {
    bool bf16_ran = false;
    const double p = peer_step_seconds(), c = choreo_step_seconds();
    const double b = choreo_step_seconds(true, &bf16_ran);
    fp32_ratios.push_back(p / c);
    bf16_ratios.push_back(p / b);
    fmt::print("round {}: pirounet {:.3f} s/step ({:.0f} frames/s); choreo --no-bf16 {:.3f} s/step "
               "({:.0f} frames/s, {:.2f}x the peer); choreo bf16 {:.3f} s/step ({:.0f} frames/s, "
               "{:.2f}x the peer){}\n",
               r + 1, p, kFrames / p, c, kFrames / c, p / c, b, kFrames / b, p / b,
               bf16_ran ? "" : " [no bf16 instructions here: that run was fp32]");
  }
  fmt::print("median: choreo --no-bf16 {:.2f}x, bf16 {:.2f}x the peer's frames/s\n",
             median_of(fp32_ratios), median_of(bf16_ratios));
}

void rnn_modes() {
  fmt::print("# RNN: time to a held-out NLL, sliding windows vs teacher-forced (quick sizes 2x128,"
             " lr 1e-3, batch 64)\n");
  Trace tw, tt;
  ModelOptions o = preset_options(Family::Rnn, "quick");
  o.common.steps = 1000000000;
  o.common.max_val_windows = 1024;
  o.rnn.mode = RnnMode::Windows;
  o.common.checkpoint_every = 50;
  run(o, {g_data}, &tw, g_seconds);
  o.rnn.mode = RnnMode::TeacherForced;
  o.common.checkpoint_every = 10;
  run(o, {g_data}, &tt, g_seconds);
  double target = 1e30;
  for (auto& [s, v] : tw.val) target = std::min(target, v);
  auto reach = [&](const Trace& t) {
    for (auto& [s, v] : t.val)
      if (v <= target) return s;
    return -1.0;
  };
  fmt::print("threshold: the best validation NLL of the windows mode in {:.0f} s = {:.3f}\n",
             g_seconds, target);
  fmt::print("windows:        reached at {:.1f} s\n", reach(tw));
  fmt::print("teacher-forced: reached at {:.1f} s (best {:.3f})\n", reach(tt),
             tt.val.empty() ? 0.0 : std::min_element(tt.val.begin(), tt.val.end(),
                                                      [](auto& a, auto& b) { return a.second < b.second; })->second);
}

void fit_share() {
  fmt::print("# the σ fit after RNN training ({} threads, {})\n", g_threads, g_data);
  for (const char* preset : {"quick", "paper"}) {
    ModelOptions o = preset_options(Family::Rnn, preset);
    if (std::string(preset) == "paper") o.common.steps = g_fit_steps;
    if (std::string(preset) == "quick" && g_quick_steps > 0) o.common.steps = g_quick_steps;
    const TrainResult r = run(o, {g_data}, nullptr);
    const double trained = r.seconds - r.sampling_fit_seconds;
    fmt::print("rnn {:6} {:5} steps: training {:7.1f} s, σ fit {:6.1f} s ({:.1f} % of the training)\n",
               preset, r.steps, trained, r.sampling_fit_seconds,
               100 * r.sampling_fit_seconds / std::max(1e-9, trained));
    for (const std::string& line : g_log)
      if (line.rfind("sampling: ", 0) == 0 && line.rfind("sampling: fitting", 0) != 0)
        fmt::print("  {}\n", line);
  }
}

void memory() {
  ModelOptions o = preset_options(Family::PoseAe, "paper");
  o.common.steps = 200;
  o.common.checkpoint_every = 100;
  TrainResult r = run(o, {g_data, g_data}, nullptr);
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  fmt::print("# memory: pose-ae on every take twice: {} training frames, peak RSS {:.0f} MiB\n",
             r.train_frames, u.ru_maxrss / 1024.0);
  ModelOptions v = preset_options(Family::SeqVae, "paper");
  v.common.steps = 2;
  v.common.max_val_windows = 32;
  r = run(v, {g_data, g_data}, nullptr);
  getrusage(RUSAGE_SELF, &u);
  fmt::print("# memory: + seq-vae (paper sizes) on the same: peak RSS {:.0f} MiB\n",
             u.ru_maxrss / 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  std::string what = "all";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) g_data = argv[++i];
    else if (a == "--threads" && i + 1 < argc) g_threads = std::atoi(argv[++i]);
    else if (a == "--seconds" && i + 1 < argc) g_seconds = std::atof(argv[++i]);
    else if (a == "--steps" && i + 1 < argc) g_steps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--rounds" && i + 1 < argc) g_rounds = std::max(1, std::atoi(argv[++i]));
    else if (a == "--fit-steps" && i + 1 < argc) g_fit_steps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--quick-steps" && i + 1 < argc) g_quick_steps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--peer" && i + 1 < argc) g_peer = argv[++i];
    else if (a == "--python" && i + 1 < argc) g_python = argv[++i];
    else what = a;
  }
  try {
    if (what == "throughput" || what == "all") throughput();
    if (what == "rnn-modes" || what == "all") rnn_modes();
    if (what == "memory" || what == "all") memory();
    if (what == "fit" || what == "all") fit_share();
    if (what == "peer") peer();
  } catch (const std::exception& e) {
    fmt::print(stderr, "choreo-train-bench: {}\n", e.what());
    return 1;
  }
  return 0;
}
