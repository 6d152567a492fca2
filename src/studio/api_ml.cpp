// /api/train, /api/jobs/:id/{events,stop,resume}, /api/generate, /api/vary (+ /keep),
// /api/sample and the latent map: the studio's side of the ML layer. Every handler calls the
// same library entry points as the CLI (train_model, generate_rnn, vary_phrase, sample_phrases,
// encode_trajectory, decode_trajectory, perturb_trajectory); this file only keeps loaded models
// cached (each behind its own mutex), runs training on a background thread and streams its
// progress as server-sent events.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <list>
#include <map>
#include <mutex>
#include <random>
#include <thread>
#include <tuple>

#include "generate/latent_paths.h"
#include "generate/rnn_generate.h"
#include "generate/vae_vary.h"
#include "models/model.h"
#include "models/options.h"
#include "motion/error.h"
#include "studio/api.h"
#include "studio/take_io.h"
#include "train/trainer.h"

namespace choreo::studio {
namespace fs = std::filesystem;

namespace {

constexpr size_t kKeptVariations = 64;     // unkept variations remembered for "keep"
constexpr size_t kLatentMapPoints = 4000;  // training poses drawn on the map at most
constexpr int kMaxGenerateFrames = 10000;
constexpr int kMaxCount = 16;

constexpr size_t kCachedEncodings = 16;  // phrases per VAE whose encoding is kept

struct CachedModel {
  std::mutex mutex;  // a Model is used by one thread at a time; also guards `encodings`
  Model model;
  ModelRecord record;
  explicit CachedModel(Model m, ModelRecord r) : model(std::move(m)), record(std::move(r)) {}

  // The encoding of a phrase (take, start, frames) of the last few /api/vary calls: moving the
  // σ slider over one phrase only decodes. Take ids are never reused and takes never change,
  // so an entry cannot go stale. Call with `mutex` held.
  const PhraseEncoding& encoding(int64_t take, const Motion& source, int start, int frames) {
    const auto key = std::make_tuple(take, start, frames);
    auto it = encodings.find(key);
    if (it != encodings.end()) return it->second;
    PhraseEncoding e = encode_phrase(model, source, start, frames);
    if (encodings.size() >= kCachedEncodings) {
      encodings.erase(encoding_order.front());
      encoding_order.pop_front();
    }
    encoding_order.push_back(key);
    return encodings.emplace(key, std::move(e)).first->second;
  }
  std::map<std::tuple<int64_t, int, int>, PhraseEncoding> encodings;
  std::list<std::tuple<int64_t, int, int>> encoding_order;
};

// A variation or sample shown in the browser but not (yet) kept as a take.
struct Loose {
  Motion motion;
  NewTake info;
};

// The latent map of a pose AE: the PCA plane of its training poses and the scale that puts the
// projected points into [-1, 1] for drawing.
struct LatentMap {
  LatentPlane plane;
  float scale = 1.0f;
  nlohmann::json body;
};

struct Job {
  JobRecord record;
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::string> events;  // progress JSON, in order
  bool done = false;
  std::thread thread;
};

}  // namespace

struct MlState {
  std::mutex mutex;  // guards the maps below (not the models themselves)
  std::map<int64_t, std::shared_ptr<CachedModel>> models;
  std::map<std::string, Loose> loose;
  std::list<std::string> loose_order;
  std::map<int64_t, std::shared_ptr<LatentMap>> latent_maps;
  std::map<int64_t, std::shared_ptr<Job>> jobs;
  uint64_t next_loose = 1;
  std::atomic<bool> shutting_down{false};
};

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

namespace {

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
nlohmann::json loose_reply(Context& ctx, Motion motion, NewTake info, const std::string& name) {
  nlohmann::json v = {{"name", name},
                      {"frames", motion.frames},
                      {"points", motion.points},
                      {"seed", info.seed ? nlohmann::json(*info.seed) : nlohmann::json(nullptr)},
                      {"settings", info.settings}};
  v["meta"] = take_metadata(motion);
  v["data"] =
      std::vector<float>(motion.positions.begin(),
                         motion.positions.begin() + size_t(motion.frames) * motion.points * 3);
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
                       const nlohmann::json& settings, uint64_t seed) {
  NewTake info;
  info.kind = "generated";
  info.format = "json";
  info.model_id = model.id;
  info.parent_id = parent;
  info.settings = settings;
  info.settings["model"] = model.name;
  info.seed = int64_t(seed & 0x7fffffffffffffffull);
  return info;
}

// --- training ------------------------------------------------------------------------------

void publish(Job& job, const nlohmann::json& event) {
  std::lock_guard<std::mutex> lock(job.mutex);
  job.record.progress = event;
  job.events.push_back(event.dump());
  job.changed.notify_all();
}

void run_training(Context ctx, std::shared_ptr<Job> job, TrainRequest req, ModelRecord model) {
  auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  TrainCallbacks cb;
  cb.stop = &job->stop;
  cb.on_progress = [&](const TrainProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!p.validated && now - last < std::chrono::milliseconds(100) && p.step != p.total_steps)
      return;
    last = now;
    const nlohmann::json event = {{"epoch", p.epoch},
                                  {"step", p.step},
                                  {"total_steps", p.total_steps},
                                  {"loss", p.loss},
                                  {"val_loss", p.val_loss},
                                  {"best_val_loss", p.best_val_loss},
                                  {"frames_per_second", p.frames_per_second},
                                  {"eta_seconds", p.eta_seconds}};
    publish(*job, event);
  };
  JobRecord rec;
  {
    std::lock_guard<std::mutex> lock(job->mutex);
    rec = job->record;
  }
  try {
    const TrainResult r = train_model(req, cb);
    rec.status = r.status == TrainStatus::Finished      ? "finished"
                 : r.status == TrainStatus::Interrupted ? "stopped"
                                                        : "failed";
    rec.message = r.message;
    std::error_code ec;
    if (fs::exists(req.out, ec)) {
      model.metrics = {{"steps", r.steps},
                       {"final_loss", r.final_loss},
                       {"best_val_loss", r.best_val_loss},
                       {"seconds", r.seconds},
                       {"train_frames", r.train_frames},
                       {"status", rec.status}};
      const ModelRecord added = ctx.workspace->add_model(model);
      rec.model_id = added.id;
    }
  } catch (const std::exception& e) {
    rec.status = "failed";
    rec.message = e.what();
  }
  {
    std::lock_guard<std::mutex> lock(job->mutex);
    rec.progress = job->record.progress;
  }
  try {
    ctx.workspace->update_job(rec);
  } catch (const std::exception&) {
    // The catalogue is gone (server shutting down): the events still say how it ended.
  }
  std::lock_guard<std::mutex> lock(job->mutex);
  job->record = rec;
  job->done = true;
  job->changed.notify_all();
}

std::shared_ptr<Job> start_training(Context& ctx, const std::vector<int64_t>& take_ids,
                                    ModelOptions options, const std::string& name,
                                    const std::string& resume_from, nlohmann::json settings) {
  if (ctx.ml->shutting_down) throw ApiError(503, "the studio is shutting down");
  TrainRequest req;
  req.options = std::move(options);
  for (int64_t id : take_ids)
    req.data.push_back(ctx.workspace->resolve(require_take(ctx, id).file));
  req.resume = resume_from;
  req.serving = true;  // the thread policy keeps a core for the studio's HTTP threads
  ModelRecord model;
  model.name = ctx.workspace->unique_model_name(name);
  model.family = to_string(req.options.family);
  model.file = ctx.workspace->reserve_model_file(model.name);
  model.trained_from = take_ids;
  model.settings = settings;
  req.out = ctx.workspace->resolve(model.file);

  JobRecord rec;
  rec.kind = "train";
  rec.status = "running";
  rec.settings = settings;
  rec.settings["take_ids"] = take_ids;
  rec.settings["model_name"] = model.name;
  rec.settings["model_file"] = model.file;
  if (!resume_from.empty()) rec.settings["resumed_from"] = resume_from;
  auto job = std::make_shared<Job>();
  job->record = ctx.workspace->add_job(rec);
  {
    // The shutdown check, the map entry and the thread all under the maps' lock: stop_ml_jobs
    // sets shutting_down and then collects the jobs under this lock, so it either finds this
    // job with its thread already assigned (and joins it) or this request sees the flag.
    // Assigning job->thread after the lock raced with stop_ml_jobs reading it to join.
    std::lock_guard<std::mutex> lock(ctx.ml->mutex);
    if (!ctx.ml->shutting_down) {
      ctx.ml->jobs[job->record.id] = job;
      job->thread = std::thread(run_training, ctx, job, std::move(req), std::move(model));
      return job;
    }
  }
  rec = job->record;
  rec.status = "failed";
  rec.message = "the studio shut down before training started";
  try {
    ctx.workspace->update_job(rec);
  } catch (const std::exception&) {
    // The catalogue is closing too: the row stays 'running', which --check reports.
  }
  throw ApiError(503, "the studio is shutting down");
}

std::shared_ptr<Job> find_job(Context& ctx, int64_t id) {
  std::lock_guard<std::mutex> lock(ctx.ml->mutex);
  auto it = ctx.ml->jobs.find(id);
  if (it == ctx.ml->jobs.end())
    throw ApiError(404, "no running or recent job with id " + std::to_string(id));
  return it->second;
}

nlohmann::json job_json(Job& job) {
  std::lock_guard<std::mutex> lock(job.mutex);
  return job.record.to_json();
}

// --- latent map ------------------------------------------------------------------------------

std::shared_ptr<LatentMap> latent_map(Context& ctx, CachedModel& m) {
  {
    std::lock_guard<std::mutex> lock(ctx.ml->mutex);
    auto it = ctx.ml->latent_maps.find(m.record.id);
    if (it != ctx.ml->latent_maps.end()) return it->second;
  }
  std::vector<float> codes;
  std::vector<float> times;
  int rows = 0;
  const int latent = m.model.latent();
  for (int64_t id : m.record.trained_from) {
    if (!ctx.workspace->find_take(id)) continue;  // deleted since: its poses are no longer known
    const auto take = ctx.workspace->load_take(id);
    LatentTrajectory tr;
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      tr = encode_trajectory(m.model, *take);
    }
    codes.insert(codes.end(), tr.codes.begin(), tr.codes.end());
    for (int f = 0; f < tr.frames; ++f)
      times.push_back(tr.frames > 1 ? float(f) / (tr.frames - 1) : 0.0f);
    rows += tr.frames;
  }
  if (rows < 2)
    throw ApiError(409, "model " + std::to_string(m.record.id) + " (" + m.record.name +
                            "): none of the takes it was trained on are in the workspace any more");
  auto map = std::make_shared<LatentMap>();
  map->plane = fit_latent_plane(codes, rows, latent);
  const std::vector<float> p2 = project_to_plane(map->plane, codes, rows);
  float extent = 1e-6f;
  for (float v : p2) extent = std::max(extent, std::abs(v));
  map->scale = 0.95f / extent;
  const int stride = std::max(1, int((rows + kLatentMapPoints - 1) / kLatentMapPoints));
  nlohmann::json points = nlohmann::json::array(), t = nlohmann::json::array();
  for (int r = 0; r < rows; r += stride) {
    points.push_back({p2[size_t(r) * 2] * map->scale, p2[size_t(r) * 2 + 1] * map->scale});
    t.push_back(times[r]);
  }
  map->body = {
      {"model_id", m.record.id}, {"poses", rows}, {"points", points}, {"t", t}, {"latent", latent}};
  std::lock_guard<std::mutex> lock(ctx.ml->mutex);
  return ctx.ml->latent_maps.emplace(m.record.id, map).first->second;
}

}  // namespace

void add_ml_routes(httplib::Server& http, Context& ctx) {
  http.Post("/api/train", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    if (!body.contains("take_ids") || !body["take_ids"].is_array() || body["take_ids"].empty())
      throw ApiError(400, "'take_ids' must be a non-empty array of take ids");
    std::vector<int64_t> ids;
    for (const auto& v : body["take_ids"]) {
      if (!v.is_number_integer()) throw ApiError(400, "'take_ids' must hold integers");
      ids.push_back(v.get<int64_t>());
    }
    const Family family = parse_family(json_string(body, "family", "pose-ae"));
    const std::string preset = json_string(body, "preset", "quick");
    ModelOptions options = preset_options(family, preset);
    nlohmann::json settings =
        body.contains("settings") ? body["settings"] : nlohmann::json::object();
    if (!settings.is_object())
      throw ApiError(400, "'settings' must be an object of training settings");
    if (body.contains("steps")) settings["steps"] = json_integer(body, "steps", 0);
    apply_settings(options, settings, "/api/train settings");
    validate(options);
    nlohmann::json recorded = settings;
    recorded["family"] = to_string(family);
    recorded["preset"] = preset;
    const std::string name =
        json_string(body, "name", require_take(ctx, ids[0]).name + "-" + to_string(family));
    auto job = start_training(ctx, ids, options, name, "", recorded);
    send_json(res, {{"job", job_json(*job)}}, 202);
  });

  http.Get(R"(/api/jobs/([^/]+)/events)",
           [&ctx](const httplib::Request& req, httplib::Response& res) {
             auto job = find_job(ctx, path_id(req));
             auto ml = ctx.ml;
             auto sent = std::make_shared<size_t>(0);
             res.set_header("Cache-Control", "no-cache");
             res.set_chunked_content_provider(
                 "text/event-stream", [job, ml, sent](size_t, httplib::DataSink& sink) {
                   std::unique_lock<std::mutex> lock(job->mutex);
                   job->changed.wait_for(lock, std::chrono::seconds(1),
                                         [&] { return job->events.size() > *sent || job->done; });
                   std::string out;
                   for (; *sent < job->events.size(); ++*sent)
                     out += "event: progress\ndata: " + job->events[*sent] + "\n\n";
                   const bool done = job->done;
                   const std::string end = done ? job->record.to_json().dump() : "";
                   lock.unlock();
                   if (out.empty() && !done) out = ": keep-alive\n\n";
                   if (!sink.write(out.data(), out.size())) return false;
                   if (done) {
                     const std::string last = "event: end\ndata: " + end + "\n\n";
                     sink.write(last.data(), last.size());
                     sink.done();
                     return true;
                   }
                   return !ml->shutting_down.load();
                 });
           });

  http.Post(R"(/api/jobs/([^/]+)/stop)",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              auto job = find_job(ctx, path_id(req));
              job->stop = true;
              send_json(res, {{"job", job_json(*job)}});
            });

  http.Post(R"(/api/jobs/([^/]+)/resume)", [&ctx](const httplib::Request& req,
                                                  httplib::Response& res) {
    auto old = find_job(ctx, path_id(req));
    nlohmann::json settings;
    std::optional<int64_t> model_id;
    {
      std::lock_guard<std::mutex> lock(old->mutex);
      if (!old->done)
        throw ApiError(409, "job " + std::to_string(old->record.id) + " is still running");
      settings = old->record.settings;
      model_id = old->record.model_id;
    }
    if (!model_id)
      throw ApiError(409,
                     "job " + std::to_string(old->record.id) + " left no model to resume from");
    const auto model = ctx.workspace->find_model(*model_id);
    if (!model)
      throw ApiError(404, "the model of job " + std::to_string(old->record.id) + " was deleted");
    // A resumed run writes a new model file: the stopped one stays as it was.
    const Family family = parse_family(model->family);
    ModelOptions options = preset_options(family, settings.value("preset", "quick"));
    nlohmann::json flat = settings;
    for (const char* key :
         {"family", "preset", "take_ids", "model_name", "model_file", "resumed_from"})
      flat.erase(key);
    apply_settings(options, flat, "resumed job settings");
    auto job = start_training(ctx, model->trained_from, options, model->name,
                              ctx.workspace->resolve(model->file), settings);
    send_json(res, {{"job", job_json(*job)}}, 202);
  });

  http.Post("/api/generate", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::Rnn, "/api/generate");
    RnnGenerateOptions o;
    o.frames = bounded(body, "frames", 120, 1, kMaxGenerateFrames);
    o.count = bounded(body, "count", 1, 1, kMaxCount);
    o.temperature = float(json_number(body, "temperature", o.temperature));
    o.sigma_scale = float(json_number(body, "sigma_scale", o.sigma_scale));
    o.seed = seed_of(body);
    std::optional<int64_t> parent;
    std::shared_ptr<const Motion> prompt;
    int start = 0;
    if (body.contains("take_id") && !body["take_id"].is_null()) {
      parent = take_id_of(body);
      require_take(ctx, *parent);
      prompt = ctx.workspace->load_take(*parent);
      // "seed_frames": continue after this frame (the model reads the lookback frames before it).
      const int after =
          bounded(body, "seed_frames", std::min(prompt->frames, 30), 1, prompt->frames);
      start = std::max(0, after - m->model.lookback());
    }
    RnnGenerated g;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      g = generate_rnn(m->model, prompt.get(), start, o);
    }
    nlohmann::json takes = nlohmann::json::array();
    for (size_t k = 0; k < g.takes.size(); ++k) {
      const nlohmann::json settings = {{"kind", "continue"},
                                       {"frames", o.frames},
                                       {"temperature", o.temperature},
                                       {"prompt_start", start},
                                       {"context", g.context}};
      NewTake info = generated_info(m->record, parent, settings, o.seed + k);
      const std::string base = parent ? require_take(ctx, *parent).name : m->record.name;
      info.name = base + "-continued";
      takes.push_back(ctx.workspace->add_take(g.takes[k], info).to_json());
    }
    send_json(res, {{"take", takes[0]}, {"takes", takes}}, 201);
  });

  http.Post("/api/vary", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::SeqVae, "/api/vary");
    const int64_t take_id = take_id_of(body);
    const TakeRecord t = require_take(ctx, take_id);
    const auto source = ctx.workspace->load_take(take_id);
    VaryOptions o;
    o.sigma = float(json_number(body, "sigma", 1.0));
    if (o.sigma < 0 || o.sigma > 10) throw ApiError(400, "'sigma' must be between 0 and 10");
    o.count = bounded(body, "count", 1, 1, kMaxCount);
    o.seed = seed_of(body);
    const int l = m->model.seq_len();
    if (source->frames < l)
      throw ApiError(400, "take " + std::to_string(take_id) + " (" + t.name + ") has " +
                              std::to_string(source->frames) +
                              " frames; the model varies phrases of " + std::to_string(l));
    // The phrase starting at the frame on stage, moved back so that a whole phrase fits.
    const int start =
        int(std::clamp<int64_t>(json_integer(body, "start", 0), 0, source->frames - l));
    const int frames = bounded(body, "frames", l, l, source->frames - start);
    std::vector<Motion> out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      out = vary_encoded(m->model, m->encoding(take_id, *source, start, frames), o);
    }
    nlohmann::json list = nlohmann::json::array();
    for (size_t k = 0; k < out.size(); ++k) {
      char sigma[16];
      std::snprintf(sigma, sizeof sigma, "%.2f", o.sigma);
      const nlohmann::json settings = {
          {"kind", "vary"}, {"sigma", o.sigma}, {"start", start}, {"frames", frames}};
      list.push_back(loose_reply(ctx, std::move(out[k]),
                                 generated_info(m->record, take_id, settings, o.seed + k),
                                 t.name + "-vary-s" + sigma));
    }
    send_json(res, {{"variations", list}, {"start", start}});
  });

  http.Post("/api/vary/keep", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    const std::string vid = json_string(body, "vid", "");
    Loose loose;
    {
      std::lock_guard<std::mutex> lock(ctx.ml->mutex);
      auto it = ctx.ml->loose.find(vid);
      if (it == ctx.ml->loose.end())
        throw ApiError(404, "no variation '" + vid + "' to keep (only the last " +
                                std::to_string(kKeptVariations) + " are remembered)");
      loose = it->second;
    }
    send_json(res, {{"take", ctx.workspace->add_take(loose.motion, loose.info).to_json()}}, 201);
  });

  http.Post("/api/sample", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::SeqVae, "/api/sample");
    const int count = bounded(body, "count", 1, 1, kMaxCount);
    const float sigma = float(json_number(body, "sigma", 1.0));
    if (sigma < 0 || sigma > 10) throw ApiError(400, "'sigma' must be between 0 and 10");
    const uint64_t seed = seed_of(body);
    std::vector<Motion> out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      out = sample_phrases(m->model, count, sigma, seed);
    }
    nlohmann::json list = nlohmann::json::array();
    for (size_t k = 0; k < out.size(); ++k)
      list.push_back(loose_reply(
          ctx, std::move(out[k]),
          generated_info(m->record, std::nullopt, {{"kind", "sample"}, {"sigma", sigma}}, seed + k),
          m->record.name + "-sample"));
    send_json(res, {{"variations", list}});
  });

  http.Get(
      R"(/api/models/([^/]+)/latent)", [&ctx](const httplib::Request& req, httplib::Response& res) {
        auto m = cached_model(ctx, {{"model_id", path_id(req)}});
        require_family(*m, Family::PoseAe, "the latent map");
        auto map = latent_map(ctx, *m);
        nlohmann::json body = map->body;
        if (req.has_param("take_id")) {
          const int64_t id = std::stoll(req.get_param_value("take_id"));
          const auto take = ctx.workspace->load_take(require_take(ctx, id).id);
          LatentTrajectory tr;
          {
            std::lock_guard<std::mutex> lock(m->mutex);
            tr = encode_trajectory(m->model, *take);
          }
          const std::vector<float> p2 = project_to_plane(map->plane, tr.codes, tr.frames);
          nlohmann::json path = nlohmann::json::array();
          for (int f = 0; f < tr.frames; ++f)
            path.push_back({p2[size_t(f) * 2] * map->scale, p2[size_t(f) * 2 + 1] * map->scale});
          body["take_path"] = path;
        }
        send_json(res, body);
      });

  http.Post("/api/latent/decode", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::PoseAe, "/api/latent/decode");
    if (!body.contains("path") || !body["path"].is_array() || body["path"].size() < 2)
      throw ApiError(400, "'path' must be an array of at least two [x, y] points");
    auto map = latent_map(ctx, *m);
    std::vector<float> points;
    for (const auto& p : body["path"]) {
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        throw ApiError(400, "'path' points must be [x, y] number pairs");
      points.push_back(p[0].get<float>() / map->scale);
      points.push_back(p[1].get<float>() / map->scale);
    }
    const int frames = bounded(body, "frames", 120, 2, kMaxGenerateFrames);
    const int rows = int(points.size() / 2);
    const std::vector<float> smooth = resample_path(points, rows, 2, frames);
    const std::vector<float> codes = lift_from_plane(map->plane, smooth, frames);
    Motion dance;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      dance = decode_trajectory(m->model, codes, frames, nullptr);
    }
    const nlohmann::json settings = {
        {"kind", "latent-path"}, {"path", body["path"]}, {"frames", frames}};
    send_json(
        res,
        {{"variations",
          {loose_reply(ctx, std::move(dance), generated_info(m->record, std::nullopt, settings, 0),
                       m->record.name + "-drawn")}}});
  });

  http.Post("/api/latent/perturb", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::PoseAe, "/api/latent/perturb");
    const int64_t take_id = take_id_of(body);
    const TakeRecord t = require_take(ctx, take_id);
    const auto take = ctx.workspace->load_take(take_id);
    Perturbation p;
    p.amplitude = float(json_number(body, "amplitude", 0.5));
    p.frequency = float(json_number(body, "frequency", 1.0));
    p.seed = seed_of(body);
    Motion out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      const LatentTrajectory tr = encode_trajectory(m->model, *take);
      const std::vector<float> codes =
          perturb_trajectory(tr.codes, tr.frames, tr.latent, p, take->fps);
      out = decode_trajectory(m->model, codes, tr.frames, &tr.transforms);
    }
    const nlohmann::json settings = {
        {"kind", "perturb"}, {"amplitude", p.amplitude}, {"frequency", p.frequency}};
    send_json(
        res,
        {{"variations",
          {loose_reply(ctx, std::move(out), generated_info(m->record, take_id, settings, p.seed),
                       t.name + "-perturbed")}}});
  });
}

}  // namespace choreo::studio
