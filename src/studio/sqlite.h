// The little of SQLite the workspace needs, owned in one place: running a statement, prepared
// statements with typed binds and columns, and a transaction that rolls back unless committed.
// Every failure throws choreo::Error (Io) naming catalogue.sqlite and SQLite's own message.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace choreo::sqlite {

[[noreturn]] void throw_error(sqlite3* db, const std::string& what);
void exec(sqlite3* db, const char* sql);

// One prepared statement; binds and columns are numbered like SQLite's (binds from 1, columns
// from 0).
class Statement {
 public:
  Statement(sqlite3* db, const char* sql);
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, int64_t v);
  Statement& bind(int i, double v);
  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, const std::optional<int64_t>& v);
  bool step();  // true while there is a row; throws on error
  void run() {
    while (step()) {
    }
  }
  int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::optional<int64_t> optional_integer(int col) const;
  std::string text(int col) const;
  nlohmann::json json(int col) const;  // discarded (not an exception) when the text is not JSON

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back if anything throws before commit().
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

}  // namespace choreo::sqlite
