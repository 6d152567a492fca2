// The pieces of the timeline in the catalogue: every save is a new row of piece_versions and
// pieces.version says which one is shown, so undo and redo are one UPDATE each and survive a
// reload of the page or a restart of the studio.
#include <mutex>

#include "motion/error.h"
#include "studio/sqlite.h"
#include "studio/workspace.h"

namespace choreo {
using sqlite::Statement;
using sqlite::Transaction;

namespace {

// The piece's row joined with its shown version, or nullopt.
std::optional<PieceRecord> read_piece(sqlite3* db, int64_t id) {
  Statement q(db,
              "SELECT p.id, p.name, p.version, p.created, p.updated, v.body, "
              "(SELECT MAX(version) FROM piece_versions WHERE piece_id = p.id) "
              "FROM pieces p JOIN piece_versions v ON v.piece_id = p.id AND v.version = p.version "
              "WHERE p.id = ?");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  PieceRecord p;
  p.id = q.integer(0);
  p.name = q.text(1);
  p.version = int(q.integer(2));
  p.created = q.text(3);
  p.updated = q.text(4);
  p.body = q.json(5);
  p.latest = int(q.integer(6));
  return p;
}

[[noreturn]] void no_such_piece(int64_t id) {
  throw_bad_argument("no piece with id " + std::to_string(id));
}

}  // namespace

nlohmann::json PieceRecord::to_json() const {
  return {{"id", id},           {"name", name},       {"version", version}, {"latest", latest},
          {"can_undo", version > 1}, {"can_redo", version < latest},
          {"body", body},       {"created", created}, {"updated", updated}};
}

std::vector<PieceRecord> Workspace::list_pieces() {
  std::vector<int64_t> ids;
  std::lock_guard<std::mutex> lock(mutex_);
  {
    Statement q(db_, "SELECT id FROM pieces ORDER BY id");
    while (q.step()) ids.push_back(q.integer(0));
  }
  std::vector<PieceRecord> out;
  for (int64_t id : ids)
    if (auto p = read_piece(db_, id)) out.push_back(std::move(*p));
  return out;
}

std::optional<PieceRecord> Workspace::find_piece(int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  return read_piece(db_, id);
}

PieceRecord Workspace::add_piece(const std::string& name, const nlohmann::json& body) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  const std::string now = utc_now_iso8601();
  Statement ins(db_, "INSERT INTO pieces(name, version, created, updated) VALUES (?, 1, ?, ?)");
  ins.bind(1, unique_name_locked("pieces", name.empty() ? "piece" : name)).bind(2, now).bind(3, now);
  ins.run();
  const int64_t id = sqlite3_last_insert_rowid(db_);
  Statement v(db_, "INSERT INTO piece_versions(piece_id, version, body, created) VALUES (?, 1, ?, ?)");
  v.bind(1, id).bind(2, body.dump()).bind(3, now).run();
  tx.commit();
  return *read_piece(db_, id);
}

PieceRecord Workspace::save_piece(int64_t id, const nlohmann::json& body, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  const auto current = read_piece(db_, id);
  if (!current) no_such_piece(id);
  if (!name.empty() && name != current->name) {
    Statement q(db_, "SELECT id FROM pieces WHERE name = ?");
    q.bind(1, name);
    if (q.step())
      throw_bad_argument("a piece named '" + name + "' already exists (id " +
                         std::to_string(q.integer(0)) + ")");
  }
  const int version = current->version + 1;
  const std::string now = utc_now_iso8601();
  // Redo history ends where a new edit begins, as in any editor.
  Statement drop(db_, "DELETE FROM piece_versions WHERE piece_id = ? AND version >= ?");
  drop.bind(1, id).bind(2, int64_t(version)).run();
  Statement v(db_, "INSERT INTO piece_versions(piece_id, version, body, created) VALUES (?, ?, ?, ?)");
  v.bind(1, id).bind(2, int64_t(version)).bind(3, body.dump()).bind(4, now).run();
  Statement up(db_, "UPDATE pieces SET version = ?, updated = ?, name = ? WHERE id = ?");
  up.bind(1, int64_t(version)).bind(2, now).bind(3, name.empty() ? current->name : name).bind(4, id);
  up.run();
  tx.commit();
  return *read_piece(db_, id);
}

PieceRecord Workspace::step_piece(int64_t id, int delta) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  const auto current = read_piece(db_, id);
  if (!current) no_such_piece(id);
  const int version = current->version + delta;
  if (version < 1) throw_bad_argument("piece " + std::to_string(id) + " has nothing to undo");
  if (version > current->latest)
    throw_bad_argument("piece " + std::to_string(id) + " has nothing to redo");
  Statement up(db_, "UPDATE pieces SET version = ?, updated = ? WHERE id = ?");
  up.bind(1, int64_t(version)).bind(2, utc_now_iso8601()).bind(3, id).run();
  tx.commit();
  return *read_piece(db_, id);
}

bool Workspace::delete_piece(int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  Statement del(db_, "DELETE FROM pieces WHERE id = ?");
  del.bind(1, id).run();
  const bool deleted = sqlite3_changes(db_) > 0;
  tx.commit();
  return deleted;
}

}  // namespace choreo
