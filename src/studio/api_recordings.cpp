// /api/recordings: WebM videos of the stage recorded in the browser (MediaRecorder), kept as
// files under recordings/ in the workspace. They are outputs to watch and share, not inputs
// to the models, so they have no catalogue rows: the folder is the list.
#include <algorithm>
#include <filesystem>

#include "motion/atomic_file.h"
#include "studio/api.h"

namespace choreo::studio {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFolder = "recordings";

nlohmann::json recording_json(const fs::path& file) {
  std::error_code ec;
  return {{"name", file.filename().string()},
          {"file", std::string(kFolder) + "/" + file.filename().string()},
          {"bytes", int64_t(fs::file_size(file, ec))}};
}

// EBML, the container WebM is written in, starts every file with these four bytes.
bool looks_like_webm(const std::string& bytes) {
  return bytes.size() >= 4 && static_cast<unsigned char>(bytes[0]) == 0x1a &&
         static_cast<unsigned char>(bytes[1]) == 0x45 &&
         static_cast<unsigned char>(bytes[2]) == 0xdf && static_cast<unsigned char>(bytes[3]) == 0xa3;
}

// The file of the recording named in the route; 404 unless it is a .webm in the folder.
std::string recording_path(Context& ctx, const std::string& name) {
  // resolve() refuses names that leave the workspace ("..", absolute paths, symlinks out).
  const std::string path = ctx.workspace->resolve(std::string(kFolder) + "/" + name);
  std::error_code ec;
  if (fs::path(name).extension() != ".webm" || !fs::is_regular_file(path, ec))
    throw ApiError(404, "no recording named '" + name + "'");
  return path;
}

}  // namespace

void add_recording_routes(httplib::Server& http, Context& ctx) {
  http.Post("/api/recordings", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (!looks_like_webm(req.body))
      throw ApiError(400, "a recording must be a WebM video (the body does not start with the "
                          "EBML header); send the MediaRecorder's blob as the raw body");
    const std::string base = slug(req.has_param("name") ? req.get_param_value("name") : "stage");
    const fs::path folder = ctx.workspace->resolve(kFolder);
    std::error_code ec;
    fs::create_directories(folder, ec);
    fs::path file = folder / (base + ".webm");
    for (int n = 2; fs::exists(file, ec); ++n) file = folder / (base + "-" + std::to_string(n) + ".webm");
    write_file_atomically(file.string(), req.body);  // a reader never sees half a video
    send_json(res, {{"recording", recording_json(file)}}, 201);
  });

  http.Get("/api/recordings", [&ctx](const httplib::Request&, httplib::Response& res) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(ctx.workspace->resolve(kFolder), ec))
      if (entry.path().extension() == ".webm" && !is_atomic_write_temporary(entry.path().filename().string()))
        files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    nlohmann::json list = nlohmann::json::array();
    for (const auto& f : files) list.push_back(recording_json(f));
    send_json(res, {{"recordings", list}});
  });

  http.Get(R"(/api/recordings/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    res.set_content(read_file(recording_path(ctx, req.matches[1])), "video/webm");
  });

  http.Delete(R"(/api/recordings/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    std::error_code ec;
    if (!fs::remove(recording_path(ctx, name), ec) || ec)
      throw ApiError(500, "could not delete recording '" + name + "': " + ec.message());
    send_json(res, {{"deleted", name}});
  });
}

}  // namespace choreo::studio
