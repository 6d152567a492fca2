// The fast LSTM step against LibTorch's LSTM, and RNN generation from a tiny trained model.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <torch/torch.h>

#include "generate/rnn_generate.h"
#include "generate_test_models.h"
#include "models/fast_lstm.h"
#include "models/lstm_pack.h"
#include "models/model.h"
#include "models/rnn_sampler.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {
namespace {

TEST(FastLstm, MatchesTorchLstmStepByStep) {
  torch::manual_seed(3);
  torch::NoGradGuard no_grad;
  for (int batch : {1, 3}) {
    torch::nn::LSTM ref(torch::nn::LSTMOptions(/*input_size=*/21, /*hidden_size=*/17).num_layers(3).batch_first(true));
    FastLstm fast(pack_lstm(ref));
    fast.reset(batch);
    torch::Tensor x = torch::randn({batch, 12, 21});  // (B, T, D)
    auto [out, state] = ref->forward(x);            // (B, T, H)
    for (int t = 0; t < 12; ++t) {
      torch::Tensor xt = x.select(1, t).contiguous();
      const float* h = fast.step(xt.data_ptr<float>());
      torch::Tensor want = out.select(1, t).contiguous();
      for (int i = 0; i < batch * 17; ++i) ASSERT_NEAR(h[i], want.data_ptr<float>()[i], 1e-5) << "t " << t;
    }
    // The final state matches torch's (layers, B, H) layout.
    std::vector<float> h(3 * batch * 17), c(3 * batch * 17);
    fast.get_state(h.data(), c.data());
    torch::Tensor hc = std::get<0>(state).contiguous(), cc = std::get<1>(state).contiguous();
    for (size_t i = 0; i < h.size(); ++i) {
      ASSERT_NEAR(h[i], hc.data_ptr<float>()[i], 1e-5);
      ASSERT_NEAR(c[i], cc.data_ptr<float>()[i], 1e-5);
    }
  }
}

TEST(FastLstm, RejectsMismatchedLayers) {
  LstmWeights a{4, 3, std::vector<float>(48), std::vector<float>(36), std::vector<float>(12), std::vector<float>(12)};
  LstmWeights b{5, 3, std::vector<float>(60), std::vector<float>(36), std::vector<float>(12), std::vector<float>(12)};
  try {
    FastLstm bad({a, b});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "FastLstm: layer 1 reads 5 inputs, the layer below has 3");
  }
}

TEST(RnnSampler, MeanModeEqualsTheTorchHeadsLikeliestMean) {
  torch::manual_seed(5);
  torch::NoGradGuard no_grad;
  LstmMdnOptions o;
  o.layers = 2;
  o.hidden = 16;
  o.mixtures = 4;
  LstmMdn net(/*dims=*/9, o);
  net->eval();
  RnnSampler s(*net);
  torch::Tensor x = torch::randn({1, 5, 9});
  MdnParams p = net->forward(x);
  s.reset(1);
  for (int t = 0; t < 5; ++t) s.feed(x.select(1, t).contiguous().data_ptr<float>());
  std::vector<std::mt19937_64> rngs(1);
  std::vector<float> got(9);
  MdnSampling mean;
  mean.mean = true;
  s.sample(mean, rngs, got.data());
  const int64_t k = p.logits[0][4].argmax().item<int64_t>();
  torch::Tensor want = p.means[0][4][k].contiguous();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(got[i], want.data_ptr<float>()[i], 1e-5);
}

class RnnGenerate : public ::testing::Test {
 protected:
  void SetUp() override {
    CHOREO_REQUIRE_SHARED_DATA();
    model_path = test::tiny_model(Family::Rnn);
  }
  std::string model_path;
};

TEST_F(RnnGenerate, ShapesNamesFpsAndSeeds) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  RnnGenerateOptions o;
  o.frames = 37;
  o.count = 3;
  o.seed = 11;
  RnnGenerated a = generate_rnn(model, &prompt, 100, o);
  ASSERT_EQ(a.takes.size(), 3u);
  EXPECT_EQ(a.context, "prompt");
  for (const Motion& m : a.takes) {
    EXPECT_EQ(m.frames, 37);
    EXPECT_EQ(m.points, prompt.points);
    EXPECT_EQ(m.names, prompt.names);
    EXPECT_FLOAT_EQ(m.fps, prompt.fps);
    EXPECT_EQ(m.edges.size(), prompt.edges.size());
    for (float v : m.positions) ASSERT_TRUE(std::isfinite(v));
  }
  RnnGenerated b = generate_rnn(model, &prompt, 100, o);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a.takes[k].positions, b.takes[k].positions);
  EXPECT_NE(a.takes[0].positions, a.takes[1].positions);  // seeds 11 and 12
  o.seed = 12;
  o.count = 1;
  RnnGenerated c = generate_rnn(model, &prompt, 100, o);
  // Take k of a batch is the take a single run with seed + k makes.
  for (size_t i = 0; i < c.takes[0].positions.size(); ++i)
    ASSERT_NEAR(c.takes[0].positions[i], a.takes[1].positions[i], 1e-4);
  // The continuation stays in the prompt's room: near where the prompt's context ended.
  const float* last = prompt.at(109, 0);
  double dist = 0;
  for (int k = 0; k < 3; ++k) dist += std::abs(a.takes[0].at(0, 0)[k] - last[k]);
  EXPECT_LT(dist, 1.5);
}

// σ on a region (RnnGenerateOptions::sigma_points, `choreo live`'s /choreo/joints): the first
// frame, drawn from one mixture with one noise, differs from the model's own σ only in the
// region's joints (the body left free, so that no bone ties the others to them).
TEST_F(RnnGenerate, SigmaOnARegionScalesOnlyThoseJoints) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  RnnGenerateOptions o;
  o.frames = 1;
  o.seed = 5;
  o.temperature = 0.0f;
  o.keep_body = o.keep_joints = false;
  const Motion plain = generate_rnn(model, &prompt, 100, o).takes[0];
  o.sigma_scale = 8.0f;
  o.sigma_points = {3, 5, 9, 11};  // the paper's 15 points: the arms
  const Motion arms = generate_rnn(model, &prompt, 100, o).takes[0];
  double moved = 0;
  for (int p = 0; p < prompt.points; ++p) {
    const bool in = std::find(o.sigma_points.begin(), o.sigma_points.end(), p) != o.sigma_points.end();
    for (int c = 0; c < 3; ++c) {
      if (!in) EXPECT_FLOAT_EQ(arms.at(0, p)[c], plain.at(0, p)[c]) << "point " << p;
      if (in) moved += std::abs(arms.at(0, p)[c] - plain.at(0, p)[c]);
    }
  }
  EXPECT_GT(moved, 0.0);
}

TEST_F(RnnGenerate, MeanModeIsDeterministicAndUnconditionalWorks) {
  const Model model = Model::load(model_path, "cpu");
  RnnGenerateOptions o;
  o.frames = 20;
  o.count = 2;
  o.mean = true;
  RnnGenerated g = generate_rnn(model, nullptr, 0, o);
  EXPECT_NE(g.context, "prompt");
  ASSERT_EQ(g.takes.size(), 2u);
  EXPECT_EQ(g.takes[0].positions, g.takes[1].positions);  // no randomness in mean mode
  o.stateful = false;
  RnnGenerated w = generate_rnn(model, nullptr, 0, o);
  EXPECT_FALSE(w.stateful);
  EXPECT_EQ(w.takes[0].frames, 20);
}

TEST_F(RnnGenerate, BadPromptsAndModelsAreClearErrors) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  RnnGenerateOptions o;
  try {
    generate_rnn(model, &prompt, 1995, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the prompt is too short: the model continues 10 frames of context, the "
                           "prompt has 5 frames from frame 1995");
  }
  const Motion other = read_motion(test::shared_file("cmu/60_10_scaled.bvh"));
  try {
    generate_rnn(model, &other, 0, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the prompt has 43 points, the model has 15");
  }
  // A prompt at another frame rate would be continued at the wrong pace: said, not resampled.
  Motion faster = prompt;
  faster.fps = 140;
  EXPECT_EQ(test::error_of([&] { generate_rnn(model, &faster, 0, o); }),
            "the prompt is at 140 fps, the model dances at 35 fps: resample it first (choreo convert "
            "IN OUT --fps 35)");
  o.sigma_scale = -1;
  EXPECT_THROW(generate_rnn(model, &prompt, 0, o), Error);
  const Model ae = Model::load(test::tiny_model(Family::PoseAe), "cpu");
  try {
    generate_rnn(ae, &prompt, 0, RnnGenerateOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "generate needs a rnn model, this is a pose-ae model");
  }
}

// The stream's promise: the same frames as one generate_rnn call, however they are asked for,
// in both rollout modes (the stateful one feeds each block lazily, the window one re-reads).
TEST_F(RnnGenerate, AStreamMakesTheOneShotFramesOneAtATime) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  for (bool stateful : {true, false}) {
    RnnGenerateOptions o;
    o.frames = 23;
    o.seed = 5;
    o.stateful = stateful;
    const Motion whole = generate_rnn(model, &prompt, 300, o).takes.front();
    RnnStream stream(model, &prompt, 300, o);
    EXPECT_EQ(stream.context(), "prompt");
    std::vector<float> streamed;
    for (int asked : {1, 1, 5, 1, 15}) {
      const Motion part = stream.next(asked);
      ASSERT_EQ(part.frames, asked);
      EXPECT_EQ(part.names, prompt.names);
      streamed.insert(streamed.end(), part.positions.begin(), part.positions.end());
    }
    EXPECT_EQ(streamed, whole.positions) << (stateful ? "stateful" : "windows");
  }
}

TEST_F(RnnGenerate, AStreamsSigmaAndSeedChangeTheNextFrame) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  RnnGenerateOptions o;
  o.seed = 3;
  RnnStream a(model, &prompt, 100, o), b(model, &prompt, 100, o);
  EXPECT_EQ(a.next(4).positions, b.next(4).positions);
  RnnGenerateOptions wider = o;
  wider.sigma_scale = 3.0f;
  b.set_options(wider);
  EXPECT_NE(a.next(1).positions, b.next(1).positions);  // the very next frame
  // A new seed from the same frames replays: reseed both and restart them from one context.
  RnnGenerateOptions other = o;
  other.seed = 9;
  a.set_options(other);
  b.set_options(other);
  const Motion from = prompt.slice(500, 510);
  a.restart(from);
  b.restart(from);
  EXPECT_EQ(a.context(), "restart");
  EXPECT_EQ(a.next(6).positions, b.next(6).positions);
  wider.sigma_scale = -1;
  EXPECT_THROW(a.set_options(wider), Error);
  EXPECT_THROW(a.next(0), Error);
  try {
    a.restart(read_motion(test::shared_file("cmu/60_10_scaled.bvh")));
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the context has 43 points, the model has 15");
  }
}

// A live stream drops frames queued with old controls: the stream takes them back and redraws
// from the same mixtures (here without randomness, so the redrawn frames are the same).
TEST_F(RnnGenerate, AStreamTakesBackFramesAndRedrawsThemFromTheSameMixture) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  for (bool stateful : {true, false}) {
    RnnGenerateOptions o;
    o.mean = true;
    o.stateful = stateful;
    RnnStream a(model, &prompt, 200, o), b(model, &prompt, 200, o);
    const Motion want = a.next(6);
    b.next(4);
    ASSERT_TRUE(b.rewind(3));
    std::vector<float> got = b.next(5).positions;
    EXPECT_EQ(got, std::vector<float>(want.positions.begin() + 15 * 3, want.positions.end()))
        << (stateful ? "stateful" : "windows");
    EXPECT_FALSE(b.rewind(100));  // more than it keeps: nothing changes
    EXPECT_EQ(b.next(1).positions, a.next(1).positions);
  }
}

TEST_F(RnnGenerate, ARolloutAskedInPiecesEqualsOneRollout) {
  const Model model = Model::load(model_path, "cpu");
  const Motion prompt = read_motion(test::mariel_file());
  const Prepared p = apply_pipeline(model.pipeline(), prompt.slice(0, model.lookback()));
  RolloutOptions r;
  r.frames = 12;
  r.count = 2;
  r.seed = 4;
  r.smoothness = 0.9f;
  const std::vector<float> whole = model.rollout(p.data.data(), model.lookback(), r);
  RnnRollout stream = model.start_rollout(p.data.data(), model.lookback(), r);
  const std::vector<float> first = stream.next(5), second = stream.next(7);  // (2, 5, D), (2, 7, D)
  const size_t D = size_t(model.dims());
  for (int b = 0; b < 2; ++b) {
    std::vector<float> joined(first.begin() + b * 5 * D, first.begin() + (b + 1) * 5 * D);
    joined.insert(joined.end(), second.begin() + b * 7 * D, second.begin() + (b + 1) * 7 * D);
    EXPECT_EQ(joined, std::vector<float>(whole.begin() + b * 12 * D, whole.begin() + (b + 1) * 12 * D));
  }
}

TEST_F(RnnGenerate, AStopFlagEndsTheTakesWhereTheyAreAndUnsetTheyAreTheSame) {
  const Model model = Model::load(model_path, "cpu");
  RnnGenerateOptions o;
  o.frames = 100;  // more than one block: the stoppable rollout is made in pieces
  o.count = 2;
  o.seed = 3;
  const RnnGenerated plain = generate_rnn(model, nullptr, 0, o);
  std::atomic<bool> stop{false};
  o.stop = &stop;
  const RnnGenerated watched = generate_rnn(model, nullptr, 0, o);
  EXPECT_FALSE(watched.interrupted);
  ASSERT_EQ(watched.takes.size(), 2u);
  for (size_t k = 0; k < 2; ++k) EXPECT_EQ(watched.takes[k].positions, plain.takes[k].positions);
  stop = true;
  const RnnGenerated stopped = generate_rnn(model, nullptr, 0, o);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_TRUE(stopped.takes.empty());
}

}  // namespace
}  // namespace choreo
