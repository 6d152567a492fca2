// The studio's workspace: one folder that keeps a practice's history. It holds the take files
// (choreo JSON, under takes/), model files (under models/) and catalogue.sqlite, the embedded
// catalogue of takes, models and jobs (who came from what, with which settings, when).
//
//   choreo::Workspace ws = choreo::Workspace::open("choreo-workspace");   // creates it
//   choreo::TakeRecord t = ws.add_take(motion, {.name = "salsa", .source = "60_10.bvh"});
//   std::shared_ptr<const choreo::Motion> m = ws.load_take(t.id);
//
// Invariants: every change is one SQLite transaction (WAL mode, foreign keys on); a file is
// written (atomically) before the row that points at it and removed after its row is gone, so a
// kill -9 leaves at worst a file without a row, which check() reports. Names are unique and
// nothing is overwritten: a clashing import gets "name-2"; renames onto a taken name fail.
// Every path read from the catalogue goes through resolve(), which refuses to leave the folder.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "motion/motion.h"

struct sqlite3;

namespace choreo {

constexpr int kWorkspaceSchemaVersion = 1;
constexpr const char* kCatalogueFile = "catalogue.sqlite";

struct TakeRecord {
  int64_t id = 0;
  std::string name;
  std::string file;    // relative to the workspace, e.g. "takes/salsa.json"
  std::string source;  // the file name it was imported from ("" when generated)
  std::string format;  // format of the source ("bvh", "c3d", ...; "json" when generated)
  int frames = 0;
  int points = 0;
  double fps = 0.0;
  std::string created;  // ISO 8601, UTC
  std::string notes;
  bool favourite = false;
  std::optional<int64_t> parent_id;                    // the take it was generated from
  std::optional<int64_t> model_id;                     // the model that generated it
  nlohmann::json settings = nlohmann::json::object();  // generation settings
  std::optional<int64_t> seed;
  std::string kind = "imported";  // "imported" | "generated"

  nlohmann::json to_json() const;
};

// What the caller knows about a new take; the rest comes from the Motion.
struct NewTake {
  std::string name;  // "" = derived from `source`; made unique with a "-N" suffix
  std::string source;
  std::string format = "json";
  std::string kind = "imported";
  std::optional<int64_t> parent_id;
  std::optional<int64_t> model_id;
  nlohmann::json settings = nlohmann::json::object();
  std::optional<int64_t> seed;
  std::string notes;
};

// Fields a PATCH may change; absent ones stay as they are.
struct TakePatch {
  std::optional<std::string> name;
  std::optional<std::string> notes;
  std::optional<bool> favourite;
};

struct ModelRecord {
  int64_t id = 0;
  std::string name;
  std::string family;                 // "rnn" | "pose-ae" | "seq-vae"
  std::string file;                   // relative, e.g. "models/salsa-ae.choreo"
  std::vector<int64_t> trained_from;  // take ids (kept as history even if a take is deleted)
  nlohmann::json settings = nlohmann::json::object();
  std::string created;
  nlohmann::json metrics = nlohmann::json::object();

  nlohmann::json to_json() const;
};

// What a training job's row records about it (JobRecord::settings), written when the job
// starts and read back by /api/jobs/:id/resume and by recover(): one struct instead of JSON
// keys spelled out in three places. Stored flat, the training settings beside the job's own
// keys, as rows written by earlier versions have it.
struct TrainJobSettings {
  std::string family;                                 // "pose-ae" | "seq-vae" | "rnn"
  std::string preset = "quick";
  nlohmann::json options = nlohmann::json::object();  // training settings given (steps, lr ...)
  std::vector<int64_t> take_ids;
  std::string model_name;
  std::string model_file;    // relative to the workspace
  std::string resumed_from;  // the model file a resumed run started from; "" otherwise

  nlohmann::json to_json() const;
  // The model row's settings: the training settings with the family and preset.
  nlohmann::json model_settings() const;
  // Keys it does not know are training settings; absent ones keep their defaults.
  static TrainJobSettings from_json(const nlohmann::json& j);
};

struct JobRecord {
  int64_t id = 0;
  std::string kind;    // "train"
  std::string status;  // "running" | "stopped" | "finished" | "failed"
  std::optional<int64_t> model_id;
  nlohmann::json settings = nlohmann::json::object();
  nlohmann::json progress = nlohmann::json::object();
  std::string message;
  std::string created;
  std::string updated;

  nlohmann::json to_json() const;
};

// A piece on the timeline at one of its versions. The body is what the studio saved (clips and
// seams, see api_pieces.cpp); the catalogue keeps every version of it.
struct PieceRecord {
  int64_t id = 0;
  std::string name;
  int version = 0;  // the version shown (undo / redo move it)
  int latest = 0;   // the newest version kept
  nlohmann::json body = nlohmann::json::object();
  std::string created;
  std::string updated;

  nlohmann::json to_json() const;
};

struct CheckReport {
  // The catalogue is wrong: a row points at a missing file, SQLite's integrity or foreign-key
  // check fails. "take 3 (salsa): file takes/salsa.json is missing"
  std::vector<std::string> problems;
  // Harmless remains of an interrupted write (a kill -9 mid-import, mid-save or mid-training):
  // files no row points at, temporaries, jobs still marked running. recover() tidies them.
  std::vector<std::string> leftovers;
  int takes = 0;
  int models = 0;
  int serving_pid = 0;  // a studio serving the workspace now (its writes in flight look like leftovers)
  bool ok() const { return problems.empty(); }
};

class Workspace {
 public:
  // Opens (and with `create`, makes) the workspace folder. Throws choreo::Error (Io) when the
  // folder or catalogue cannot be opened (without `create`, also when it has no catalogue),
  // (BadInput) when the catalogue is from a newer choreo.
  static std::unique_ptr<Workspace> open(const std::string& dir, bool create = true);
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  const std::string& root() const { return root_; }

  // Absolute path of `relative` inside the workspace. Throws choreo::Error (BadArgument) for an
  // empty, absolute or `..` path and for one that leaves the workspace through a symlink.
  std::string resolve(const std::string& relative) const;

  // --- takes ---
  std::vector<TakeRecord> list_takes();
  std::optional<TakeRecord> find_take(int64_t id);
  TakeRecord add_take(const Motion& motion, const NewTake& info);
  // Cached (the last few loaded takes); throws choreo::Error when the id is unknown.
  std::shared_ptr<const Motion> load_take(int64_t id);
  // Returns the updated record; throws BadArgument for an empty or taken name.
  TakeRecord update_take(int64_t id, const TakePatch& patch);
  bool delete_take(int64_t id);  // false when there was no such take

  // --- models ---
  std::vector<ModelRecord> list_models();
  std::optional<ModelRecord> find_model(int64_t id);
  // A unique relative path "models/<slug>.choreo" for a model about to be written, and a
  // unique name derived from `name`.
  std::string reserve_model_file(const std::string& name);
  std::string unique_model_name(const std::string& name);
  ModelRecord add_model(const ModelRecord& record);  // record.id and .created are filled in

  // --- jobs ---
  JobRecord add_job(const JobRecord& record);
  void update_job(const JobRecord& record);
  std::optional<JobRecord> find_job(int64_t id);
  std::vector<JobRecord> list_jobs();

  // --- pieces (workspace_pieces.cpp) ---
  std::vector<PieceRecord> list_pieces();  // each at its current version
  std::optional<PieceRecord> find_piece(int64_t id);
  // Version 1 of a new piece; the name is made unique ("piece-2").
  PieceRecord add_piece(const std::string& name, const nlohmann::json& body);
  // A new version after the current one (versions after it, undone ones, are dropped); a
  // `name` other than "" renames the piece. Throws BadArgument for an unknown id or a taken name.
  PieceRecord save_piece(int64_t id, const nlohmann::json& body, const std::string& name = "");
  // Moves the current version by `delta` (-1 undo, +1 redo); BadArgument when there is none.
  PieceRecord step_piece(int64_t id, int delta);
  bool delete_piece(int64_t id);

  // Rows pointing at missing files, files with no row, SQLite's own integrity check.
  CheckReport check();

  // One studio per workspace: takes an exclusive lock (flock on studio.lock, released by the
  // kernel even after kill -9) held until this object is destroyed. Throws choreo::Error
  // (BadInput) naming the pid of the studio that holds it.
  void lock_for_serving();
  // Tidies what a killed studio left, under the lock: removes temporary files, moves files no
  // row points at into lost+found/ (nothing is deleted), marks jobs left "running" as
  // "interrupted" and catalogues the checkpoint such a job had written, so its training is not
  // lost. Returns one line per action.
  std::vector<std::string> recover();

 private:
  Workspace(std::string root, sqlite3* db);
  void migrate();
  std::string unique_name_locked(const char* table, const std::string& base);
  std::string unique_file_locked(const char* table, const std::string& folder,
                                 const std::string& base, const std::string& ext);

  // The leftovers check() reports, as paths relative to the workspace.
  struct Leftovers {
    std::vector<std::string> temporaries, unreferenced;
    std::vector<JobRecord> running_jobs;
  };
  Leftovers find_leftovers();

  std::string root_;
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;
  std::mutex mutex_;  // one connection shared by the server's threads
  std::mutex cache_mutex_;
  std::map<int64_t, std::pair<std::string, std::shared_ptr<const Motion>>>
      cache_;  // id -> (file, take)
};

// "60_10 scaled.bvh" -> "60_10_scaled": file-name-safe, at most 60 characters, never empty.
std::string slug(const std::string& text);
std::string utc_now_iso8601();

}  // namespace choreo
