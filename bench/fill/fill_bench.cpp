// choreo-fill-bench: directed generation measured on held-out takes (issue 32). For gaps of each
// length at fixed places in every held-out take, each method fills the gap and is scored against
// the real frames: mean joint-position error, speed inside the gap against the real take's, the
// largest acceleration near the gap's edges against the take's 95th percentile (a pop), bone
// lengths, and the time of one fill. Methods: straight lines, a smoothstep cross-fade, the pose
// AE's latent walk, the RNN and the VAE (whichever model files the folder holds). Run on purpose,
// never in CI; bench/fill/run.sh trains the models and calls it. Prints a markdown table and one
// JSON line per (method, gap length).
//
//   choreo-fill-bench --dir build/quality-quick/salsa --gaps 15,30,60 --threads 1
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "generate/fill.h"
#include "models/model.h"
#include "motion/body_regions.h"
#include "motion/io.h"

namespace fs = std::filesystem;
using namespace choreo;

namespace {

double mm_of(const Motion& m) {
  const double mm = millimetres_per_unit(m.unit);
  return mm > 0 ? mm : 1.0;
}

double norm3(const float* a, const float* b) {
  return std::sqrt(double(a[0] - b[0]) * (a[0] - b[0]) + double(a[1] - b[1]) * (a[1] - b[1]) +
                   double(a[2] - b[2]) * (a[2] - b[2]));
}

double accel(const Motion& m, int t, int p) {
  double s = 0;
  for (int c = 0; c < 3; ++c) {
    const double a = m.at(t + 1, p)[c] - 2.0 * m.at(t, p)[c] + m.at(t - 1, p)[c];
    s += a * a;
  }
  return std::sqrt(s);
}

// The 95th percentile over the take's frames of each frame's largest acceleration (over its
// points): what a pop, the largest acceleration near an edge, is measured against.
double p95_accel(const Motion& m) {
  std::vector<double> a;
  for (int t = 1; t + 1 < m.frames; ++t) {
    double worst = 0;
    for (int p = 0; p < m.points; ++p) worst = std::max(worst, accel(m, t, p));
    a.push_back(worst);
  }
  std::nth_element(a.begin(), a.begin() + long(a.size() * 95 / 100), a.end());
  return a[a.size() * 95 / 100];
}

struct Score {
  double err_mm = 0, speed_ratio = 0, pop = 0, bone_pct = 0, ms = 0, key_mm = 0, kept_mm = 0;
};

Score score(const Motion& out, const Motion& real, const Gap& g, double p95, const std::vector<int>& parents) {
  Score s;
  const double mm = mm_of(real);
  double err = 0, v_out = 0, v_real = 0;
  int n = 0;
  for (int t = g.start; t < g.end; ++t)
    for (int p = 0; p < real.points; ++p) err += norm3(out.at(t, p), real.at(t, p)), ++n;
  s.err_mm = err / n * mm;
  for (int t = g.start; t <= g.end && t + 1 < real.frames; ++t)
    for (int p = 0; p < real.points; ++p)
      v_out += norm3(out.at(t, p), out.at(t - 1, p)), v_real += norm3(real.at(t, p), real.at(t - 1, p));
  s.speed_ratio = v_real > 0 ? v_out / v_real : 0;
  double worst = 0;
  for (int edge : {g.start, g.end})
    for (int t = std::max(1, edge - 3); t <= std::min(real.frames - 2, edge + 2); ++t)
      for (int p = 0; p < real.points; ++p) worst = std::max(worst, accel(out, t, p));
  s.pop = worst / p95;
  // Bones as the fill keeps them: those rigid around the gap (edit/stitch.h, edge_lengths).
  const std::vector<float> lengths = edge_lengths(real, parents, g);
  double bone = 0;
  for (int t = g.start; t < g.end; ++t)
    for (int p = 0; p < real.points; ++p) {
      const int q = parents[size_t(p)];
      if (q < 0 || lengths[size_t(p)] <= 0) continue;
      const double want = lengths[size_t(p)];
      bone = std::max(bone, std::abs(norm3(out.at(t, p), out.at(t, q)) - want) / want);
    }
  s.bone_pct = 100 * bone;
  return s;
}

struct Row {
  std::string method;
  int gap = 0;
  std::vector<Score> scores;
};

double mean_of(const std::vector<Score>& v, double Score::*f) {
  double s = 0;
  for (const Score& x : v) s += x.*f;
  return v.empty() ? 0 : s / double(v.size());
}
double max_of(const std::vector<Score>& v, double Score::*f) {
  double s = 0;
  for (const Score& x : v) s = std::max(s, x.*f);
  return s;
}
double share_over(const std::vector<Score>& v, double Score::*f, double limit) {
  int n = 0;
  for (const Score& x : v) n += x.*f > limit;
  return v.empty() ? 0 : double(n) / double(v.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Directed generation on held-out takes: gaps filled by each method, scored"};
  std::string dir, strips;
  std::vector<int> gaps{15, 30, 60};
  // The fill's own defaults unless told otherwise: the benchmark measures what users get.
  int threads = 1, per_take = 6, candidates = FillOptions{}.candidates, steps = FillOptions{}.steps;
  float sigma = FillOptions{}.sigma, straight = FillOptions{}.straight;
  uint64_t seed = 1;
  bool rnn_mean = false;
  float temperature = -1, sigma_scale = -1;
  app.add_option("--dir", dir, "A folder with test/ (held-out takes) and rnn/vae/ae.choreo")->required();
  app.add_option("--gaps", gaps, "Gap lengths in frames")->delimiter(',')->capture_default_str();
  app.add_option("--per-take", per_take, "Gaps of each length per held-out take")->capture_default_str();
  app.add_option("--threads", threads, "LibTorch threads")->capture_default_str();
  app.add_option("--candidates", candidates, "RNN rollouts per gap")->capture_default_str();
  app.add_option("--steps", steps, "VAE Adam steps")->capture_default_str();
  app.add_option("--sigma", sigma, "VAE starting spread (0: the encoder's reading)")->capture_default_str();
  app.add_option("--seed", seed, "Fill seed")->capture_default_str();
  app.add_option("--straight", straight, "Weight of the gap's straight line (FillOptions::straight)")->capture_default_str();
  app.add_flag("--rnn-mean", rnn_mean, "RNN rollouts of the most likely component's mean");
  app.add_option("--temperature", temperature, "RNN component-pick temperature (-1: the default)");
  app.add_option("--sigma-scale", sigma_scale, "RNN σ scale (-1: the fill's default)");
  app.add_option("--strips", strips, "Write one example per gap length (real, linear, each method) here");
  CLI11_PARSE(app, argc, argv);
  torch::set_num_threads(threads);

  std::map<std::string, std::optional<Model>> models;
  for (const char* name : {"ae", "rnn", "vae"})
    if (fs::exists(dir + "/" + name + ".choreo")) models[name] = Model::load(dir + "/" + name + ".choreo", "cpu");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir + "/test")) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());

  std::vector<Row> rows;
  const auto row_of = [&](const std::string& method, int gap) -> Row& {
    for (Row& r : rows)
      if (r.method == method && r.gap == gap) return r;
    rows.push_back({method, gap, {}});
    return rows.back();
  };
  std::vector<Score> region_scores, key_scores;
  for (const std::string& file : files) {
    const Motion real = read_motion(file);
    const double p95 = p95_accel(real);
    const std::vector<int> parents = bone_parents(real);
    for (int len : gaps) {
      for (int i = 0; i < per_take; ++i) {
        // Gaps spread evenly over the take, away from its first and last 40 frames.
        const int room = real.frames - 80 - len;
        if (room <= 0) break;
        const int start = 40 + int(int64_t(room) * (2 * i + 1) / (2 * per_take));
        FillRequest r;
        r.gaps = {{start, start + len}};
        const auto timed = [&](const std::string& method, const std::function<Motion()>& f) {
          const auto t0 = std::chrono::steady_clock::now();
          const Motion out = f();
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          Score s = score(out, real, r.gaps[0], p95, parents);
          s.ms = ms;
          row_of(method, len).scores.push_back(s);
          if (!strips.empty() && i == per_take / 2 && file == files.front()) {
            fs::create_directories(strips);
            write_motion(fmt::format("{}/gap{}_{}.json", strips, len, method), out.slice(start - 30, start + len + 30));
            write_motion(fmt::format("{}/gap{}_real.json", strips, len), real.slice(start - 30, start + len + 30));
          }
          return out;
        };
        timed("real (baseline)", [&] { return real; });
        timed("linear", [&] { return interpolate_motion(real, r, Interpolation::Linear); });
        timed("cross-fade", [&] { return interpolate_motion(real, r, Interpolation::Smooth); });
        FillOptions o;
        o.seed = seed;
        o.candidates = candidates;
        o.steps = steps;
        o.sigma = sigma;
        o.straight = straight;
        o.rnn.mean = rnn_mean;
        if (temperature >= 0) o.rnn.temperature = temperature;
        if (sigma_scale >= 0) o.rnn.sigma_scale = sigma_scale;
        if (models["ae"]) timed("pose-ae walk", [&] { return fill_motion(*models["ae"], real, r, o).front(); });
        if (models["rnn"]) timed("rnn", [&] { return fill_motion(*models["rnn"], real, r, o).front(); });
        if (models["vae"]) timed("seq-vae", [&] { return fill_motion(*models["vae"], real, r, o).front(); });

        // Keys and a region, on the longest gaps, with the VAE (else the RNN).
        const Model* m = models["vae"] ? &*models["vae"] : models["rnn"] ? &*models["rnn"] : nullptr;
        if (m && len == gaps.back()) {
          const int mid = start + len / 2;
          const int hand = real.point_index(real.point_index("rHand") >= 0 ? "rHand" : "Hand_R");
          FillRequest keyed = r;
          keyed.keys = {FillKey{mid, -1, std::nullopt, 0}};
          if (hand >= 0)
            keyed.keys.push_back(FillKey{start + len / 4, hand,
                                         Vec3{real.at(start + len / 4, hand)[0], real.at(start + len / 4, hand)[1],
                                              real.at(start + len / 4, hand)[2]},
                                         0});
          const Motion out = fill_motion(*m, real, keyed, o).front();
          Score s;
          double body = 0;
          for (int p = 0; p < real.points; ++p) body = std::max(body, norm3(out.at(mid, p), real.at(mid, p)));
          s.err_mm = body * mm_of(real);
          if (hand >= 0) s.key_mm = norm3(out.at(start + len / 4, hand), real.at(start + len / 4, hand)) * mm_of(real);
          s.pop = score(out, real, r.gaps[0], p95, parents).pop;
          key_scores.push_back(s);

          FillRequest arms = r;
          arms.joints = resolve_region(real, "arms");
          const Motion a = fill_motion(*m, real, arms, o).front();
          Score rs = score(a, real, r.gaps[0], p95, parents);
          double kept = 0;
          for (int t = 0; t < real.frames; ++t)
            for (int p = 0; p < real.points; ++p)
              if (!std::binary_search(arms.joints.begin(), arms.joints.end(), p) || t < start || t >= start + len)
                kept = std::max(kept, norm3(a.at(t, p), real.at(t, p)));
          rs.kept_mm = kept * mm_of(real);
          region_scores.push_back(rs);
        }
      }
    }
  }

  fmt::print("| gap | method | error mm | vs linear | speed ratio | pop (max accel near edges / p95) median, max, share > 1.5 | bone % max | ms per fill |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (int len : gaps) {
    const double lin = mean_of(row_of("linear", len).scores, &Score::err_mm);
    for (Row& r : rows) {
      if (r.gap != len) continue;
      std::vector<double> pops;
      for (const Score& s : r.scores) pops.push_back(s.pop);
      std::sort(pops.begin(), pops.end());
      const double e = mean_of(r.scores, &Score::err_mm);
      fmt::print("| {} | {} | {:.1f} | {:.2f}x | {:.2f} | {:.2f}, {:.2f}, {:.0f} % | {:.2f} | {:.1f} |\n", len, r.method, e,
                 lin > 0 ? e / lin : 0, mean_of(r.scores, &Score::speed_ratio), pops[pops.size() / 2], pops.back(),
                 100 * share_over(r.scores, &Score::pop, 1.5), max_of(r.scores, &Score::bone_pct),
                 mean_of(r.scores, &Score::ms));
      nlohmann::json j = {{"gap", len},
                          {"method", r.method},
                          {"fills", r.scores.size()},
                          {"error_mm", e},
                          {"error_vs_linear", lin > 0 ? e / lin : 0},
                          {"speed_ratio", mean_of(r.scores, &Score::speed_ratio)},
                          {"pop_median", pops[pops.size() / 2]},
                          {"pop_max", pops.back()},
                          {"bone_pct_max", max_of(r.scores, &Score::bone_pct)},
                          {"ms", mean_of(r.scores, &Score::ms)}};
      fmt::print(stderr, "{}\n", j.dump());
    }
  }
  if (!key_scores.empty())
    fmt::print("\nkeys ({} fills of {} frames): whole-body key max error {:.3f} mm, hand key error mean {:.2f} max {:.2f} mm, pop max {:.2f}\n",
               key_scores.size(), gaps.back(), max_of(key_scores, &Score::err_mm), mean_of(key_scores, &Score::key_mm),
               max_of(key_scores, &Score::key_mm), max_of(key_scores, &Score::pop));
  if (!region_scores.empty())
    fmt::print("arms only ({} fills): joints kept max change {:.4f} mm, error {:.1f} mm, bone % max {:.2f}, pop max {:.2f}\n",
               region_scores.size(), max_of(region_scores, &Score::kept_mm), mean_of(region_scores, &Score::err_mm),
               max_of(region_scores, &Score::bone_pct), max_of(region_scores, &Score::pop));
  return 0;
}
