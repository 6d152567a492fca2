#include "train/evaluate.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <thread>

#include "models/lstm_bptt.h"  // cpu_has_bf16_matmul
#include "models/model.h"
#include "models/model_impl.h"
#include "models/network.h"
#include "motion/error.h"
#include "preprocess/windows.h"
#include "train/corpus.h"
#include "train/families/family_training.h"
#include "train/thread_policy.h"

namespace choreo {

nlohmann::json EvalResult::to_json() const {
  nlohmann::json j = {{"family", choreo::to_string(family)},
                      {"frames", frames},
                      {"windows", windows},
                      {"mpjpe", mpjpe},
                      {"mpjpe_mm", mpjpe_mm ? nlohmann::json(*mpjpe_mm) : nlohmann::json(nullptr)},
                      {"nll", nll ? nlohmann::json(*nll) : nlohmann::json(nullptr)},
                      {"unit", unit}};
  if (encoder_mpjpe) {
    j["encoder_mpjpe"] = *encoder_mpjpe;
    j["encoder_mpjpe_mm"] = encoder_mpjpe_mm ? nlohmann::json(*encoder_mpjpe_mm) : nlohmann::json(nullptr);
  }
  return j;
}

EvalResult evaluate_model(const EvalRequest& req) {
  Model model = Model::load(req.model, req.device);
  const ModelImpl& m = ModelInternals::of(model);
  const ModelOptions& o = m.meta.options;
  // Evaluation batches are large (thousands of windows at once): every idle core pays, in the
  // pool that does the model's products (the other one thread, as in training). The busy cores
  // are sampled (200 ms) only when no count was asked for.
  ThreadChoice threads;
  threads.pool = compute_pool(o, cpu_has_bf16_matmul());
  if (req.threads > 0) {
    threads.threads = req.threads;
  } else {
    const ThreadMachine machine = current_machine();
    threads.threads = std::max(1, machine.cores - machine.busy_cores);
  }
  set_compute_threads(threads.torch_threads(), threads.blas_threads());
  Corpus corpus = load_corpus(req.data, req.read, m.meta.pipeline.options, &m.meta.pipeline);
  torch::NoGradGuard no_grad;

  torch::Tensor canon =
      torch::from_blob(corpus.data.data(), {corpus.rows, corpus.dims}, torch::kFloat32).clone();
  const std::vector<float> steps =
      m.meta.travels() ? corpus_travel_steps(corpus, m.meta.travel_point) : std::vector<float>();
  torch::Tensor data = model_space_rows(canon, m.meta.pca, m.meta.travels() ? steps.data() : nullptr,
                                        m.meta.travel_gain);
  canon = canon.to(m.device);
  data = data.to(m.device);

  const FamilyTraining& family = family_training(o.family);
  // Held out as the trainer validated it: the same windows, and for the default the same split.
  const TrainingWindows shape = family.windows(o);
  const int length = shape.val_length;
  double val = req.all_frames ? 0.0 : o.common.val_split;
  WindowSplit split = split_windows(corpus.frames_per_take, length, shape.val_stride, val);
  std::vector<Window> windows = req.all_frames ? split.train : split.validation;
  if (windows.empty())
    throw_bad_input(corpus.files.front(),
                    fmt::format("no {} window of {} frames to evaluate", req.all_frames ? "" : "held-out",
                                length));
  std::vector<int64_t> s;
  for (const Window& w : windows) s.push_back(corpus.offsets[size_t(w.take)] + w.start);
  torch::Tensor starts = torch::tensor(s, torch::kInt64).to(m.device);

  EvalResult r;
  r.family = o.family;
  r.windows = starts.size(0);
  r.unit = to_string(m.meta.pipeline.unit);
  LossSetup setup{o, m.meta.pipeline, m.dims, data.size(1)};
  const EvalData batch{m, setup, canon, data};
  EvalSums sums;
  const int64_t kBatch = 512;
  for (int64_t i = 0; i < starts.size(0); i += kBatch)
    family.score(batch, starts.narrow(0, i, std::min(kBatch, starts.size(0) - i)), sums);
  r.frames = sums.frames;
  // canonical = (source - shift) * scale: distances in source units are canonical / scale.
  const double scored = double(sums.frames) * m.points, scale = m.meta.pipeline.scale;
  r.mpjpe = sums.point_error / scored / scale;
  if (sums.encoder_scored) r.encoder_mpjpe = sums.encoder_point_error / scored / scale;
  double mm = millimetres_per_unit(m.meta.pipeline.unit);
  if (mm > 0) r.mpjpe_mm = r.mpjpe * mm;
  if (mm > 0 && r.encoder_mpjpe) r.encoder_mpjpe_mm = *r.encoder_mpjpe * mm;
  if (family.reports_nll) r.nll = sums.nll / double(r.windows);
  return r;
}

}  // namespace choreo
