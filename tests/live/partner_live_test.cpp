// `choreo live --partner` with a duet partner model (live/partner_live.h): a sender in the test
// streams a synthetic lead's poses on loopback, and the partner comes back one bundle per tick,
// standing where the model learned she stands.
#include "live/partner_live.h"

#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "duet/duet_measures.h"
#include "live/osc_wire.h"
#include "live_test_support.h"
#include "motion/io.h"
#include "train/train_partner.h"

namespace choreo {
namespace {

std::string tiny_partner() {
  static std::string path;
  if (!path.empty()) return path;
  const std::string dir = test::scratch_dir("live-partner");
  std::filesystem::create_directories(dir + "/couples");
  for (int k = 0; k < 2; ++k) {
    const test::SyntheticCouple c = test::synthetic_couple(300, 30, 1.0f, 0.9f * k);
    write_motion(fmt::format("{}/couples/c{}.json", dir, k), join_duet(c.lead, c.follow, "l", "f"));
  }
  PartnerTrainOptions o;
  o.hidden = 32, o.layers = 1, o.batch = 8, o.window_seconds = 2, o.steps = 300, o.lr = 1e-2f, o.threads = 1;
  train_partner({dir + "/couples"}, dir + "/partner.choreo", o);
  return path = dir + "/partner.choreo";
}

TEST(PartnerLive, AnswersAPerformerFrameByFrameWhereSheStands) {
  const PartnerModel model = PartnerModel::load(tiny_partner());
  test::OscCollector out;
  auto input = std::make_shared<LiveInput>(parse_osc_endpoint("127.0.0.1:0", "--input-osc", "127.0.0.1", true),
                                           "--input-osc", OscLayout::AiToolbox,
                                           default_convention(OscLayout::AiToolbox), model.meta().lead_shape);
  PartnerLiveOptions o;
  o.fps = 60;
  PartnerLive live(model, input, parse_osc_endpoint(out.address(), "--osc-out"), o);
  live.start();
  // Nothing is sent before the performer's first pose.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(out.count(), 0u);
  // The performer: a lead the model never saw, sent as choreo's own aitoolbox layout sends.
  const test::SyntheticCouple held = test::synthetic_couple(120, 30, 1.0f, 2.2f);
  OscSender performer(parse_osc_endpoint("127.0.0.1:" + std::to_string(input->port()), "test"));
  const ReceiverConvention c = default_convention(OscLayout::AiToolbox);
  const LiveBody body = live_body(held.lead);
  for (int f = 0; f < held.lead.frames; ++f) {
    std::string error;
    performer.send(encode_bundle(layout_messages(OscLayout::AiToolbox, body, make_live_frame(held.lead, f, c), f / 30.0)),
                   error);
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
  }
  const auto packets = out.wait_for(30);
  live.stop();
  const PartnerLiveStats s = live.stats();
  ASSERT_GE(packets.size(), 30u);
  EXPECT_GT(s.partner_frames, 30);
  EXPECT_GT(s.waiting, 0);
  EXPECT_GT(s.max_step_ms, 0.0);
  // The last bundle: her hips about 1 m from where his were when it was made.
  LiveFrame got;
  std::string error;
  ASSERT_TRUE(decode_layout_frame(OscLayout::AiToolbox, live_body(model.meta().follow_shape), packets.back(), got,
                                  error))
      << error;
  Motion her = model.meta().follow_shape.slice(0, 0);
  her.frames = 1;
  her.positions.resize(size_t(her.points) * 3);
  room_positions(got, c, her, her.positions.data());
  const Motion him = held.lead.slice(held.lead.frames - 1, held.lead.frames);
  Motion her_at(1, her.points, him.fps);
  her_at.names = her.names;
  her_at.positions = her.positions;
  const double apart = duet_measures(duet_frames(him, her_at)).distance;
  EXPECT_NEAR(apart, 1.0, 0.35);
}

}  // namespace
}  // namespace choreo
