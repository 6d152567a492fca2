// The ML routes' shared state and request helpers (see ml_state.h).
#include "studio/ml_state.h"

#include <algorithm>
#include <random>

#include "motion/error.h"
#include "studio/take_io.h"

namespace choreo::studio {

std::shared_ptr<MlState> make_ml_state() { return std::make_shared<MlState>(); }

void stop_ml_jobs(MlState& ml) {
  ml.shutting_down = true;
  std::vector<std::shared_ptr<Job>> jobs;
  {
    std::lock_guard<std::mutex> lock(ml.mutex);
    for (auto& [id, job] : ml.jobs) jobs.push_back(job);
  }
  for (auto& job : jobs) {
    job->stop = true;
    job->changed.notify_all();
  }
  for (auto& job : jobs)
    if (job->thread.joinable()) job->thread.join();
}

std::shared_ptr<CachedModel> cached_model(Context& ctx, const nlohmann::json& body) {
  if (!body.contains("model_id") || !body["model_id"].is_number_integer())
    throw ApiError(400, "'model_id' must be the id of a model (see GET /api/models)");
  const int64_t id = body["model_id"].get<int64_t>();
  {
    std::lock_guard<std::mutex> lock(ctx.ml->mutex);
    auto it = ctx.ml->models.find(id);
    if (it != ctx.ml->models.end()) return it->second;
  }
  auto record = ctx.workspace->find_model(id);
  if (!record) throw ApiError(404, "no model with id " + std::to_string(id));
  // Loading outside the maps' lock: another request may load the same model meanwhile, and
  // the first one stored wins.
  auto entry =
      std::make_shared<CachedModel>(Model::load(ctx.workspace->resolve(record->file)), *record);
  std::lock_guard<std::mutex> lock(ctx.ml->mutex);
  return ctx.ml->models.emplace(id, entry).first->second;
}

void require_family(const CachedModel& m, Family family, const char* what) {
  if (m.model.family() != family)
    throw ApiError(400, std::string(what) + " needs a " + to_string(family) + " model; model " +
                            std::to_string(m.record.id) + " (" + m.record.name + ") is " +
                            to_string(m.model.family()));
}

int64_t take_id_of(const nlohmann::json& body) {
  if (!body.contains("take_id") || !body["take_id"].is_number_integer())
    throw ApiError(400, "'take_id' must be the id of a take");
  return body["take_id"].get<int64_t>();
}

uint64_t seed_of(const nlohmann::json& body) {
  if (body.contains("seed") && !body["seed"].is_null()) {
    if (!body["seed"].is_number_unsigned())
      throw ApiError(400, "'seed' must be a non-negative integer");
    return body["seed"].get<uint64_t>();
  }
  // A fresh seed each time: letting go of the σ slider should show something new.
  std::random_device rd;
  return (uint64_t(rd()) << 20) ^ rd();
}

int bounded(const nlohmann::json& body, const char* key, int fallback, int lo, int hi) {
  const int64_t v = json_integer(body, key, fallback);
  if (v < lo || v > hi)
    throw ApiError(400, std::string("'") + key + "' must be between " + std::to_string(lo) +
                            " and " + std::to_string(hi) + ", got " + std::to_string(v));
  return int(v);
}

// Remembers the motion for a later "keep" and returns what the browser draws: metadata and the
// frames as a flat float array (NaN never occurs in generated motion).
nlohmann::json loose_reply(Context& ctx, Motion motion, NewTake info, const std::string& name,
                           int first, int count) {
  nlohmann::json v = {{"name", name},
                      {"frames", motion.frames},
                      {"points", motion.points},
                      {"seed", info.seed ? nlohmann::json(*info.seed) : nlohmann::json(nullptr)},
                      {"settings", info.settings}};
  v["meta"] = take_metadata(motion);
  first = std::clamp(first, 0, motion.frames);
  count = count < 0 ? motion.frames - first : std::min(count, motion.frames - first);
  const size_t frame = size_t(motion.points) * 3;
  v["data"] = std::vector<float>(motion.positions.begin() + long(first * frame),
                                 motion.positions.begin() + long((first + count) * frame));
  if (first > 0 || count < motion.frames) {
    v["data_start"] = first;
    v["data_frames"] = count;
  }
  std::lock_guard<std::mutex> lock(ctx.ml->mutex);
  const std::string vid = "v" + std::to_string(ctx.ml->next_loose++);
  info.name = name;
  ctx.ml->loose.emplace(vid, Loose{std::move(motion), std::move(info)});
  ctx.ml->loose_order.push_back(vid);
  while (ctx.ml->loose_order.size() > kKeptVariations) {
    ctx.ml->loose.erase(ctx.ml->loose_order.front());
    ctx.ml->loose_order.pop_front();
  }
  v["vid"] = vid;
  return v;
}

NewTake generated_info(const ModelRecord& model, std::optional<int64_t> parent,
                       GeneratedTakeRecord record, uint64_t seed) {
  NewTake info;
  info.kind = "generated";
  info.format = "json";
  info.model_id = model.id;
  info.parent_id = parent;
  record.model = model.name;
  info.settings = record.to_json();
  info.seed = int64_t(seed & 0x7fffffffffffffffull);
  return info;
}

}  // namespace choreo::studio
