#include "train/train_partner.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <random>

#include "duet/duet_measures.h"
#include "duet/duet_take.h"
#include "duet/partner_features.h"
#include "models/model_file.h"
#include "models/network.h"
#include "models/partner_model.h"
#include "models/partner_net.h"
#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/resample.h"
#include "train/thread_policy.h"

namespace choreo {
namespace {

struct Sequence {
  int frames = 0;
  std::vector<float> inputs, targets;  // frames × dims, normalised
};

// Per-dimension mean and spread over rows; a spread under `floor` becomes 1 (a constant input,
// such as the role flag within one direction, is left as it is).
void moments(const std::vector<const std::vector<float>*>& parts, int dims, std::vector<float>* mean,
             std::vector<float>* std) {
  std::vector<double> s(dims, 0.0), ss(dims, 0.0);
  long long rows = 0;
  for (const auto* p : parts) {
    const long long n = (long long)(p->size() / dims);
    for (long long r = 0; r < n; ++r)
      for (int k = 0; k < dims; ++k) {
        const double v = (*p)[size_t(r) * dims + k];
        s[k] += v, ss[k] += v * v;
      }
    rows += n;
  }
  mean->assign(dims, 0.0f);
  std->assign(dims, 1.0f);
  for (int k = 0; k < dims; ++k) {
    const double m = s[k] / std::max(1LL, rows);
    const double var = ss[k] / std::max(1LL, rows) - m * m;
    (*mean)[k] = float(m);
    (*std)[k] = var > 1e-10 ? float(std::sqrt(var)) : 1.0f;
  }
}

void normalise(std::vector<float>* rows, const std::vector<float>& mean, const std::vector<float>& std) {
  const size_t dims = mean.size();
  for (size_t i = 0; i < rows->size(); ++i) (*rows)[i] = ((*rows)[i] - mean[i % dims]) / std[i % dims];
}

}  // namespace

PartnerTrainResult train_partner(const std::vector<std::string>& data, const std::string& out,
                                 const PartnerTrainOptions& o, const std::atomic<bool>* stop,
                                 const std::function<void(const std::string&)>& log) {
  if (!(o.fps > 0) || o.hidden < 1 || o.layers < 1 || o.steps < 1 || o.batch < 1 || !(o.lr > 0) ||
      !(o.window_seconds > 0))
    throw_bad_argument("duet training: fps, hidden, layers, steps, batch, lr and the window must be positive");
  const auto say = [&](const std::string& s) { if (log) log(s); };
  const auto start = std::chrono::steady_clock::now();
  const int window = std::max(2, int(std::lround(o.window_seconds * o.fps)));

  // The couples, at the model's rate.
  PartnerMeta meta;
  meta.fps = o.fps;
  meta.hidden = o.hidden;
  meta.layers = o.layers;
  std::vector<DuetPair> couples;
  nlohmann::json files = nlohmann::json::array();
  long long frames = 0;
  for (const std::string& path : expand_motion_paths(data)) {
    if (stop && stop->load()) break;
    const Motion take = read_motion(path, o.read);
    if (!is_duet(take))
      throw_bad_input(path, "a solo take: choreo train duet needs duet takes, each point named lead:… "
                            "or follow:… (choreo duet join LEAD FOLLOW OUT makes one)");
    DuetPair pair = split_duet(take, path);
    if (pair.lead.names != pair.follow.names)
      throw_bad_input(path, fmt::format("the lead has {} points and the follower {}, or they are named "
                                        "differently: a duet model reads both roles on the same points",
                                        pair.lead.points, pair.follow.points));
    if (!couples.empty() && pair.lead.names != couples.front().lead.names)
      throw_bad_input(path, fmt::format("its dancers have other points than {} ({} against {})",
                                        files[0]["path"].get<std::string>(), pair.lead.points,
                                        couples.front().lead.points));
    if (pair.lead.fps != o.fps) pair.lead = resample(pair.lead, o.fps), pair.follow = resample(pair.follow, o.fps);
    if (pair.lead.frames <= window)
      throw_bad_input(path, fmt::format("{} frames at {:g} fps, shorter than a training window of {} "
                                        "(--window-seconds)", pair.lead.frames, o.fps, window));
    frames += pair.lead.frames;
    files.push_back({{"path", path}, {"frames", pair.lead.frames}});
    couples.push_back(std::move(pair));
  }
  if (couples.empty() && !(stop && stop->load())) throw_bad_argument("duet training: no duet takes");
  PartnerTrainResult result;
  result.couples = int(couples.size());
  result.frames = frames;
  if (stop && stop->load()) return result.interrupted = true, result;

  meta.lead_shape = couples.front().lead.slice(0, 0);
  meta.follow_shape = couples.front().follow.slice(0, 0);
  meta.lead_shape.fps = meta.follow_shape.fps = o.fps;
  const int points = meta.points();
  const int in = condition_dims(points), outd = partner_dims(points), pose = points * 3;

  // Every couple both ways, and mirrored; bodies from each role's own canonical frames.
  std::vector<std::vector<float>> inputs, targets;
  std::vector<float> lead_poses, follow_poses;
  double heights = 0;
  for (const DuetPair& pair : couples)
    for (int mirrored = 0; mirrored < (o.mirror ? 2 : 1); ++mirrored) {
      const Motion lead = mirrored ? mirror_take(pair.lead) : pair.lead;
      const Motion follow = mirrored ? mirror_take(pair.follow) : pair.follow;
      const DancerFrames l = dancer_frames(lead, "the lead"), f = dancer_frames(follow, "the follower");
      inputs.push_back(condition_features(l, 1.0f));
      targets.push_back(partner_targets(l, f));
      inputs.push_back(condition_features(f, -1.0f));
      targets.push_back(partner_targets(f, l));
      if (!mirrored) {
        heights += body_height(lead) + body_height(follow);
        lead_poses.insert(lead_poses.end(), l.pose.begin(), l.pose.end());
        follow_poses.insert(follow_poses.end(), f.pose.begin(), f.pose.end());
      }
    }
  meta.height = float(heights / (2.0 * couples.size()));
  const int up = up_index(meta.lead_shape.up);
  meta.lead_body = fit_body(lead_poses.data(), (long long)(lead_poses.size() / pose), meta.lead_shape, {}, up);
  meta.follow_body = fit_body(follow_poses.data(), (long long)(follow_poses.size() / pose), meta.follow_shape, {}, up);
  std::vector<const std::vector<float>*> in_parts, out_parts;
  for (auto& v : inputs) in_parts.push_back(&v);
  for (auto& v : targets) out_parts.push_back(&v);
  moments(in_parts, in, &meta.input_mean, &meta.input_std);
  moments(out_parts, outd, &meta.output_mean, &meta.output_std);
  std::vector<Sequence> sequences;
  for (size_t i = 0; i < inputs.size(); ++i) {
    Sequence s;
    s.frames = int(inputs[i].size() / in);
    s.inputs = std::move(inputs[i]);
    s.targets = std::move(targets[i]);
    normalise(&s.inputs, meta.input_mean, meta.input_std);
    normalise(&s.targets, meta.output_mean, meta.output_std);
    sequences.push_back(std::move(s));
  }
  // The spread of each normalised feature's frame-to-frame change: the change term weighs
  // every dimension alike, however fast it moves.
  std::vector<double> change_var(outd, 0.0);
  long long changes = 0;
  for (const Sequence& s : sequences)
    for (int f = 1; f < s.frames; ++f, ++changes)
      for (int k = 0; k < outd; ++k)
        change_var[k] += std::pow(s.targets[size_t(f) * outd + k] - s.targets[size_t(f - 1) * outd + k], 2);
  std::vector<float> change_scale(outd);
  for (int k = 0; k < outd; ++k) change_scale[k] = 1.0f / float(std::sqrt(change_var[k] / std::max(1LL, changes)) + 1e-4);

  ThreadMachine machine = current_machine();
  result.threads = o.threads > 0 ? o.threads : std::max(1, machine.cores - machine.busy_cores);
  set_compute_threads(1, result.threads);
  torch::manual_seed(o.seed);
  PartnerNet net(in, outd, o.hidden, o.layers);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(o.lr));
  std::mt19937_64 rng(o.seed);
  // The pose and the placement weigh alike: 4 placement numbers against 3 per point.
  torch::Tensor dim_weight = torch::ones({outd});
  dim_weight.slice(0, pose, outd).fill_(double(pose) / (outd - pose));
  dim_weight = dim_weight / dim_weight.mean();
  const torch::Tensor scale = torch::from_blob(change_scale.data(), {outd}).clone();
  say(fmt::format("duet: {} couples, {} frames each way at {:g} fps, {} sequences with role swap{}; "
                  "{} steps of {} windows of {} frames, {} threads",
                  couples.size(), frames, o.fps, sequences.size(), o.mirror ? " and mirror" : "", o.steps,
                  o.batch, window, result.threads));
  std::vector<float> xb(size_t(o.batch) * window * in), yb(size_t(o.batch) * window * outd);
  double first = 0, recent = 0;
  int first_n = 0;
  std::vector<double> last;
  for (long long step = 0; step < o.steps; ++step) {
    if (stop && stop->load()) {
      result.interrupted = true;
      break;
    }
    if (o.max_seconds > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > o.max_seconds)
      break;
    for (int b = 0; b < o.batch; ++b) {
      const Sequence& s = sequences[rng() % sequences.size()];
      const int at = int(rng() % uint64_t(s.frames - window + 1));
      std::copy_n(&s.inputs[size_t(at) * in], size_t(window) * in, &xb[size_t(b) * window * in]);
      std::copy_n(&s.targets[size_t(at) * outd], size_t(window) * outd, &yb[size_t(b) * window * outd]);
    }
    const torch::Tensor x = torch::from_blob(xb.data(), {o.batch, window, in});
    const torch::Tensor y = torch::from_blob(yb.data(), {o.batch, window, outd});
    const torch::Tensor p = net->forward(x);
    const torch::Tensor err = ((p - y).pow(2) * dim_weight).mean();
    const torch::Tensor dp = p.slice(1, 1, window) - p.slice(1, 0, window - 1);
    const torch::Tensor dy = y.slice(1, 1, window) - y.slice(1, 0, window - 1);
    const torch::Tensor change = (((dp - dy) * scale).pow(2) * dim_weight).mean();
    const torch::Tensor loss = err + o.change_weight * change;
    adam.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
    adam.step();
    const double v = loss.item<double>();
    if (!std::isfinite(v)) throw Error(ErrorKind::BadInput, "duet training diverged (loss is not finite)");
    if (first_n < 50) first += v, ++first_n;
    last.push_back(v);
    if (last.size() > 50) last.erase(last.begin());
    recent = 0;
    for (double l : last) recent += l;
    recent /= last.size();
    ++result.steps;
    if (result.steps % 100 == 0 || result.steps == o.steps)
      say(fmt::format("duet step {}/{} loss {:.4f}", result.steps, o.steps, recent));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.first_loss = first_n ? first / first_n : 0.0;
  result.final_loss = recent;
  meta.training = {{"steps", result.steps},   {"loss", result.final_loss}, {"first_loss", result.first_loss},
                   {"seconds", result.seconds}, {"couples", result.couples}, {"frames", frames},
                   {"threads", result.threads}, {"batch", o.batch},        {"window_frames", window},
                   {"lr", o.lr},               {"mirror", o.mirror},       {"seed", o.seed},
                   {"change_weight", o.change_weight}, {"files", files}};
  ModelFile file;
  file.meta = {{"kind", kPartnerModelKind},
               {"family", "duet"},
               {"choreo_version", kChoreoVersion},
               {"duet", to_json(meta)}};
  net->eval();
  file.weights = save_weights(*net);
  write_model_file(out, file);
  return result;
}

}  // namespace choreo
