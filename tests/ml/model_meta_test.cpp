// ModelMeta, the one typed form of a model file's metadata, and Model::rollout, the one RNN
// rollout: what the trainer writes reads back unchanged, old files keep loading, unprompted
// generation starts from the stored frames only, and "temperature" means the component pick.
#include <gtest/gtest.h>

#include "generate/rnn_generate.h"
#include "generate_test_models.h"
#include "models/model.h"
#include "models/model_file.h"
#include "motion/error.h"

namespace choreo {
namespace {

TEST(ModelMeta, WhatTheTrainerWroteReadsBackUnchanged) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (Family f : {Family::Rnn, Family::PoseAe, Family::SeqVae}) {
    const std::string path = test::tiny_model(f);
    const ModelFile file = read_model_file(path);
    const ModelMeta meta = model_meta_from_json(file.meta, path);
    EXPECT_EQ(meta.options.family, f);
    EXPECT_EQ(meta.recipe, "v2");
    EXPECT_GT(meta.seed_rows, 0) << to_string(f);
    EXPECT_EQ(meta.seed_frames.size(), size_t(meta.seed_rows) * meta.points() * 3);
    EXPECT_EQ(meta.latent_stats.has_value(), f == Family::SeqVae);
    EXPECT_GT(meta.training.step, 0);
    // Read and written in one place: nothing is lost or renamed on the way through.
    EXPECT_EQ(to_json(meta), file.meta) << to_string(f);
  }
}

// A file of choreo 0.1 stores no seed frames but names its training files, which are still
// readable here: generation must not go back to them.
TEST(ModelMeta, UnpromptedGenerationNeverReadsTheTrainingFiles) {
  CHOREO_REQUIRE_SHARED_DATA();
  ModelFile file = read_model_file(test::tiny_model(Family::Rnn));
  ASSERT_FALSE(file.meta["data"]["files"].empty());
  file.meta.erase("seed_frames");
  const std::string path = test::scratch_dir("meta-no-seed") + "/old.choreo";
  write_model_file(path, file);
  const Model old = Model::load(path, "cpu");
  EXPECT_EQ(old.meta().seed_rows, 0);
  try {
    generate_rnn(old, nullptr, 0, RnnGenerateOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "the model stores no seed frames (it was written before choreo 0.2) and has no "
                 "PCA mean pose: pass --prompt FILE to start from");
  }
}

TEST(ModelMeta, BadSeedFramesAndMissingKeysNameTheFile) {
  CHOREO_REQUIRE_SHARED_DATA();
  ModelFile file = read_model_file(test::tiny_model(Family::Rnn));
  const std::string path = test::scratch_dir("meta-bad") + "/bad.choreo";
  auto error_of = [&](const nlohmann::json& meta) -> std::string {
    try {
      model_meta_from_json(meta, path);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  nlohmann::json meta = file.meta;
  meta["seed_frames"] = nlohmann::json::parse("[[1, 2, 3]]");
  EXPECT_EQ(error_of(meta), path + ": seed_frames rows have 3 values, expected 45");
  meta = file.meta;
  meta.erase("pipeline");
  EXPECT_EQ(error_of(meta), path + ": metadata lacks 'options', 'pipeline' or 'shape'");
  meta = file.meta;
  meta["training"]["step"] = "many";
  EXPECT_EQ(error_of(meta).rfind(path + ": bad metadata: ", 0), 0u) << error_of(meta);
}

TEST(ModelRollout, TemperatureIsThePickAndSigmaScaleTheNoise) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model rnn = Model::load(test::tiny_model(Family::Rnn), "cpu");
  const ModelMeta& meta = rnn.meta();
  ASSERT_GE(meta.seed_rows, rnn.lookback());
  const float* seed = meta.seed_frames.data();
  RolloutOptions mean;
  mean.frames = 15;
  mean.mean = true;
  mean.seed = 1;
  const std::vector<float> a = rnn.rollout(seed, rnn.lookback(), mean);
  EXPECT_EQ(a.size(), size_t(15 * rnn.dims()));
  // Temperature 0 picks the likeliest component and σ scale 0 adds no noise: the mean rollout,
  // whatever the seed.
  RolloutOptions cold;
  cold.frames = 15;
  cold.temperature = 0.0f;
  cold.sigma_scale = 0.0f;
  cold.seed = 99;
  EXPECT_EQ(rnn.rollout(seed, rnn.lookback(), cold), a);
  // With noise the seed matters, and take b of a batch is the take seed + b makes alone.
  RolloutOptions warm;
  warm.frames = 15;
  warm.count = 2;
  warm.seed = 4;
  const std::vector<float> pair = rnn.rollout(seed, rnn.lookback(), warm);
  ASSERT_EQ(pair.size(), size_t(2 * 15 * rnn.dims()));
  warm.count = 1;
  warm.seed = 5;
  const std::vector<float> second = rnn.rollout(seed, rnn.lookback(), warm);
  EXPECT_NE(std::vector<float>(pair.begin(), pair.begin() + second.size()), second);
  for (size_t i = 0; i < second.size(); ++i) ASSERT_NEAR(pair[second.size() + i], second[i], 1e-3);
  RolloutOptions none;
  none.count = 0;
  EXPECT_THROW(rnn.rollout(seed, rnn.lookback(), none), Error);
}

}  // namespace
}  // namespace choreo
