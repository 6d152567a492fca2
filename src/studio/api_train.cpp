// /api/train and /api/jobs/:id/{events,stop,resume}: training runs train_model (the CLI's entry
// point) on a background thread per job and streams its progress as server-sent events; the
// job's row records its TrainJobSettings, which /resume and Workspace::recover read back.
#include <chrono>
#include <filesystem>

#include "models/options.h"
#include "studio/ml_state.h"
#include "train/trainer.h"

namespace choreo::studio {
namespace fs = std::filesystem;

namespace {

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

// Starts a training job on a background thread. `settings` names the takes and the model's
// wanted name (made unique here) and, on a resume, the checkpoint it continues from.
std::shared_ptr<Job> start_training(Context& ctx, TrainJobSettings settings, ModelOptions options) {
  if (ctx.ml->shutting_down) throw ApiError(503, "the studio is shutting down");
  TrainRequest req;
  req.options = std::move(options);
  for (int64_t id : settings.take_ids)
    req.data.push_back(ctx.workspace->resolve(require_take(ctx, id).file));
  req.resume = settings.resumed_from.empty() ? "" : ctx.workspace->resolve(settings.resumed_from);
  req.serving = true;  // the thread policy keeps a core for the studio's HTTP threads
  ModelRecord model;
  model.name = ctx.workspace->unique_model_name(settings.model_name);
  model.family = to_string(req.options.family);
  model.file = ctx.workspace->reserve_model_file(model.name);
  model.trained_from = settings.take_ids;
  model.settings = settings.model_settings();
  req.out = ctx.workspace->resolve(model.file);
  settings.model_name = model.name;
  settings.model_file = model.file;

  JobRecord rec;
  rec.kind = "train";
  rec.status = "running";
  rec.settings = settings.to_json();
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

}  // namespace

void add_train_routes(httplib::Server& http, Context& ctx) {
  // The families the Train panel offers, from their descriptors (models/family.h).
  http.Get("/api/families", [](const httplib::Request&, httplib::Response& res) {
    nlohmann::json out = nlohmann::json::array();
    for (const FamilyInfo& f : families())
      out.push_back({{"name", f.name}, {"title", f.title}, {"summary", f.summary}});
    send_json(res, out);
  });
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
    TrainJobSettings job_settings;
    job_settings.family = to_string(family);
    job_settings.preset = preset;
    job_settings.options = settings;
    job_settings.take_ids = ids;
    job_settings.model_name =
        json_string(body, "name", require_take(ctx, ids[0]).name + "-" + to_string(family));
    auto job = start_training(ctx, std::move(job_settings), options);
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
    TrainJobSettings settings;
    std::optional<int64_t> model_id;
    {
      std::lock_guard<std::mutex> lock(old->mutex);
      if (!old->done)
        throw ApiError(409, "job " + std::to_string(old->record.id) + " is still running");
      settings = TrainJobSettings::from_json(old->record.settings);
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
    ModelOptions options = preset_options(family, settings.preset);
    apply_settings(options, settings.options, "resumed job settings");
    settings.family = model->family;
    settings.take_ids = model->trained_from;
    settings.model_name = model->name;
    settings.resumed_from = model->file;
    auto job = start_training(ctx, std::move(settings), options);
    send_json(res, {{"job", job_json(*job)}}, 202);
  });
}

}  // namespace choreo::studio
