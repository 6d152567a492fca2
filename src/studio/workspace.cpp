// The workspace folder and its catalogue of takes, models and jobs: opening and migrating it,
// resolving paths, and every row's SQL. Checking and recovery after a kill live in
// workspace_recovery.cpp, the SQLite wrapper in sqlite.h.
#include "studio/workspace.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <set>
#include <tuple>

#include "models/model_file.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"
#include "studio/sqlite.h"

namespace choreo {
namespace fs = std::filesystem;
using sqlite::exec;
using sqlite::Statement;
using sqlite::Transaction;

namespace {

constexpr size_t kTakeCacheSize = 8;

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS models (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL UNIQUE,
  family TEXT NOT NULL,
  file TEXT NOT NULL UNIQUE,
  trained_from TEXT NOT NULL DEFAULT '[]',
  settings TEXT NOT NULL DEFAULT '{}',
  created TEXT NOT NULL,
  metrics TEXT NOT NULL DEFAULT '{}'
);
CREATE TABLE IF NOT EXISTS takes (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL UNIQUE,
  file TEXT NOT NULL UNIQUE,
  source TEXT NOT NULL DEFAULT '',
  format TEXT NOT NULL,
  frames INTEGER NOT NULL,
  points INTEGER NOT NULL,
  fps REAL NOT NULL,
  created TEXT NOT NULL,
  notes TEXT NOT NULL DEFAULT '',
  favourite INTEGER NOT NULL DEFAULT 0,
  parent_id INTEGER REFERENCES takes(id) ON DELETE SET NULL,
  model_id INTEGER REFERENCES models(id) ON DELETE SET NULL,
  settings TEXT NOT NULL DEFAULT '{}',
  seed INTEGER,
  kind TEXT NOT NULL CHECK (kind IN ('imported', 'generated'))
);
CREATE TABLE IF NOT EXISTS jobs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  kind TEXT NOT NULL,
  status TEXT NOT NULL,
  model_id INTEGER REFERENCES models(id) ON DELETE SET NULL,
  settings TEXT NOT NULL DEFAULT '{}',
  progress TEXT NOT NULL DEFAULT '{}',
  message TEXT NOT NULL DEFAULT '',
  created TEXT NOT NULL,
  updated TEXT NOT NULL
);
-- A piece (the timeline): every save is a new version; `version` is the one shown, so undo
-- and redo only move it, and survive a reload. Saving after an undo drops the versions after.
CREATE TABLE IF NOT EXISTS pieces (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL UNIQUE,
  version INTEGER NOT NULL,
  created TEXT NOT NULL,
  updated TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS piece_versions (
  piece_id INTEGER NOT NULL REFERENCES pieces(id) ON DELETE CASCADE,
  version INTEGER NOT NULL,
  body TEXT NOT NULL,
  created TEXT NOT NULL,
  PRIMARY KEY (piece_id, version)
);
)sql";

const char* kTakeColumns =
    "id, name, file, source, format, frames, points, fps, created, notes, favourite, parent_id, "
    "model_id, settings, seed, kind";

TakeRecord take_from_row(const Statement& s) {
  TakeRecord t;
  t.id = s.integer(0);
  t.name = s.text(1);
  t.file = s.text(2);
  t.source = s.text(3);
  t.format = s.text(4);
  t.frames = int(s.integer(5));
  t.points = int(s.integer(6));
  t.fps = s.real(7);
  t.created = s.text(8);
  t.notes = s.text(9);
  t.favourite = s.integer(10) != 0;
  t.parent_id = s.optional_integer(11);
  t.model_id = s.optional_integer(12);
  t.settings = s.json(13);
  t.seed = s.optional_integer(14);
  t.kind = s.text(15);
  return t;
}

const char* kModelColumns = "id, name, family, file, trained_from, settings, created, metrics";

ModelRecord model_from_row(const Statement& s) {
  ModelRecord m;
  m.id = s.integer(0);
  m.name = s.text(1);
  m.family = s.text(2);
  m.file = s.text(3);
  const nlohmann::json from = s.json(4);
  if (from.is_array())
    for (const auto& v : from)
      if (v.is_number_integer()) m.trained_from.push_back(v.get<int64_t>());
  m.settings = s.json(5);
  m.created = s.text(6);
  m.metrics = s.json(7);
  return m;
}

const char* kJobColumns =
    "id, kind, status, model_id, settings, progress, message, created, updated";

JobRecord job_from_row(const Statement& s) {
  JobRecord j;
  j.id = s.integer(0);
  j.kind = s.text(1);
  j.status = s.text(2);
  j.model_id = s.optional_integer(3);
  j.settings = s.json(4);
  j.progress = s.json(5);
  j.message = s.text(6);
  j.created = s.text(7);
  j.updated = s.text(8);
  return j;
}

nlohmann::json optional_json(const std::optional<int64_t>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

bool is_within(const fs::path& root, const fs::path& p) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (r->empty()) continue;  // trailing separator
    if (q == p.end() || *r != *q) return false;
  }
  return true;
}

}  // namespace

std::string slug(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.')
      out += char(c);
    else
      out += '_';
    if (out.size() >= 60) break;
  }
  while (!out.empty() && (out.front() == '.' || out.front() == '_')) out.erase(out.begin());
  if (out.empty()) out = "take";
  return out;
}

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json TakeRecord::to_json() const {
  return {{"id", id},
          {"name", name},
          {"file", file},
          {"source", source},
          {"format", format},
          {"frames", frames},
          {"points", points},
          {"fps", fps},
          {"created", created},
          {"notes", notes},
          {"favourite", favourite},
          {"parent_id", optional_json(parent_id)},
          {"model_id", optional_json(model_id)},
          {"settings", settings},
          {"seed", optional_json(seed)},
          {"kind", kind},
          {"duration", fps > 0 ? frames / fps : 0.0}};
}

nlohmann::json ModelRecord::to_json() const {
  return {{"id", id},
          {"name", name},
          {"family", family},
          {"file", file},
          {"trained_from", trained_from},
          {"settings", settings},
          {"created", created},
          {"metrics", metrics}};
}

nlohmann::json TrainJobSettings::model_settings() const {
  nlohmann::json j = options.is_object() ? options : nlohmann::json::object();
  j["family"] = family;
  j["preset"] = preset;
  return j;
}

nlohmann::json TrainJobSettings::to_json() const {
  nlohmann::json j = model_settings();
  j["take_ids"] = take_ids;
  j["model_name"] = model_name;
  j["model_file"] = model_file;
  if (!resumed_from.empty()) j["resumed_from"] = resumed_from;
  return j;
}

TrainJobSettings TrainJobSettings::from_json(const nlohmann::json& j) {
  TrainJobSettings s;
  if (!j.is_object()) return s;
  auto text = [&](const char* key, std::string& out) {
    if (j.contains(key) && j[key].is_string()) out = j[key].get<std::string>();
  };
  text("family", s.family);
  text("preset", s.preset);
  text("model_name", s.model_name);
  text("model_file", s.model_file);
  text("resumed_from", s.resumed_from);
  if (j.contains("take_ids") && j["take_ids"].is_array())
    for (const auto& id : j["take_ids"])
      if (id.is_number_integer()) s.take_ids.push_back(id.get<int64_t>());
  for (const auto& [key, value] : j.items())
    if (key != "family" && key != "preset" && key != "model_name" && key != "model_file" &&
        key != "resumed_from" && key != "take_ids")
      s.options[key] = value;
  return s;
}

nlohmann::json JobRecord::to_json() const {
  return {{"id", id},
          {"kind", kind},
          {"status", status},
          {"model_id", optional_json(model_id)},
          {"settings", settings},
          {"progress", progress},
          {"message", message},
          {"created", created},
          {"updated", updated}};
}

Workspace::Workspace(std::string root, sqlite3* db) : root_(std::move(root)), db_(db) {}

Workspace::~Workspace() {
  if (db_) sqlite3_close(db_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

std::unique_ptr<Workspace> Workspace::open(const std::string& dir, bool create) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    if (!create)
      throw_io(dir, "no such workspace (run `choreo studio --workspace " + dir + "` to create it)");
    fs::create_directories(dir, ec);
    if (ec) throw_io(dir, "cannot create the workspace folder: " + ec.message());
  }
  if (!fs::is_directory(dir, ec)) throw_io(dir, "is not a folder");
  const fs::path root = fs::canonical(dir, ec);
  if (ec) throw_io(dir, "cannot resolve the workspace folder: " + ec.message());
  const std::string db_path = (root / kCatalogueFile).string();
  if (!create && !fs::exists(db_path, ec))
    throw_io(dir, std::string("is not a choreo workspace: it has no ") + kCatalogueFile);
  for (const char* sub : {"takes", "models", "tmp", "recordings"}) {
    fs::create_directories(root / sub, ec);
    if (ec) throw_io((root / sub).string(), "cannot create: " + ec.message());
  }
  sqlite3* db = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX;
  if (sqlite3_open_v2(db_path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    std::string message = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw_io(db_path, "cannot open the catalogue: " + message);
  }
  std::unique_ptr<Workspace> ws(new Workspace(root.string(), db));
  sqlite3_busy_timeout(db, 5000);
  // WAL: readers never block the writer, and a kill -9 loses at most the open transaction.
  exec(db, "PRAGMA journal_mode=WAL");
  exec(db, "PRAGMA synchronous=FULL");
  exec(db, "PRAGMA foreign_keys=ON");
  ws->migrate();
  return ws;
}

void Workspace::migrate() {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  exec(db_, kSchema);
  Statement q(db_, "SELECT version FROM schema_version");
  if (!q.step()) {
    Statement ins(db_, "INSERT INTO schema_version(version) VALUES (?)");
    ins.bind(1, int64_t(kWorkspaceSchemaVersion)).run();
  } else if (q.integer(0) > kWorkspaceSchemaVersion) {
    throw Error(ErrorKind::BadInput, root_ + "/" + kCatalogueFile + ": catalogue schema version " +
                                         std::to_string(q.integer(0)) +
                                         " was written by a newer choreo; this one reads up to " +
                                         std::to_string(kWorkspaceSchemaVersion));
  }
  tx.commit();
}

std::string Workspace::resolve(const std::string& relative) const {
  if (relative.empty()) throw_bad_argument("workspace path is empty");
  if (relative.find('\0') != std::string::npos)
    throw_bad_argument("workspace path '" + relative + "' contains a NUL byte");
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory() || relative[0] == '/')
    throw_bad_argument("workspace path '" + relative +
                       "' is absolute; expected a path inside the workspace");
  for (const auto& part : rel)
    if (part == "..")
      throw_bad_argument("workspace path '" + relative +
                         "' contains '..'; expected a path inside the workspace");
  const fs::path full = fs::path(root_) / rel;
  // weakly_canonical follows every symlink that exists, so a link pointing out is caught here.
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(full, ec);
  if (ec || !is_within(fs::path(root_), real))
    throw_bad_argument("workspace path '" + relative + "' leaves the workspace");
  return real.string();
}

namespace {

// The suffixes N already used as `base-N` (and 1 for `base` itself) in a text column, in one
// query: a session that keeps generating "salsa-continued" must not try every name in turn.
std::set<long long> used_suffixes(sqlite3* db, const char* table, const char* column,
                                  const std::string& prefix, const std::string& base,
                                  const std::string& ext) {
  const std::string sql = std::string("SELECT ") + column + " FROM " + table + " WHERE " + column +
                          " = ?1 OR substr(" + column + ", 1, length(?2)) = ?2";
  Statement q(db, sql.c_str());
  q.bind(1, prefix + base + ext).bind(2, prefix + base + "-");
  std::set<long long> used;
  const size_t head = prefix.size() + base.size() + 1;
  while (q.step()) {
    const std::string v = q.text(0);
    if (v == prefix + base + ext) {
      used.insert(1);
      continue;
    }
    if (v.size() <= head + ext.size() || v.compare(v.size() - ext.size(), ext.size(), ext) != 0)
      continue;
    const std::string digits = v.substr(head, v.size() - head - ext.size());
    if (digits.empty() || digits.size() > 15 || digits[0] == '0' ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    used.insert(std::stoll(digits));
  }
  return used;
}

}  // namespace

std::string Workspace::unique_name_locked(const char* table, const std::string& base_in) {
  const std::string base = base_in.empty() ? "take" : base_in;
  const std::set<long long> used = used_suffixes(db_, table, "name", "", base, "");
  for (long long n = 1;; ++n)
    if (!used.count(n)) return n == 1 ? base : base + "-" + std::to_string(n);
}

std::string Workspace::unique_file_locked(const char* table, const std::string& folder,
                                          const std::string& base, const std::string& ext) {
  const std::set<long long> used = used_suffixes(db_, table, "file", folder + "/", base, ext);
  for (long long n = 1;; ++n) {
    if (used.count(n)) continue;
    const std::string candidate =
        folder + "/" + (n == 1 ? base : base + "-" + std::to_string(n)) + ext;
    std::error_code ec;
    if (!fs::exists(fs::path(root_) / candidate, ec)) return candidate;  // e.g. a rowless file
  }
}

// --- takes -----------------------------------------------------------------------------------

std::vector<TakeRecord> Workspace::list_takes() {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, (std::string("SELECT ") + kTakeColumns + " FROM takes ORDER BY id").c_str());
  std::vector<TakeRecord> out;
  while (q.step()) out.push_back(take_from_row(q));
  return out;
}

std::optional<TakeRecord> Workspace::find_take(int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, (std::string("SELECT ") + kTakeColumns + " FROM takes WHERE id = ?").c_str());
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  return take_from_row(q);
}

TakeRecord Workspace::add_take(const Motion& motion, const NewTake& info) {
  if (info.kind != "imported" && info.kind != "generated")
    throw_bad_argument("take kind '" + info.kind + "': expected 'imported' or 'generated'");
  motion.validate(info.source.empty() ? "take" : info.source);
  std::string base = info.name;
  if (base.empty()) base = fs::path(info.source).stem().string();
  if (base.empty()) base = "take";

  std::lock_guard<std::mutex> lock(mutex_);
  TakeRecord t;
  t.name = unique_name_locked("takes", base);
  t.file = unique_file_locked("takes", "takes", slug(t.name), ".json");
  const std::string path = resolve(t.file);
  write_motion(path, motion);  // atomically, before the row that points at it
  try {
    Transaction tx(db_);
    t.created = utc_now_iso8601();
    Statement ins(db_,
                  "INSERT INTO takes(name, file, source, format, frames, points, fps, created, "
                  "notes, favourite, parent_id, model_id, settings, seed, kind) "
                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 0, ?, ?, ?, ?, ?)");
    ins.bind(1, t.name)
        .bind(2, t.file)
        .bind(3, info.source)
        .bind(4, info.format)
        .bind(5, int64_t(motion.frames))
        .bind(6, int64_t(motion.points))
        .bind(7, double(motion.fps))
        .bind(8, t.created)
        .bind(9, info.notes)
        .bind(10, info.parent_id)
        .bind(11, info.model_id)
        .bind(12, info.settings.dump())
        .bind(13, info.seed)
        .bind(14, info.kind);
    ins.run();
    t.id = sqlite3_last_insert_rowid(db_);
    tx.commit();
  } catch (...) {
    std::error_code ec;
    fs::remove(path, ec);
    throw;
  }
  t.source = info.source;
  t.format = info.format;
  t.frames = motion.frames;
  t.points = motion.points;
  t.fps = motion.fps;
  t.notes = info.notes;
  t.parent_id = info.parent_id;
  t.model_id = info.model_id;
  t.settings = info.settings;
  t.seed = info.seed;
  t.kind = info.kind;
  return t;
}

std::shared_ptr<const Motion> Workspace::load_take(int64_t id) {
  const std::optional<TakeRecord> t = find_take(id);
  if (!t) throw_bad_argument("no take with id " + std::to_string(id));
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(id);
    if (it != cache_.end() && it->second.first == t->file) return it->second.second;
  }
  auto motion = std::make_shared<const Motion>(read_motion(resolve(t->file)));
  std::lock_guard<std::mutex> lock(cache_mutex_);
  if (cache_.size() >= kTakeCacheSize) cache_.erase(cache_.begin());  // the oldest id
  cache_[id] = {t->file, motion};
  return motion;
}

TakeRecord Workspace::update_take(int64_t id, const TakePatch& patch) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Transaction tx(db_);
    Statement q(db_, "SELECT 1 FROM takes WHERE id = ?");
    q.bind(1, id);
    if (!q.step()) throw_bad_argument("no take with id " + std::to_string(id));
    if (patch.name) {
      if (patch.name->empty()) throw_bad_argument("take name must not be empty");
      if (patch.name->size() > 200) throw_bad_argument("take name is longer than 200 characters");
      Statement taken(db_, "SELECT id FROM takes WHERE name = ? AND id != ?");
      taken.bind(1, *patch.name).bind(2, id);
      if (taken.step())
        throw_bad_argument("a take named '" + *patch.name + "' already exists (id " +
                           std::to_string(taken.integer(0)) + ")");
      Statement u(db_, "UPDATE takes SET name = ? WHERE id = ?");
      u.bind(1, *patch.name).bind(2, id).run();
    }
    if (patch.notes) {
      Statement u(db_, "UPDATE takes SET notes = ? WHERE id = ?");
      u.bind(1, *patch.notes).bind(2, id).run();
    }
    if (patch.favourite) {
      Statement u(db_, "UPDATE takes SET favourite = ? WHERE id = ?");
      u.bind(1, int64_t(*patch.favourite ? 1 : 0)).bind(2, id).run();
    }
    tx.commit();
  }
  return *find_take(id);
}

bool Workspace::delete_take(int64_t id) {
  std::string file;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Transaction tx(db_);
    Statement q(db_, "SELECT file FROM takes WHERE id = ?");
    q.bind(1, id);
    if (!q.step()) return false;
    file = q.text(0);
    Statement del(db_, "DELETE FROM takes WHERE id = ?");
    del.bind(1, id).run();
    tx.commit();
  }
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    cache_.erase(id);
  }
  // After the row is gone: a crash here leaves an unreferenced file, never a dangling row.
  std::error_code ec;
  try {
    fs::remove(resolve(file), ec);
  } catch (const Error&) {
    // A row whose path left the workspace: never delete outside it.
  }
  return true;
}

// --- models ----------------------------------------------------------------------------------

std::vector<ModelRecord> Workspace::list_models() {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, (std::string("SELECT ") + kModelColumns + " FROM models ORDER BY id").c_str());
  std::vector<ModelRecord> out;
  while (q.step()) out.push_back(model_from_row(q));
  return out;
}

std::optional<ModelRecord> Workspace::find_model(int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, (std::string("SELECT ") + kModelColumns + " FROM models WHERE id = ?").c_str());
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  return model_from_row(q);
}

std::string Workspace::reserve_model_file(const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  return unique_file_locked("models", "models", slug(name), ".choreo");
}

std::string Workspace::unique_model_name(const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  return unique_name_locked("models", name.empty() ? "model" : name);
}

ModelRecord Workspace::add_model(const ModelRecord& record) {
  std::error_code ec;
  if (!fs::exists(resolve(record.file), ec))
    throw_io(record.file, "model file is missing; write it before cataloguing it");
  std::lock_guard<std::mutex> lock(mutex_);
  ModelRecord m = record;
  m.name = unique_name_locked("models", record.name.empty() ? "model" : record.name);
  m.created = utc_now_iso8601();
  Transaction tx(db_);
  Statement ins(db_,
                "INSERT INTO models(name, family, file, trained_from, settings, created, metrics) "
                "VALUES (?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, m.name)
      .bind(2, m.family)
      .bind(3, m.file)
      .bind(4, nlohmann::json(m.trained_from).dump())
      .bind(5, m.settings.dump())
      .bind(6, m.created)
      .bind(7, m.metrics.dump());
  ins.run();
  m.id = sqlite3_last_insert_rowid(db_);
  tx.commit();
  return m;
}

// --- jobs ------------------------------------------------------------------------------------

JobRecord Workspace::add_job(const JobRecord& record) {
  std::lock_guard<std::mutex> lock(mutex_);
  JobRecord j = record;
  j.created = j.updated = utc_now_iso8601();
  Transaction tx(db_);
  Statement ins(db_,
                "INSERT INTO jobs(kind, status, model_id, settings, progress, message, created, "
                "updated) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, j.kind)
      .bind(2, j.status)
      .bind(3, j.model_id)
      .bind(4, j.settings.dump())
      .bind(5, j.progress.dump())
      .bind(6, j.message)
      .bind(7, j.created)
      .bind(8, j.updated);
  ins.run();
  j.id = sqlite3_last_insert_rowid(db_);
  tx.commit();
  return j;
}

void Workspace::update_job(const JobRecord& j) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  Statement u(db_,
              "UPDATE jobs SET status = ?, model_id = ?, settings = ?, progress = ?, message = ?, "
              "updated = ? WHERE id = ?");
  u.bind(1, j.status)
      .bind(2, j.model_id)
      .bind(3, j.settings.dump())
      .bind(4, j.progress.dump())
      .bind(5, j.message)
      .bind(6, utc_now_iso8601())
      .bind(7, j.id)
      .run();
  tx.commit();
}

std::optional<JobRecord> Workspace::find_job(int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, (std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?").c_str());
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  return job_from_row(q);
}

std::vector<JobRecord> Workspace::list_jobs() {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q(db_, (std::string("SELECT ") + kJobColumns + " FROM jobs ORDER BY id").c_str());
  std::vector<JobRecord> out;
  while (q.step()) out.push_back(job_from_row(q));
  return out;
}

}  // namespace choreo
