// What a kill -9 can leave in a workspace and how the next studio tidies it: check() reports
// problems (rows without files, SQLite's integrity checks) and leftovers (temporaries, files
// without rows, jobs still marked running); lock_for_serving() keeps a second studio out;
// recover() removes temporaries, moves strays to lost+found/ and turns an interrupted job's
// last checkpoint into a model.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <tuple>

#include "models/model_file.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "studio/sqlite.h"
#include "studio/workspace.h"

namespace choreo {
namespace fs = std::filesystem;
using sqlite::Statement;

namespace {

constexpr const char* kLockFile = "studio.lock";
constexpr const char* kLostAndFound = "lost+found";

}  // namespace

namespace {

// The pid written into studio.lock by the studio holding it, or 0 when nobody holds it.
int lock_holder(const fs::path& lock_path) {
  const int fd = ::open(lock_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  int pid = 0;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    pid = n > 0 ? std::atoi(buf) : -1;
    if (pid == 0) pid = -1;  // held, but the pid is not written yet
  }
  ::close(fd);
  return pid;
}

}  // namespace

Workspace::Leftovers Workspace::find_leftovers() {
  Leftovers left;
  std::set<std::string> referenced;
  for (const auto& t : list_takes()) referenced.insert(fs::path(t.file).lexically_normal().string());
  for (const auto& m : list_models()) referenced.insert(fs::path(m.file).lexically_normal().string());
  for (auto& job : list_jobs())
    if (job.status == "running") left.running_jobs.push_back(std::move(job));
  for (const char* folder : {"takes", "models"}) {
    std::error_code ec;
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(fs::path(root_) / folder, ec))
      files.push_back(entry.path().filename().string());
    std::sort(files.begin(), files.end());
    for (const auto& name : files) {
      const std::string rel = (fs::path(folder) / name).string();
      if (is_atomic_write_temporary(name)) {
        left.temporaries.push_back(rel);
        continue;
      }
      if (referenced.count(rel)) continue;
      // A model's side files (metrics log, best checkpoint) belong to its row.
      bool side_file = false;
      if (std::string(folder) == "models")
        for (const auto& ref : referenced) {
          if (ref.rfind("models/", 0) != 0) continue;
          const std::string stem = fs::path(ref).replace_extension().string();
          if (rel.rfind(stem + ".", 0) == 0) side_file = true;
        }
      if (!side_file) left.unreferenced.push_back(rel);
    }
  }
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(root_) / "tmp", ec))
    left.temporaries.push_back((fs::path("tmp") / entry.path().filename()).string());
  return left;
}

CheckReport Workspace::check() {
  CheckReport report;
  using Rows = std::vector<std::tuple<int64_t, std::string, std::string>>;
  Rows takes, models;
  for (const auto& t : list_takes()) takes.emplace_back(t.id, t.name, t.file);
  for (const auto& m : list_models()) models.emplace_back(m.id, m.name, m.file);
  auto check_rows = [&](const Rows& rows, const char* what, int* count) {
    for (const auto& [id, name, file] : rows) {
      ++*count;
      const std::string where = std::string(what) + " " + std::to_string(id) + " (" + name + ")";
      std::string path;
      try {
        path = resolve(file);
      } catch (const Error& e) {
        report.problems.push_back(where + ": " + e.what());
        continue;
      }
      std::error_code ec;
      if (!fs::is_regular_file(path, ec))
        report.problems.push_back(where + ": file " + file + " is missing");
    }
  };
  check_rows(takes, "take", &report.takes);
  check_rows(models, "model", &report.models);

  report.serving_pid = lock_fd_ >= 0 ? int(::getpid()) : lock_holder(fs::path(root_) / kLockFile);
  const Leftovers left = find_leftovers();
  for (const auto& rel : left.temporaries)
    report.leftovers.push_back("temporary file " + rel + " (from an interrupted write)");
  for (const auto& rel : left.unreferenced)
    report.leftovers.push_back("file " + rel + " has no catalogue row (an interrupted import, "
                               "save or training)");
  for (const auto& job : left.running_jobs)
    if (report.serving_pid == 0)
      report.leftovers.push_back("job " + std::to_string(job.id) +
                                 " is marked running but no studio is serving the workspace "
                                 "(the studio was stopped while it trained)");

  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, "PRAGMA integrity_check");
  while (q.step())
    if (q.text(0) != "ok")
      report.problems.push_back(std::string(kCatalogueFile) + ": " + q.text(0));
  Statement fk(db_, "PRAGMA foreign_key_check");
  while (fk.step())
    report.problems.push_back(std::string(kCatalogueFile) + ": table " + fk.text(0) + " row " +
                              std::to_string(fk.integer(1)) + " points at a missing " + fk.text(2));
  return report;
}

void Workspace::lock_for_serving() {
  if (lock_fd_ >= 0) return;
  const fs::path lock_path = fs::path(root_) / kLockFile;
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw_io(lock_path.string(), std::string("cannot open: ") + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    const int pid = lock_holder(lock_path);
    throw Error(ErrorKind::BadInput,
                root_ + ": the workspace is in use by another choreo studio" +
                    (pid > 0 ? " (pid " + std::to_string(pid) + ")" : std::string()) +
                    "; stop it first, or pick another --workspace");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the pid; only the message naming the holder is poorer.
  }
  lock_fd_ = fd;
}

std::vector<std::string> Workspace::recover() {
  if (lock_fd_ < 0) throw_bad_argument("Workspace::recover needs lock_for_serving() first");
  std::vector<std::string> actions;
  Leftovers left = find_leftovers();
  for (const auto& rel : left.temporaries) {
    std::error_code ec;
    fs::remove_all(fs::path(root_) / rel, ec);
    if (!ec) actions.push_back("removed the temporary file " + rel);
  }

  // A training job the studio did not see end: keep the checkpoint it wrote as a model.
  for (JobRecord& job : left.running_jobs) {
    job.status = "interrupted";
    job.message = "the studio stopped while this job was training";
    const TrainJobSettings settings = TrainJobSettings::from_json(job.settings);
    const std::string& file = settings.model_file;
    std::error_code ec;
    std::string path;
    try {
      path = file.empty() ? "" : resolve(file);
    } catch (const Error&) {
    }
    if (!path.empty() && fs::is_regular_file(path, ec)) {
      ModelRecord model;
      model.name = settings.model_name.empty() ? fs::path(file).stem().string() : settings.model_name;
      model.family = settings.family;
      model.file = file;
      model.trained_from = settings.take_ids;
      model.settings = settings.model_settings();
      long long step = -1;
      try {
        const ModelInfo info = read_model_info(path);
        const nlohmann::json& meta = info.meta;
        if (model.family.empty() && meta.contains("family") && meta["family"].is_string())
          model.family = meta["family"].get<std::string>();
        if (meta.contains("training") && meta["training"].is_object() &&
            meta["training"].contains("step") && meta["training"]["step"].is_number_integer())
          step = meta["training"]["step"].get<long long>();
      } catch (const Error& e) {
        actions.push_back("left " + file + " of job " + std::to_string(job.id) +
                          " uncatalogued: " + e.what());
        update_job(job);
        continue;
      }
      bool catalogued = false;
      for (const auto& m : list_models())
        if (m.file == file) {
          job.model_id = m.id;
          catalogued = true;
        }
      if (!catalogued) {
        model.metrics = {{"status", "interrupted"}, {"steps", step}};
        job.model_id = add_model(model).id;
        actions.push_back("catalogued " + file + ", the last checkpoint of interrupted job " +
                          std::to_string(job.id) + " (step " + std::to_string(step) + "), as model " +
                          std::to_string(*job.model_id));
      }
      job.message += "; its last checkpoint (step " + std::to_string(step) + ") is model " +
                     std::to_string(*job.model_id);
    }
    update_job(job);
    actions.push_back("marked job " + std::to_string(job.id) + " interrupted");
  }

  // Side files of a model catalogued just now are no longer strays.
  const std::vector<std::string> strays = find_leftovers().unreferenced;
  for (const auto& rel : strays) {
    const fs::path to = fs::path(root_) / kLostAndFound / rel;
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    fs::path target = to;
    for (int n = 2; fs::exists(target, ec); ++n) target = to.string() + "." + std::to_string(n);
    fs::rename(fs::path(root_) / rel, target, ec);
    if (!ec)
      actions.push_back("moved " + rel + " (no catalogue row) to " +
                        fs::relative(target, root_).string());
  }
  return actions;
}

}  // namespace choreo
