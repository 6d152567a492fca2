// The stream end to end on loopback: a receiver thread on 127.0.0.1 gets bundles laid out as
// each layout says, control messages act on the running stream, and bad ones are ignored.
// Tiny models, trained for a few steps: these tests check plumbing, not dance.
#include "live/live_stream.h"

#include <gtest/gtest.h>

#include "live/live_control.h"
#include "live/live_source.h"
#include "live/osc_wire.h"
#include "live_test_support.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {
namespace {

std::shared_ptr<const Model> load(const std::string& path) {
  return std::make_shared<const Model>(Model::load(path, "cpu"));
}

LiveStreamOptions options_for(OscLayout layout) {
  LiveStreamOptions o;
  o.layout = layout;
  o.convention = default_convention(layout);
  o.fps = 60;
  return o;
}

// A tiny RNN streaming aitoolbox bundles to a receiver in the test (started, at least 3
// bundles received).
struct RunningRnnStream {
  test::OscCollector receiver;
  LiveStream stream{load(test::live_tiny_model("rnn", test::live_mariel())), std::nullopt, 0,
                    parse_osc_endpoint(receiver.address(), "--osc-out"),
                    options_for(OscLayout::AiToolbox)};
  RunningRnnStream() {
    stream.start();
    EXPECT_GE(receiver.wait_for(3).size(), 3u);
  }
};

// Polls (for at most 6 s, a guard against a hang) until `done()`; returns its last answer.
template <class Done>
bool wait_until(Done done) {
  for (int i = 0; i < 600 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

void expect_still_streaming(test::OscCollector& receiver, size_t more) {
  const size_t before = receiver.count();
  EXPECT_GE(receiver.wait_for(before + more).size(), before + more);
}

std::vector<std::vector<OscMessage>> stream_and_collect(const std::string& model, OscLayout layout,
                                                        size_t bundles) {
  test::OscCollector receiver;
  LiveStream stream(load(model), std::nullopt, 0,
                    parse_osc_endpoint(receiver.address(), "--osc-out"), options_for(layout));
  stream.start();
  auto got = receiver.wait_for(bundles);
  stream.stop();
  EXPECT_GE(got.size(), bundles) << "stats: sent " << stream.stats().frames_sent;
  EXPECT_TRUE(receiver.errors().empty());
  return got;
}

TEST(LiveStream, AiToolboxBundlesHoldEveryJointOfAMarkerModel) {
  CHOREO_REQUIRE_SHARED_DATA();
  const auto got = stream_and_collect(test::live_tiny_model("rnn", test::live_mariel()),
                                      OscLayout::AiToolbox, 10);
  for (const auto& bundle : got) {
    ASSERT_EQ(bundle.size(), 1u);  // no skeleton: positions only
    EXPECT_EQ(bundle[0].address, "/mocap/0/joint/pos_world");
    EXPECT_EQ(bundle[0].types(), std::string(15 * 3, 'f'));
  }
}

TEST(LiveStream, AiToolboxSendsRotationsForASkeletonModel) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string model = test::live_tiny_model("rnn", test::live_bvh());
  const int joints = load(model)->points();
  const auto got = stream_and_collect(model, OscLayout::AiToolbox, 10);
  for (const auto& bundle : got) {
    ASSERT_EQ(bundle.size(), 4u);
    EXPECT_EQ(bundle[0].types(), std::string(size_t(joints) * 3, 'f'));
    EXPECT_EQ(bundle[1].address, "/mocap/0/joint/rot_world");
    EXPECT_EQ(bundle[1].types(), std::string(size_t(joints) * 4, 'f'));
    EXPECT_EQ(bundle[2].address, "/mocap/0/joint/pos_local");
    EXPECT_EQ(bundle[3].address, "/mocap/0/joint/rot_local");
    EXPECT_EQ(bundle[3].types(), std::string(size_t(joints) * 4, 'f'));
  }
}

TEST(LiveStream, CleanFeetHoldsAModelsFeetAndAModelWithoutLegsIsSaid) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (const std::string& data : {test::live_bvh(), test::live_mariel()}) {
    test::OscCollector receiver;
    LiveStreamOptions o = options_for(OscLayout::AiToolbox);
    o.clean_feet = true;
    std::vector<std::string> logged;
    std::mutex m;
    o.log = [&](const std::string& line) {
      std::lock_guard<std::mutex> g(m);
      logged.push_back(line);
    };
    LiveStream stream(load(test::live_tiny_model("rnn", data)), std::nullopt, 0,
                      parse_osc_endpoint(receiver.address(), "--osc-out"), o);
    stream.start();
    EXPECT_GE(receiver.wait_for(30).size(), 30u);
    stream.stop();
    std::lock_guard<std::mutex> g(m);
    if (data == test::live_bvh()) {
      EXPECT_TRUE(logged.empty()) << logged.front();
    } else {  // the marker model streams on, its feet as they are, and says so once
      ASSERT_EQ(logged.size(), 1u);
      EXPECT_NE(logged[0].find("--clean-feet: the model's frames: no feet found"), std::string::npos) << logged[0];
    }
  }
}

TEST(LiveStream, VmcBundlesHaveRootBonesOkAndTime) {
  CHOREO_REQUIRE_SHARED_DATA();
  const auto got = stream_and_collect(test::live_tiny_model("rnn", test::live_mariel()),
                                      OscLayout::Vmc, 10);
  float last_time = -1;
  for (const auto& bundle : got) {
    ASSERT_EQ(bundle.size(), 1u + 15u + 2u);
    EXPECT_EQ(bundle.front().address, "/VMC/Ext/Root/Pos");
    for (size_t j = 1; j <= 15; ++j) {
      EXPECT_EQ(bundle[j].address, "/VMC/Ext/Bone/Pos");
      EXPECT_EQ(bundle[j].types(), "sfffffff");
    }
    EXPECT_EQ(bundle[16].address, "/VMC/Ext/OK");
    EXPECT_EQ(bundle[17].address, "/VMC/Ext/T");
    const float t = std::get<float>(bundle[17].args[0]);
    EXPECT_GT(t, last_time);  // one bundle per frame, in order
    last_time = t;
  }
}

TEST(LiveStream, RamBundlesFromAVaeChainOfPhrases) {
  CHOREO_REQUIRE_SHARED_DATA();
  // 16-frame phrases at 35 fps streamed at 60: 10 bundles need no more than one phrase, 60
  // cross at least one seam.
  const auto got = stream_and_collect(test::live_tiny_model("seq-vae", test::live_mariel()),
                                      OscLayout::Ram, 60);
  for (const auto& bundle : got) {
    ASSERT_EQ(bundle.size(), 1u);
    EXPECT_EQ(bundle[0].address, "/ram/skeleton");
    std::string expected = "si";
    for (int j = 0; j < 15; ++j) expected += "sfffffff";
    EXPECT_EQ(bundle[0].types(), expected + "f");
    EXPECT_EQ(std::get<int32_t>(bundle[0].args[1]), 15);
  }
}

// σ at the source: the same context and seed, another σ, other frames.
TEST(LiveSource, SigmaChangesTheFramesOfBothFamilies) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (const char* family : {"rnn", "seq-vae"}) {
    const auto model = load(test::live_tiny_model(family, test::live_mariel()));
    LiveControls calm, wild;
    calm.sigma = 0.0f, calm.temperature = 0.0f;
    wild.sigma = 3.0f, wild.temperature = 1.0f;
    Motion a = make_live_source(model, nullptr, 0)->next_chunk(Motion(), calm, 8, false);
    Motion b = make_live_source(model, nullptr, 0)->next_chunk(Motion(), wild, 8, false);
    Motion a2 = make_live_source(model, nullptr, 0)->next_chunk(Motion(), calm, 8, false);
    ASSERT_EQ(a.positions.size(), b.positions.size()) << family;
    EXPECT_EQ(a.positions, a2.positions) << family << ": one σ and seed, one dance";
    EXPECT_NE(a.positions, b.positions) << family;
  }
}

// /choreo/joints: σ on a region. The VAE's other joints are exactly the default σ's phrase (the
// same noise, scaled for the region alone).
TEST(LiveSource, SigmaOnARegionMovesOnlyThatRegion) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::vector<int> arms = {3, 5, 9, 11}, legs = {6, 7, 12, 13};  // the paper's 15 points
  const auto spread = [](const Motion& a, const Motion& b, const std::vector<int>& points) {
    double d = 0;
    for (int t = 0; t < a.frames; ++t)
      for (int p : points)
        for (int c = 0; c < 3; ++c) d += std::abs(a.at(t, p)[c] - b.at(t, p)[c]);
    return d / (a.frames * double(points.size()));
  };
  {
    const auto vae = load(test::live_tiny_model("seq-vae", test::live_mariel()));
    LiveControls plain, region;
    region.sigma = 4.0f;
    region.joints = "arms";
    const Motion a = make_live_source(vae, nullptr, 0)->next_chunk(Motion(), plain, 0, false);
    const Motion b = make_live_source(vae, nullptr, 0)->next_chunk(Motion(), region, 0, false);
    EXPECT_EQ(spread(a, b, legs), 0.0);
    EXPECT_GT(spread(a, b, arms), 0.0);
  }
  // The RNN's per-joint σ is tested in tests/ml (GenerateRnn.SigmaOnARegion...): through a live
  // source the dancer's body model couples the joints (a star of bones turns as one).
}

TEST(LiveStream, JointsControlTakesARegionAndIgnoresOneTheBodyLacks) {
  CHOREO_REQUIRE_SHARED_DATA();
  RunningRnnStream running;
  LiveStream& stream = running.stream;
  EXPECT_TRUE(apply_control(stream, {"/choreo/joints", {std::string("legs")}}));
  EXPECT_EQ(stream.stats().controls.joints, "legs");
  EXPECT_TRUE(apply_control(stream, {"/choreo/joints", {std::string("left-arm")}}));  // no sides here
  LiveStats s = stream.stats();
  EXPECT_EQ(s.controls.joints, "legs");
  EXPECT_NE(s.last_error.find("/choreo/joints 'left-arm': unknown body region"), std::string::npos) << s.last_error;
  EXPECT_FALSE(apply_control(stream, {"/choreo/joints", {1.0f}}));
  EXPECT_TRUE(apply_control(stream, {"/choreo/joints", {std::string("all")}}));
  EXPECT_EQ(stream.stats().controls.joints, "");
  expect_still_streaming(running.receiver, 5);
}

TEST(LiveSource, RnnContinuesThePromptAndRejectsAShortOne) {
  CHOREO_REQUIRE_SHARED_DATA();
  const auto model = load(test::live_tiny_model("rnn", test::live_mariel()));
  const Motion take = read_motion(test::live_mariel());
  auto source = make_live_source(model, &take, 100);
  const Motion chunk = source->next_chunk(Motion(), LiveControls{}, 6, false);
  EXPECT_EQ(chunk.frames, 6);
  EXPECT_EQ(chunk.points, 15);
  const Motion short_take = take.slice(0, model->lookback() - 1);
  try {
    make_live_source(model, &short_take, 0);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the prompt is too short"), std::string::npos) << e.what();
  }
}

TEST(LiveSource, VaePhrasesAreContinuedFromWhereTheStreamStands) {
  CHOREO_REQUIRE_SHARED_DATA();
  const auto model = load(test::live_tiny_model("seq-vae", test::live_mariel()));
  auto source = make_live_source(model, nullptr, 0);
  const Motion first = source->next_chunk(Motion(), LiveControls{}, 0, false);
  EXPECT_EQ(first.frames, model->seq_len() - model->seq_len() / 4);
  // Far away in the room: the next phrase must start near there, not at the origin.
  Motion far = first.slice(first.frames - 1, first.frames);
  for (int j = 0; j < far.points; ++j) far.at(0, j)[0] += 50.0f;
  const Motion next = source->next_chunk(far, LiveControls{}, 0, /*cut=*/true);
  double mean_x = 0;
  for (int j = 0; j < next.points; ++j) mean_x += next.at(0, j)[0] / next.points;
  double far_x = 0;
  for (int j = 0; j < far.points; ++j) far_x += far.at(0, j)[0] / far.points;
  EXPECT_NEAR(mean_x, far_x, 5.0);
}

// A control message through the control port reaches the stream, which goes on sending.
TEST(LiveStream, ControlMessagesActAndBadOnesAreIgnored) {
  CHOREO_REQUIRE_SHARED_DATA();
  RunningRnnStream running;
  LiveStream& stream = running.stream;
  LiveControlServer control(parse_osc_endpoint("127.0.0.1:0", "--osc-in", "", true), "--osc-in",
                            stream);

  OscSender to_control(parse_osc_endpoint("127.0.0.1:" + std::to_string(control.port()), "test"));
  std::string error;
  const std::vector<std::vector<uint8_t>> bad = {
      encode_message({"/choreo/nonsense", {1.0f}}),                  // unknown address
      encode_message({"/choreo/sigma", {std::string("loud")}}),      // wrong type
      encode_message({"/choreo/sigma", {}}),                         // missing argument
      encode_message({"/choreo/sigma", {-1.0f}}),                    // out of range
      encode_message({"/choreo/seed", {-3}}),                        // negative seed
      {'g', 'a', 'r', 'b', 'a', 'g', 'e', 0},                        // not OSC at all
  };
  for (const auto& packet : bad) ASSERT_TRUE(to_control.send(packet, error)) << error;
  ASSERT_TRUE(to_control.send(encode_message({"/choreo/sigma", {2.5f}}), error)) << error;
  ASSERT_TRUE(to_control.send(encode_message({"/choreo/temperature", {int32_t(1)}}), error)) << error;
  ASSERT_TRUE(to_control.send(encode_message({"/choreo/seed", {int32_t(42)}}), error)) << error;

  // UDP on loopback keeps order: once the seed is set, all the messages before it were handled.
  wait_until([&] { return stream.stats().controls.seed == 42; });
  const LiveStats s = stream.stats();
  EXPECT_EQ(s.controls.seed, 42u);
  ASSERT_TRUE(s.controls.sigma.has_value());
  EXPECT_FLOAT_EQ(*s.controls.sigma, 2.5f);
  EXPECT_FLOAT_EQ(*s.controls.temperature, 1.0f);
  EXPECT_EQ(s.ignored_controls, int64_t(bad.size()));
  EXPECT_NE(s.last_error.find("not an OSC packet"), std::string::npos) << s.last_error;

  expect_still_streaming(running.receiver, 10);  // after all that
}

TEST(LiveStream, PauseHoldsThePoseAndKeepsSending) {
  CHOREO_REQUIRE_SHARED_DATA();
  RunningRnnStream running;
  test::OscCollector& receiver = running.receiver;
  running.stream.set_paused(true);
  // The pause takes effect at the next frame: a few bundles later every bundle is the same.
  const size_t at_pause = receiver.wait_for(receiver.count() + 3).size();
  const auto got = receiver.wait_for(at_pause + 5);
  ASSERT_GE(got.size(), at_pause + 5);
  for (size_t i = at_pause + 1; i < got.size(); ++i) EXPECT_EQ(got[i][0].args, got[at_pause][0].args);
}

TEST(LiveStream, AModelThatDoesNotLoadLeavesTheOldOnePlaying) {
  CHOREO_REQUIRE_SHARED_DATA();
  RunningRnnStream running;
  LiveStream& stream = running.stream;
  stream.set_model("/nonexistent/model.choreo");
  wait_until([&] { return !stream.stats().last_error.empty(); });
  EXPECT_NE(stream.stats().last_error.find("/choreo/model '/nonexistent/model.choreo'"),
            std::string::npos) << stream.stats().last_error;
  expect_still_streaming(running.receiver, 5);
  // A model of the other family takes over and keeps the stream going.
  stream.set_model(test::live_tiny_model("seq-vae", test::live_mariel()));
  wait_until([&] { return stream.stats().model == "seq-vae"; });
  EXPECT_EQ(stream.stats().model, "seq-vae");
  expect_still_streaming(running.receiver, 5);
}

TEST(OscEndpoint, BadAddressesAreClearErrorsNamingTheFlag) {
  for (const std::string bad : {"nocolon", "127.0.0.1:", ":9000", "127.0.0.1:0", "127.0.0.1:70000",
                                "127.0.0.1:90x"}) {
    try {
      parse_osc_endpoint(bad, "--osc-out");
      ADD_FAILURE() << bad << ": expected an error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--osc-out '" + bad + "'", 0), 0u) << e.what();
    }
  }
  EXPECT_EQ(parse_osc_endpoint("9000", "--osc-in", "127.0.0.1").host, "127.0.0.1");
  EXPECT_EQ(parse_osc_endpoint("[::1]:9000", "--osc-out").port, 9000);
}

}  // namespace
}  // namespace choreo
