// `choreo train` killed with SIGKILL at random moments, again and again: every time, the model
// file that was there is still loadable (checkpoints are written to a temporary file and
// renamed), the metrics log holds only whole records, and --resume carries on from the last
// checkpoint. The moments are random on purpose; the seed is printed so a failure can be rerun.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <csignal>
#include <sstream>
#include <thread>

#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

struct LogCheck {
  long long last_step = 0;
  int records = 0;
  std::string problem;  // "" when every line is a whole record with a larger step than the last
};

LogCheck check_metrics_log(const std::string& path) {
  LogCheck c;
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  size_t begin = 0;
  for (size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    const std::string line = text.substr(begin, end - begin);
    const auto rec = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!rec.is_object() || !rec.contains("step")) {
      c.problem = "not a record: '" + line + "'";
      return c;
    }
    const long long step = rec["step"].get<long long>();
    if (step <= c.last_step) {
      c.problem = "step " + std::to_string(step) + " after step " + std::to_string(c.last_step);
      return c;
    }
    c.last_step = step;
    ++c.records;
  }
  if (begin != text.size()) c.problem = "a final line without its newline: '" + text.substr(begin) + "'";
  return c;
}

int temporaries_beside(const std::string& path) {
  int n = 0;
  const std::string prefix = "." + fs::path(path).filename().string() + ".tmp";
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
  return n;
}

TEST(CrashSafety, TrainKilledAtRandomMomentsKeepsItsCheckpointAndLog) {
  const std::string dir = test::scratch_dir("crash-train");
  const std::string data = dir + "/phrase.npy", model = dir + "/m.choreo";
  write_motion(data, test::swinging_phrase(240, 15, 60.0f));
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("random kill moments from seed " + std::to_string(seed));

  long long model_step = 0;
  int rounds_that_advanced = 0;
  for (int round = 0; round < 8; ++round) {
    std::vector<std::string> args = {"train", "rnn", "--preset", "quick", "--data", data,
                                     "--out", model, "--threads", "1", "--steps", "1000000",
                                     "--checkpoint-every", "1", "--hidden", "16", "--layers", "1",
                                     "--mixtures", "2", "--lookback", "8", "--batch", "8"};
    if (fs::exists(model)) args.insert(args.end(), {"--resume", model});
    test::ChoreoProcess train(args, dir + "/train-" + std::to_string(round) + ".log");
    // Kill it at a random moment once it is training: between checkpoints, while one is being
    // written (every step writes one here), or while a metrics record is appended.
    ASSERT_NE(train.wait_for_line(" steps (", 60), "") << train.log();
    const int delay_ms = std::uniform_int_distribution<int>(0, 1500)(rng);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    train.kill_hard();
    SCOPED_TRACE("round " + std::to_string(round) + ", killed " + std::to_string(delay_ms) +
                 " ms into training");

    if (!fs::exists(model)) continue;  // killed before the first checkpoint: nothing to keep
    const auto info = test::run_choreo("info --json '" + model + "'");
    ASSERT_EQ(info.exit_code, 0) << info.output;
    const long long step = nlohmann::json::parse(info.output)["training"]["step"].get<long long>();
    EXPECT_GE(step, model_step) << "the checkpoint went back in time";
    if (step > model_step) ++rounds_that_advanced;
    model_step = step;

    const LogCheck log = check_metrics_log(model + ".metrics.jsonl");
    EXPECT_EQ(log.problem, "");
    // The record follows its checkpoint, so the log is never ahead of the model.
    EXPECT_LE(log.last_step, model_step);
    EXPECT_GE(log.last_step, model_step - 1);
    // A kill mid-write leaves at most the one temporary file; the next run removes it.
    EXPECT_LE(temporaries_beside(model), 1);
  }
  EXPECT_GE(rounds_that_advanced, 4) << "resume did not carry training on across the kills";

  // After all that, the model still resumes and finishes cleanly.
  const auto finish = test::run_choreo(
      "train rnn --preset quick --threads 1 --data '" + data + "' --out '" + model +
      "' --resume '" + model + "' --steps " + std::to_string(model_step + 3) +
      " --checkpoint-every 1 --hidden 16 --layers 1 --mixtures 2 --lookback 8 --batch 8");
  ASSERT_EQ(finish.exit_code, 0) << finish.output;
  EXPECT_EQ(temporaries_beside(model), 0);
  const LogCheck log = check_metrics_log(model + ".metrics.jsonl");
  EXPECT_EQ(log.problem, "");
  EXPECT_EQ(log.last_step, model_step + 3);
}

TEST(CrashSafety, SigtermStopsTrainAtACheckpoint) {
  const std::string dir = test::scratch_dir("sigterm-train");
  const std::string data = dir + "/phrase.npy", model = dir + "/m.choreo";
  write_motion(data, test::swinging_phrase(240, 15, 60.0f));
  test::ChoreoProcess train({"train", "rnn", "--preset", "quick", "--data", data, "--out", model,
                             "--threads", "1", "--steps", "1000000", "--checkpoint-every",
                             "100000", "--hidden", "16", "--layers", "1", "--mixtures", "2",
                             "--lookback", "8", "--batch", "8"},
                            dir + "/train.log");
  ASSERT_NE(train.wait_for_line(" steps (", 60), "") << train.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  train.signal(SIGTERM);
  EXPECT_EQ(train.wait(), 130) << train.log();
  EXPECT_NE(train.log().find("interrupted at step "), std::string::npos) << train.log();
  const auto info = test::run_choreo("info --json '" + model + "'");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_GT(nlohmann::json::parse(info.output)["training"]["step"].get<long long>(), 0);
}

TEST(CrashSafety, SigtermDuringTheSamplingFitKeepsTheTrainedModel) {
  const std::string dir = test::scratch_dir("sigterm-fit");
  const std::string data = dir + "/phrase.npy", model = dir + "/m.choreo";
  write_motion(data, test::swinging_phrase(240, 15, 60.0f));
  // A sliding-window RNN of 2 x 256 trains its 3 steps in a moment and takes tens of seconds
  // to fit without a limit: the signal comes during the fit.
  test::ChoreoProcess train({"train", "rnn", "--preset", "quick", "--data", data, "--out", model,
                             "--threads", "1", "--steps", "3", "--hidden", "256", "--layers", "2",
                             "--mode", "windows", "--lookback", "8", "--batch", "8",
                             "--fit-share", "0"},
                            dir + "/train.log");
  ASSERT_NE(train.wait_for_line("sampling: fitting", 120), "") << train.log();
  train.signal(SIGTERM);
  EXPECT_EQ(train.wait(), 130) << train.log();
  EXPECT_NE(train.log().find("interrupted while fitting the σ scale at step 3"), std::string::npos)
      << train.log();
  EXPECT_EQ(train.log().find("sampling: σ scale"), std::string::npos) << train.log();
  const auto info = test::run_choreo("info --json '" + model + "'");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto meta = nlohmann::json::parse(info.output);
  EXPECT_EQ(meta["training"]["step"].get<long long>(), 3);
  EXPECT_FALSE(meta.contains("sampling")) << info.output;
  EXPECT_EQ(temporaries_beside(model), 0);
}

}  // namespace
}  // namespace choreo
