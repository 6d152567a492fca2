// The duet partner (train/train_partner.h, models/partner_model.h): a tiny model trained a few
// dozen steps on synthetic couples that keep a fixed distance, against one that took a single
// step.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "duet/duet_measures.h"
#include "duet/duet_take.h"
#include "models/model.h"
#include "models/partner_model.h"
#include "motion/error.h"
#include "motion/io.h"
#include "preprocess/coordinates.h"
#include "preprocess/resample.h"
#include "test_support.h"
#include "train/train_partner.h"

namespace choreo {
namespace {

using test::error_of;

constexpr float kDistance = 1.0f;
constexpr float kSwing = 0.3f;  // her distance follows his pace (test_support.h)

PartnerTrainOptions tiny(int steps) {
  PartnerTrainOptions o;
  o.hidden = 32;
  o.layers = 1;
  o.batch = 8;
  o.window_seconds = 2.0f;
  o.steps = steps;
  o.lr = 1e-2f;
  o.seed = 1;
  o.threads = 1;
  return o;
}

class PartnerModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratch_dir("partner_model");
    std::filesystem::create_directories(dir_ + "/couples");
    for (int k = 0; k < 3; ++k) {
      const test::SyntheticCouple c = test::synthetic_couple(300, 30, kDistance, 0.7f * k, kSwing);
      write_motion(fmt::format("{}/couples/c{}.json", dir_, k), join_duet(c.lead, c.follow, "lead", "follow"));
    }
    trained_ = train_partner({dir_ + "/couples"}, dir_ + "/trained.choreo", tiny(300));
    train_partner({dir_ + "/couples"}, dir_ + "/untrained.choreo", tiny(1));
  }
  static std::string dir_;
  static PartnerTrainResult trained_;
};
std::string PartnerModelTest::dir_;
PartnerTrainResult PartnerModelTest::trained_;

TEST_F(PartnerModelTest, LearnsWhereSheStands) {
  EXPECT_EQ(trained_.couples, 3);
  EXPECT_LT(trained_.final_loss, 0.5 * trained_.first_loss);
  // A lead the model never saw (another phase of the circle). An untrained model stands her at
  // the training couples' mean place; the trained one follows her distance as his pace changes.
  const test::SyntheticCouple held = test::synthetic_couple(240, 30, kDistance, 2.9f, kSwing);
  const PartnerModel trained = PartnerModel::load(dir_ + "/trained.choreo");
  const PartnerModel untrained = PartnerModel::load(dir_ + "/untrained.choreo");
  const DuetFrames real = duet_frames(held.lead, held.follow);
  const Motion her = trained.partner(held.lead, DuetRole::Lead);
  const double e_trained = placement_error(duet_frames(held.lead, her), real).position;
  const double e_untrained =
      placement_error(duet_frames(held.lead, untrained.partner(held.lead, DuetRole::Lead)), real).position;
  EXPECT_LT(e_trained, 0.5 * e_untrained) << "trained " << e_trained << ", untrained " << e_untrained;
  EXPECT_NEAR(duet_measures(duet_frames(held.lead, her)).distance, duet_measures(real).distance, 0.1);
  // ... and she faces him.
  EXPECT_GT(duet_measures(duet_frames(held.lead, her)).facing_deg, 150.0);
}

TEST_F(PartnerModelTest, MakesEitherRoleAsLongAsTheGivenTakeAtItsRate) {
  const PartnerModel m = PartnerModel::load(dir_ + "/trained.choreo");
  const test::SyntheticCouple held = test::synthetic_couple(200, 60, kDistance, 1.3f);
  const Motion her = m.partner(held.lead, DuetRole::Lead);
  EXPECT_EQ(her.frames, 200);
  EXPECT_EQ(her.fps, 60.0f);
  EXPECT_EQ(her.names, m.meta().follow_shape.names);
  ASSERT_TRUE(her.skeleton);
  const Motion him = m.partner(held.follow, DuetRole::Follow);
  EXPECT_EQ(him.frames, 200);
  EXPECT_EQ(him.names, m.meta().lead_shape.names);
  // Her bones as the follower's: every stored bone at its fitted length in every frame (within
  // the resampling to 60 fps, which blends two frames on the body).
  const BodyModel& body = m.meta().follow_body;
  ASSERT_FALSE(body.empty());
  double worst = 0;
  for (int f = 0; f < her.frames; ++f)
    for (const BodyBone& bone : body.bones) {
      const float* a = her.at(f, bone.parent);
      const float* b = her.at(f, bone.child);
      const double length = std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
      worst = std::max(worst, std::abs(length / bone.length - 1));
    }
  EXPECT_LT(worst, 0.01);
}

TEST_F(PartnerModelTest, ATakeOnAnotherUpAxisAndUnitIsReadInTheModelsRoomAndAnsweredInItsOwn) {
  const PartnerModel m = PartnerModel::load(dir_ + "/trained.choreo");
  const Motion lead = test::synthetic_couple(90, 30, kDistance, 0.8f).lead;
  Motion other = lead;  // the same lead, Z up and in centimetres (Blender's axes, another unit)
  convert_up_axis(other, UpAxis::Z);
  convert_unit(other, Unit::Centimetre);
  Motion her = m.partner(other, DuetRole::Lead);
  EXPECT_EQ(her.up, UpAxis::Z);
  EXPECT_EQ(her.unit, Unit::Centimetre);
  convert_unit(her, Unit::Metre);
  convert_up_axis(her, UpAxis::Y);
  const Motion same = m.partner(lead, DuetRole::Lead);
  double worst = 0;
  for (size_t i = 0; i < her.positions.size(); ++i)
    worst = std::max(worst, double(std::abs(her.positions[i] - same.positions[i])));
  EXPECT_LT(worst, 1e-4);
}

TEST_F(PartnerModelTest, AStreamMakesTheSameFramesAsTheWholeTake) {
  const PartnerModel m = PartnerModel::load(dir_ + "/trained.choreo");
  const test::SyntheticCouple held = test::synthetic_couple(60, 30, kDistance, 0.4f);
  const Motion whole = m.partner(held.lead, DuetRole::Lead);
  PartnerStream live = m.stream(DuetRole::Lead);
  double worst = 0;
  for (int f = 0; f < held.lead.frames; ++f) {
    const std::vector<float> frame = live.push(held.lead.at(f, 0));
    for (size_t i = 0; i < frame.size(); ++i) worst = std::max(worst, double(std::abs(frame[i] - whole.at(f, 0)[i])));
  }
  EXPECT_LT(worst, 1e-3);
}

TEST_F(PartnerModelTest, RefusesWhatItCannotUseNamingIt) {
  const PartnerModel m = PartnerModel::load(dir_ + "/trained.choreo");
  const Motion other = test::swinging_phrase(50, 5, 30);
  EXPECT_EQ(error_of([&] { m.partner(other, DuetRole::Lead, "solo.json"); }),
            "solo.json has 5 points, the model's lead has 9");
  const std::string solo = dir_ + "/solo.json";
  write_motion(solo, test::synthetic_couple(100, 30, 1.0f).lead);
  EXPECT_EQ(error_of([&] { train_partner({solo}, dir_ + "/never.choreo", tiny(2)); }),
            solo + ": a solo take: choreo train duet needs duet takes, each point named lead:… or "
                   "follow:… (choreo duet join LEAD FOLLOW OUT makes one)");
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/never.choreo"));
  // A partner model is not a solo model, and says what to do with it.
  EXPECT_NE(error_of([&] { Model::load(dir_ + "/trained.choreo"); }).find("choreo generate --model M --partner TAKE"),
            std::string::npos);
  EXPECT_TRUE(is_partner_model_file(dir_ + "/trained.choreo"));
}

}  // namespace
}  // namespace choreo
