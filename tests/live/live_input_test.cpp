// A performer's pose stream: the input layouts decode what the output layouts encode, bad poses
// are reported and skipped, and /choreo/respond makes the stream continue from the poses a
// sender in the test sent on loopback.
#include "live/live_input.h"

#include <gtest/gtest.h>

#include <cmath>

#include "live/live_control.h"
#include "live/live_stream.h"
#include "live/osc_wire.h"
#include "live_test_support.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {
namespace {

std::shared_ptr<const Model> load(const std::string& path) {
  return std::make_shared<const Model>(Model::load(path, "cpu"));
}

// Polls (for at most 6 s, a guard against a hang) until `done()`; returns its last answer.
template <class Done>
bool wait_until(Done done) {
  for (int i = 0; i < 600 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

// What a sender in `layout` sends for frame `t` of `take`, decoded again into the take's room.
std::vector<float> round_trip(OscLayout layout, const Motion& take, int t) {
  const ReceiverConvention c = default_convention(layout);
  const LiveBody body = live_body(take);
  const auto packet = layout_messages(layout, body, make_live_frame(take, t, c), 0.5);
  LiveFrame got;
  std::string error;
  EXPECT_TRUE(decode_layout_frame(layout, body, packet, got, error)) << error;
  std::vector<float> room(size_t(take.points) * 3);
  room_positions(got, c, take, room.data());
  return room;
}

void expect_near(const std::vector<float>& got, const float* want, double tolerance) {
  for (size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], want[i], tolerance) << "value " << i;
}

TEST(LiveInputLayouts, DecodeWhatTheOutputLayoutsEncode) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion markers = read_motion(test::live_mariel());  // no skeleton, Z up
  const Motion skeleton = read_motion(test::live_bvh());    // parents and rotations, cm
  for (OscLayout layout : {OscLayout::AiToolbox, OscLayout::Vmc}) {
    expect_near(round_trip(layout, markers, 40), markers.at(40, 0), 1e-5);
    // VMC's bones are local: the decode composes them through the parents again.
    expect_near(round_trip(layout, skeleton, 12), skeleton.at(12, 0), 1e-2);  // cm, float32
  }
}

TEST(LiveInputLayouts, ShortAndWrongPosesAreErrorsOthersAreNotPoses) {
  LiveBody body;
  body.names = {"a", "b"};
  LiveFrame f;
  std::string error;
  EXPECT_FALSE(decode_layout_frame(OscLayout::AiToolbox, body,
                                   {{"/mocap/0/joint/pos_world", {1.0f, 2.0f, 3.0f}}}, f, error));
  EXPECT_EQ(error, "/mocap/0/joint/pos_world (3 arguments, types fff): expected 6 floats, x y z of "
                   "the model's 2 joints");
  EXPECT_FALSE(decode_layout_frame(OscLayout::AiToolbox, body,
                                   {{"/mocap/0/joint/rot_world", {1.0f}}}, f, error));
  EXPECT_EQ(error, "");  // rotations alone: no pose, nothing wrong
  const OscMessage a{"/VMC/Ext/Bone/Pos", {std::string("a"), 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 1.f}};
  EXPECT_FALSE(decode_layout_frame(OscLayout::Vmc, body, {a}, f, error));
  EXPECT_EQ(error, "/VMC/Ext/Bone/Pos: 1 of the model's 2 joints missing ('b')");
  EXPECT_FALSE(decode_layout_frame(OscLayout::Vmc, body,
                                   {{"/VMC/Ext/Bone/Pos", {std::string("a"), 1.0f}}}, f, error));
  EXPECT_EQ(error, "/VMC/Ext/Bone/Pos (types sf): expected s name, f px py pz, f qx qy qz qw");
  EXPECT_FALSE(decode_layout_frame(OscLayout::Vmc, body, {{"/VMC/Ext/OK", {int32_t(1)}}}, f, error));
  EXPECT_EQ(error, "");
  try {
    parse_input_layout("ram");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "input layout 'ram': expected aitoolbox or vmc (ram is not read as input)");
  }
}

// Sends frame `t` of `take` (moved `dx` metres along x) to `port` as an aitoolbox sender would.
void send_pose(OscSender& to, const Motion& take, int t, float dx) {
  Motion one = take.slice(t, t + 1);
  for (int j = 0; j < one.points; ++j) one.at(0, j)[0] += dx;
  const ReceiverConvention c = default_convention(OscLayout::AiToolbox);
  std::string error;
  ASSERT_TRUE(to.send(encode_bundle(layout_messages(OscLayout::AiToolbox, live_body(one),
                                                    make_live_frame(one, 0, c), 0)),
                      error))
      << error;
}

TEST(LiveInput, RespondContinuesFromThePosesReceived) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string path = test::live_tiny_model("rnn", test::live_mariel());
  auto model = load(path);
  const Motion dancer = read_motion(test::live_mariel());
  std::vector<std::string> logged;
  std::mutex log_mutex;
  auto input = std::make_shared<LiveInput>(
      parse_osc_endpoint("127.0.0.1:0", "--input-osc", "", true), "--input-osc",
      OscLayout::AiToolbox, default_convention(OscLayout::AiToolbox), model->like(),
      [&](const std::string& line) {
        std::lock_guard<std::mutex> lock(log_mutex);
        logged.push_back(line);
      });
  test::OscCollector receiver;
  LiveStreamOptions o;
  o.fps = 60;
  o.input = input;
  LiveStream stream(model, std::nullopt, 0, parse_osc_endpoint(receiver.address(), "--osc-out"), o);
  stream.start();
  ASSERT_GE(receiver.wait_for(3).size(), 3u);

  // A dancer 5 m along x from where the model dances; one short pose among the good ones.
  OscSender to_input(parse_osc_endpoint("127.0.0.1:" + std::to_string(input->port()), "test"));
  const float dx = 5.0f;
  for (int t = 0; t < 12; ++t) send_pose(to_input, dancer, 100 + t, dx);
  std::string error;
  ASSERT_TRUE(to_input.send(encode_bundle({{"/mocap/0/joint/pos_world", {1.0f, 2.0f}}}), error));
  ASSERT_TRUE(wait_until([&] { return input->stats().ignored == 1 && input->stats().frames == 12; }));
  EXPECT_NE(input->stats().last_error.find("expected 45 floats"), std::string::npos)
      << input->stats().last_error;
  {
    std::lock_guard<std::mutex> lock(log_mutex);
    ASSERT_EQ(logged.size(), 1u);
    EXPECT_NE(logged[0].find("input: /mocap/0/joint/pos_world"), std::string::npos) << logged[0];
  }
  const Motion latest = input->latest(10, model->like().fps);
  ASSERT_GE(latest.frames, 1);
  EXPECT_NEAR(latest.at(latest.frames - 1, 0)[0], dancer.at(111, 0)[0] + dx, 1e-5);

  // Before: the model dances near its own seed; after respond, near the dancer (5 m away).
  const float far_x = dancer.at(111, 0)[0] + dx;
  const auto x_of = [](const std::vector<OscMessage>& bundle) {
    // Joint 0's x: AI-Toolbox's centimetres (its default), Y up: x unchanged.
    return std::get<float>(bundle[0].args[0]) / 100.0f;
  };
  const auto before = receiver.wait_for(receiver.count() + 1);
  EXPECT_GT(std::abs(x_of(before.back()) - far_x), 2.0f);
  LiveControlServer control(parse_osc_endpoint("127.0.0.1:0", "--osc-in", "", true), "--osc-in",
                            stream);
  OscSender to_control(parse_osc_endpoint("127.0.0.1:" + std::to_string(control.port()), "test"));
  ASSERT_TRUE(to_control.send(encode_message({"/choreo/respond", {}}), error)) << error;
  ASSERT_TRUE(wait_until([&] { return stream.stats().responses == 1; }));
  const size_t at = receiver.count();
  const auto after = receiver.wait_for(at + 10);
  ASSERT_GE(after.size(), at + 10);
  // A bundle or two may have been under way; the rest continue the dancer.
  EXPECT_LT(std::abs(x_of(after.back()) - far_x), 1.5f);
  stream.stop();
}

TEST(LiveInput, RespondWithoutAnInputIsAnIgnoredControl) {
  CHOREO_REQUIRE_SHARED_DATA();
  test::OscCollector receiver;
  LiveStreamOptions o;
  o.fps = 60;
  LiveStream stream(load(test::live_tiny_model("rnn", test::live_mariel())), std::nullopt, 0,
                    parse_osc_endpoint(receiver.address(), "--osc-out"), o);
  EXPECT_TRUE(apply_control(stream, {"/choreo/respond", {int32_t(0)}}));  // a button's release
  stream.respond();
  const LiveStats s = stream.stats();
  EXPECT_EQ(s.ignored_controls, 1);
  EXPECT_EQ(s.last_error,
            "/choreo/respond: no performer's stream to respond to (--input-osc), ignored");
}

TEST(LiveInputCli, BadInputFlagsAreClearErrorsBeforeAnythingLoads) {
  auto r = test::run_choreo(
      "live --model /nonexistent.choreo --osc-out 127.0.0.1:9000 --input-osc 9100 --input-layout ram");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--input-layout 'ram': expected aitoolbox or vmc"), std::string::npos)
      << r.output;
  r = test::run_choreo("live --model /nonexistent.choreo --osc-out 127.0.0.1:9000 --partner");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--partner needs --input-osc PORT"), std::string::npos) << r.output;
  r = test::run_choreo("live --model /nonexistent.choreo --osc-out 127.0.0.1:9000 --input-osc 70000");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--input-osc '70000'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace choreo
