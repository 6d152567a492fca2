// /api/takes, /api/import and /api/formats: the data side of the studio (no LibTorch). Each
// handler parses the request, calls the motion library or the workspace, and replies.
#include <cmath>
#include <cstring>
#include <filesystem>

#include "motion/error.h"
#include "motion/io.h"
#include "studio/api.h"
#include "studio/take_io.h"

namespace choreo::studio {
namespace fs = std::filesystem;

nlohmann::json parse_json_body(const httplib::Request& req) {
  if (req.body.empty()) throw ApiError(400, req.path + ": empty body, expected a JSON object");
  nlohmann::json body = nlohmann::json::parse(req.body, nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded()) throw ApiError(400, req.path + ": body is not valid JSON");
  if (!body.is_object()) throw ApiError(400, req.path + ": expected a JSON object");
  return body;
}

int64_t path_id(const httplib::Request& req, int index) {
  const std::string text = req.matches[index];
  try {
    size_t used = 0;
    const long long id = std::stoll(text, &used);
    if (used == text.size()) return id;
  } catch (const std::exception&) {
  }
  throw ApiError(400, req.path + ": '" + text + "' is not an id");
}

int64_t query_id(const httplib::Request& req, const char* key) {
  const std::string text = req.get_param_value(key);
  try {
    size_t used = 0;
    const long long id = std::stoll(text, &used);
    if (used == text.size()) return id;
  } catch (const std::exception&) {
  }
  throw ApiError(400, std::string("?") + key + "=" + text + ": expected a numeric id");
}

double json_number(const nlohmann::json& body, const char* key, double fallback) {
  if (!body.contains(key)) return fallback;
  const auto& v = body[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw ApiError(400, std::string("'") + key + "' must be a finite number");
  return v.get<double>();
}

int64_t json_integer(const nlohmann::json& body, const char* key, int64_t fallback) {
  if (!body.contains(key)) return fallback;
  const auto& v = body[key];
  if (!v.is_number_integer()) throw ApiError(400, std::string("'") + key + "' must be an integer");
  return v.get<int64_t>();
}

std::string json_string(const nlohmann::json& body, const char* key, const std::string& fallback) {
  if (!body.contains(key)) return fallback;
  const auto& v = body[key];
  if (!v.is_string()) throw ApiError(400, std::string("'") + key + "' must be a string");
  return v.get<std::string>();
}

TakeRecord require_take(Context& ctx, int64_t id) {
  auto t = ctx.workspace->find_take(id);
  if (!t) throw ApiError(404, "no take with id " + std::to_string(id));
  return *t;
}

namespace {

// A query parameter as a number; ApiError(400) when present but not one.
double query_number(const httplib::Request& req, const char* key, double fallback) {
  if (!req.has_param(key)) return fallback;
  const std::string text = req.get_param_value(key);
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw ApiError(400, std::string("?") + key + "=" + text + ": expected a number");
}

ReadOptions read_options_from(const httplib::Request& req) {
  ReadOptions options;
  options.fps = float(query_number(req, "fps", 0.0));
  if (req.has_param("npy_layout")) options.npy_layout = req.get_param_value("npy_layout");
  options.channels = int(query_number(req, "channels", 3));
  options.bvh_end_sites =
      req.has_param("bvh_end_sites") && req.get_param_value("bvh_end_sites") != "0";
  return options;
}

void import_one(Context& ctx, const std::string& filename, const std::string& bytes,
                const ReadOptions& options, const std::string& name, httplib::Response& res) {
  const std::string base = fs::path(filename).filename().string();
  if (base.empty() || base == "." || base == "..")
    throw ApiError(400,
                   "upload has no file name; send it as multipart field 'file' with a "
                   "filename, or as the raw body with ?name=take.bvh");
  Motion motion = decode_motion(bytes, base, options);
  NewTake info;
  info.name = name;
  info.source = base;
  info.format = to_string(format_from_path(base));
  const TakeRecord t = ctx.workspace->add_take(motion, info);
  send_json(res, {{"take", t.to_json()}}, 201);
}

}  // namespace

void add_take_routes(httplib::Server& http, Context& ctx) {
  http.Get("/api/formats",
           [](const httplib::Request&, httplib::Response& res) { send_json(res, formats_json()); });

  http.Get("/api/takes", [&ctx](const httplib::Request&, httplib::Response& res) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& t : ctx.workspace->list_takes()) list.push_back(t.to_json());
    send_json(res, {{"takes", list}});
  });

  http.Get(R"(/api/takes/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const TakeRecord t = require_take(ctx, path_id(req));
    const auto motion = ctx.workspace->load_take(t.id);
    nlohmann::json j = t.to_json();
    j.update(take_metadata(*motion));
    send_json(res, j);
  });

  http.Get(R"(/api/takes/([^/]+)/frames)",
           [&ctx](const httplib::Request& req, httplib::Response& res) {
             const TakeRecord t = require_take(ctx, path_id(req));
             const auto motion = ctx.workspace->load_take(t.id);
             res.set_header("X-Frames", std::to_string(motion->frames));
             res.set_header("X-Points", std::to_string(motion->points));
             res.set_header("X-Fps", std::to_string(motion->fps));
             res.set_content(frames_little_endian(*motion), "application/octet-stream");
           });

  http.Get(
      R"(/api/takes/([^/]+)/export)", [&ctx](const httplib::Request& req, httplib::Response& res) {
        const TakeRecord t = require_take(ctx, path_id(req));
        const std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
        const std::string rig = req.has_param("rig") ? req.get_param_value("rig") : "source";
        const auto motion = ctx.workspace->load_take(t.id);
        ExportedFile file;
        try {
          file = export_motion(*motion, format, t.name, rig);
        } catch (const Error& e) {
          // The take cannot be written as BVH (no skeleton, unknown markers): say why.
          const FormatInfo* f = find_format(format);
          if (f && f->fitted && e.kind() != ErrorKind::Io && e.kind() != ErrorKind::BadArgument)
            throw ApiError(422, e.what());
          throw;
        }
        res.set_header("Content-Disposition",
                       "attachment; filename=\"" + slug(t.name) + "." + file.extension + "\"");
        res.set_content(file.bytes, file.content_type.c_str());
      });

  http.Patch(R"(/api/takes/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const int64_t id = path_id(req);
    require_take(ctx, id);
    const nlohmann::json body = parse_json_body(req);
    TakePatch patch;
    for (const auto& [key, value] : body.items()) {
      if (key == "name") {
        if (!value.is_string()) throw ApiError(400, "'name' must be a string");
        patch.name = value.get<std::string>();
      } else if (key == "notes") {
        if (!value.is_string()) throw ApiError(400, "'notes' must be a string");
        patch.notes = value.get<std::string>();
      } else if (key == "favourite") {
        if (!value.is_boolean()) throw ApiError(400, "'favourite' must be true or false");
        patch.favourite = value.get<bool>();
      } else {
        throw ApiError(
            400, "unknown field '" + key + "'; a take's name, notes and favourite can change");
      }
    }
    if (patch.name) {
      for (const auto& other : ctx.workspace->list_takes())
        if (other.name == *patch.name && other.id != id)
          throw ApiError(409, "a take named '" + *patch.name + "' already exists (id " +
                                  std::to_string(other.id) + ")");
    }
    send_json(res, {{"take", ctx.workspace->update_take(id, patch).to_json()}});
  });

  http.Delete(R"(/api/takes/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const int64_t id = path_id(req);
    if (!ctx.workspace->delete_take(id))
      throw ApiError(404, "no take with id " + std::to_string(id));
    send_json(res, {{"deleted", id}});
  });

  http.Post("/api/import", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const ReadOptions options = read_options_from(req);
    const std::string name = req.has_param("take_name") ? req.get_param_value("take_name") : "";
    if (req.is_multipart_form_data()) {
      if (!req.has_file("file")) throw ApiError(400, "multipart upload has no field named 'file'");
      const httplib::MultipartFormData file = req.get_file_value("file");
      import_one(ctx, file.filename, file.content, options, name, res);
      return;
    }
    if (!req.has_param("name"))
      throw ApiError(400, "raw upload needs ?name=FILE.ext (the extension picks the reader)");
    if (req.body.empty()) throw ApiError(400, req.get_param_value("name") + ": upload is empty");
    import_one(ctx, req.get_param_value("name"), req.body, options, name, res);
  });

  http.Get("/api/jobs", [&ctx](const httplib::Request&, httplib::Response& res) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& j : ctx.workspace->list_jobs()) list.push_back(j.to_json());
    send_json(res, {{"jobs", list}});
  });

  http.Get("/api/models", [&ctx](const httplib::Request&, httplib::Response& res) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& m : ctx.workspace->list_models()) list.push_back(m.to_json());
    send_json(res, {{"models", list}});
  });
}

}  // namespace choreo::studio
