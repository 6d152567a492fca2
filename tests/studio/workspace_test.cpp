// The workspace catalogue: files before rows, unique names, paths that cannot escape, --check.
#include "studio/workspace.h"

#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "motion/error.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

Motion small_motion(int frames = 12, int points = 3) {
  Motion m(frames, points, 30.0f);
  for (int f = 0; f < frames; ++f)
    for (int p = 0; p < points; ++p) {
      float* v = m.at(f, p);
      v[0] = float(p);
      v[1] = 0.1f * float(f);
      v[2] = float(p * f) * 0.01f;
    }
  return m;
}

using test::error_of;

TEST(Workspace, CreatesFoldersAndCatalogueInWalMode) {
  const std::string dir = test::scratch_dir("ws-create") + "/fresh";
  auto ws = Workspace::open(dir);
  EXPECT_TRUE(fs::is_directory(dir + "/takes"));
  EXPECT_TRUE(fs::is_directory(dir + "/models"));
  ASSERT_TRUE(fs::is_regular_file(dir + "/catalogue.sqlite"));

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/catalogue.sqlite").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db, "SELECT version FROM schema_version", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), kWorkspaceSchemaVersion);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST(Workspace, OpenWithoutCreateNamesTheMissingFolder) {
  const std::string dir = test::scratch_dir("ws-missing") + "/nope";
  EXPECT_EQ(error_of([&] { Workspace::open(dir, false); }),
            dir + ": no such workspace (run `choreo studio --workspace " + dir + "` to create it)");
  // `--check` of some other folder says so instead of making a catalogue there.
  const std::string other = test::scratch_dir("ws-not-one");
  EXPECT_EQ(error_of([&] { Workspace::open(other, false); }),
            other + ": is not a choreo workspace: it has no catalogue.sqlite");
  EXPECT_FALSE(fs::exists(other + "/catalogue.sqlite"));
}

TEST(Workspace, AddTakeWritesTheFileThenTheRowAndSurvivesReopen) {
  const std::string dir = test::scratch_dir("ws-add");
  int64_t id = 0;
  {
    auto ws = Workspace::open(dir);
    NewTake info;
    info.source = "phrase one.bvh";
    info.format = "bvh";
    const TakeRecord t = ws->add_take(small_motion(), info);
    id = t.id;
    EXPECT_EQ(t.name, "phrase one");
    EXPECT_EQ(t.file, "takes/phrase_one.json");
    EXPECT_TRUE(fs::is_regular_file(dir + "/takes/phrase_one.json"));
    EXPECT_EQ(t.frames, 12);
    EXPECT_EQ(t.points, 3);
  }
  auto ws = Workspace::open(dir);
  auto t = ws->find_take(id);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->source, "phrase one.bvh");
  EXPECT_EQ(t->kind, "imported");
  auto m = ws->load_take(id);
  EXPECT_EQ(m->frames, 12);
  EXPECT_FLOAT_EQ(m->at(5, 2)[1], 0.5f);
}

TEST(Workspace, ClashingNamesGetASuffixAndNothingIsOverwritten) {
  auto ws = Workspace::open(test::scratch_dir("ws-unique"));
  NewTake info;
  info.name = "salsa";
  const TakeRecord a = ws->add_take(small_motion(10), info);
  const TakeRecord b = ws->add_take(small_motion(20), info);
  EXPECT_EQ(a.name, "salsa");
  EXPECT_EQ(b.name, "salsa-2");
  EXPECT_NE(a.file, b.file);
  EXPECT_EQ(ws->load_take(a.id)->frames, 10);
  EXPECT_EQ(ws->load_take(b.id)->frames, 20);
}

TEST(Workspace, SuffixesCountPastNineAndFillGaps) {
  const std::string dir = test::scratch_dir("ws-suffix");
  auto ws = Workspace::open(dir);
  NewTake info;
  info.name = "solo";
  std::vector<TakeRecord> t;
  for (int i = 0; i < 12; ++i) t.push_back(ws->add_take(small_motion(), info));
  EXPECT_EQ(t[9].name, "solo-10");
  EXPECT_EQ(t[11].name, "solo-12");
  EXPECT_EQ(t[11].file, "takes/solo-12.json");
  info.name = "solo-1";  // a different base: not a suffix of "solo"
  EXPECT_EQ(ws->add_take(small_motion(), info).name, "solo-1");
  ASSERT_TRUE(ws->delete_take(t[4].id));  // solo-5 is free again
  info.name = "solo";
  EXPECT_EQ(ws->add_take(small_motion(), info).name, "solo-5");
  // A file left without its row is never overwritten.
  std::ofstream(dir + "/takes/solo-13.json") << "{}";
  const TakeRecord next = ws->add_take(small_motion(), info);
  EXPECT_EQ(next.name, "solo-13");
  EXPECT_EQ(next.file, "takes/solo-13-2.json");
}

TEST(Workspace, RenameOntoATakenNameFails) {
  auto ws = Workspace::open(test::scratch_dir("ws-rename"));
  NewTake info;
  info.name = "a";
  const TakeRecord a = ws->add_take(small_motion(), info);
  info.name = "b";
  const TakeRecord b = ws->add_take(small_motion(), info);
  TakePatch patch;
  patch.name = "a";
  EXPECT_EQ(error_of([&] { ws->update_take(b.id, patch); }),
            "a take named 'a' already exists (id " + std::to_string(a.id) + ")");
  patch.name = "c";
  patch.favourite = true;
  patch.notes = "the turn at 0:12";
  const TakeRecord c = ws->update_take(b.id, patch);
  EXPECT_EQ(c.name, "c");
  EXPECT_TRUE(c.favourite);
  EXPECT_EQ(c.notes, "the turn at 0:12");
}

TEST(Workspace, DeleteRemovesTheRowAndTheFile) {
  const std::string dir = test::scratch_dir("ws-delete");
  auto ws = Workspace::open(dir);
  const TakeRecord t = ws->add_take(small_motion(), {});
  ASSERT_TRUE(fs::exists(dir + "/" + t.file));
  EXPECT_TRUE(ws->delete_take(t.id));
  EXPECT_FALSE(fs::exists(dir + "/" + t.file));
  EXPECT_FALSE(ws->find_take(t.id).has_value());
  EXPECT_FALSE(ws->delete_take(t.id));
}

TEST(Workspace, ResolveRefusesPathsThatLeaveTheWorkspace) {
  const std::string dir = test::scratch_dir("ws-escape");
  auto ws = Workspace::open(dir);
  EXPECT_EQ(error_of([&] { ws->resolve("../outside.json"); }),
            "workspace path '../outside.json' contains '..'; expected a path inside the workspace");
  EXPECT_EQ(error_of([&] { ws->resolve("takes/../../x"); }),
            "workspace path 'takes/../../x' contains '..'; expected a path inside the workspace");
  EXPECT_EQ(error_of([&] { ws->resolve("/etc/passwd"); }),
            "workspace path '/etc/passwd' is absolute; expected a path inside the workspace");
  EXPECT_EQ(error_of([&] { ws->resolve(""); }), "workspace path is empty");
  fs::create_directories(dir + "/../elsewhere");
  fs::create_directory_symlink(fs::canonical(dir + "/../elsewhere"), dir + "/takes/link");
  EXPECT_EQ(error_of([&] { ws->resolve("takes/link/secret.json"); }),
            "workspace path 'takes/link/secret.json' leaves the workspace");
  EXPECT_EQ(ws->resolve("takes/a.json"), (fs::canonical(dir) / "takes/a.json").string());
}

TEST(Workspace, CheckListsDanglingRowsAndFilesWithoutRows) {
  const std::string dir = test::scratch_dir("ws-check");
  auto ws = Workspace::open(dir);
  NewTake info;
  info.name = "kept";
  ws->add_take(small_motion(), info);
  info.name = "lost";
  const TakeRecord lost = ws->add_take(small_motion(), info);
  EXPECT_TRUE(ws->check().ok());

  fs::remove(dir + "/" + lost.file);
  std::ofstream(dir + "/takes/stray.json") << "{}";
  std::ofstream(dir + "/takes/.kept.json.tmp123") << "{";
  const CheckReport report = ws->check();
  EXPECT_EQ(report.takes, 2);
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_EQ(report.problems[0],
            "take " + std::to_string(lost.id) + " (lost): file takes/lost.json is missing");
  // What a kill -9 leaves is listed apart: the catalogue itself is still consistent.
  ASSERT_EQ(report.leftovers.size(), 2u);
  EXPECT_EQ(report.leftovers[0], "temporary file takes/.kept.json.tmp123 (from an interrupted write)");
  EXPECT_EQ(report.leftovers[1],
            "file takes/stray.json has no catalogue row (an interrupted import, save or training)");
  EXPECT_EQ(report.serving_pid, 0);
}

TEST(Workspace, OneStudioPerWorkspace) {
  const std::string dir = test::scratch_dir("ws-lock");
  auto first = Workspace::open(dir);
  first->lock_for_serving();
  EXPECT_EQ(first->check().serving_pid, int(::getpid()));
  auto second = Workspace::open(dir);
  EXPECT_EQ(second->check().serving_pid, int(::getpid()));  // read from studio.lock
  EXPECT_EQ(error_of([&] { second->lock_for_serving(); }),
            fs::canonical(dir).string() + ": the workspace is in use by another choreo studio (pid " +
                std::to_string(::getpid()) + "); stop it first, or pick another --workspace");
  first.reset();  // the lock goes with it
  EXPECT_NO_THROW(second->lock_for_serving());
}

TEST(Workspace, RecoverTidiesWhatAKilledStudioLeft) {
  const std::string dir = test::scratch_dir("ws-recover");
  auto ws = Workspace::open(dir);
  NewTake info;
  info.name = "kept";
  const TakeRecord kept = ws->add_take(small_motion(), info);
  std::ofstream(dir + "/takes/.kept.json.tmp42") << "{";
  std::ofstream(dir + "/takes/orphan.json") << "{}";
  std::ofstream(dir + "/tmp/upload-1") << "half an upload";
  JobRecord job;
  job.kind = "train";
  job.status = "running";
  job.settings = {{"model_file", "models/never-written.choreo"}, {"model_name", "never"}};
  job = ws->add_job(job);
  EXPECT_EQ(ws->check().leftovers.size(), 4u);

  EXPECT_EQ(error_of([&] { ws->recover(); }),
            "Workspace::recover needs lock_for_serving() first");
  ws->lock_for_serving();
  const std::vector<std::string> actions = ws->recover();
  EXPECT_EQ(actions, (std::vector<std::string>{
                         "removed the temporary file takes/.kept.json.tmp42",
                         "removed the temporary file tmp/upload-1",
                         "marked job " + std::to_string(job.id) + " interrupted",
                         "moved takes/orphan.json (no catalogue row) to lost+found/takes/orphan.json",
                     }));
  EXPECT_TRUE(fs::exists(dir + "/lost+found/takes/orphan.json"));  // moved, never deleted
  EXPECT_EQ(ws->find_job(job.id)->status, "interrupted");
  const CheckReport after = ws->check();
  EXPECT_TRUE(after.ok());
  EXPECT_TRUE(after.leftovers.empty()) << after.leftovers[0];
  EXPECT_EQ(ws->load_take(kept.id)->frames, small_motion().frames);
  EXPECT_TRUE(ws->recover().empty());  // nothing left to do
}

TEST(Workspace, ModelsAndJobsAreCatalogued) {
  const std::string dir = test::scratch_dir("ws-models");
  auto ws = Workspace::open(dir);
  ModelRecord m;
  m.name = "ae";
  m.family = "pose-ae";
  m.file = ws->reserve_model_file("ae");
  EXPECT_EQ(m.file, "models/ae.choreo");
  EXPECT_EQ(error_of([&] { ws->add_model(m); }),
            "models/ae.choreo: model file is missing; write it before cataloguing it");
  std::ofstream(dir + "/" + m.file) << "x";
  m.trained_from = {1, 2};
  const ModelRecord added = ws->add_model(m);
  EXPECT_GT(added.id, 0);
  auto found = ws->find_model(added.id);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->trained_from, (std::vector<int64_t>{1, 2}));

  JobRecord job;
  job.kind = "train";
  job.status = "running";
  job = ws->add_job(job);
  job.status = "finished";
  job.progress = {{"step", 10}};
  ws->update_job(job);
  EXPECT_EQ(ws->find_job(job.id)->status, "finished");
  EXPECT_EQ(ws->find_job(job.id)->progress["step"], 10);
  EXPECT_TRUE(ws->check().ok());
}

TEST(Workspace, SlugKeepsFileNamesSafe) {
  EXPECT_EQ(slug("60_10 scaled"), "60_10_scaled");
  EXPECT_EQ(slug("../../etc"), "etc");
  EXPECT_EQ(slug(""), "take");
  EXPECT_EQ(slug("a/b\\c"), "a_b_c");
}

}  // namespace
}  // namespace choreo
