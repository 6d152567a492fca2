// The family descriptors (models/family.h, train/families/): every family is found by its name,
// its two halves agree, and what the trainer and evaluation ask of it is coherent for each
// preset.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "models/family.h"
#include "models/options.h"
#include "motion/error.h"
#include "train/families/family_training.h"
#include "train/thread_policy.h"
#include "train/trainer.h"

using namespace choreo;

TEST(Family, EveryFamilyIsFoundByItsNameAndItsTrainingHalfIsItsOwn) {
  std::set<std::string> names;
  for (const FamilyInfo& f : families()) {
    EXPECT_TRUE(names.insert(f.name).second) << "two families named " << f.name;
    EXPECT_EQ(parse_family(f.name), f.family);
    EXPECT_STREQ(to_string(f.family), f.name);
    EXPECT_EQ(&family_info(f.family), &f);
    EXPECT_EQ(family_training(f.family).family, f.family) << f.name;
    EXPECT_GT(std::string(f.title).size(), 0u);
    EXPECT_GT(std::string(f.summary).size(), 10u);
  }
  EXPECT_EQ(names, (std::set<std::string>{"rnn", "pose-ae", "seq-vae"}));
  EXPECT_EQ(family_names(), "rnn, pose-ae or seq-vae");
  EXPECT_EQ(find_family("duet"), nullptr);  // the partner model is not a family of the trainer
}

TEST(Family, AnUnknownNameIsRefusedListingTheFamilies) {
  try {
    parse_family("gan");
    FAIL() << "parse_family accepted 'gan'";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadArgument);
    EXPECT_NE(std::string(e.what()).find("'gan'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rnn, pose-ae or seq-vae"), std::string::npos) << e.what();
  }
}

// What each preset's descriptor hands the trainer: windows that hold what the losses read, a
// positive batch, epochs and lr, and the lr schedule a function of the step alone.
TEST(Family, EachPresetsWindowsBatchAndScheduleAreCoherent) {
  for (const FamilyInfo& f : families()) {
    for (const char* preset : {"quick", "paper"}) {
      const ModelOptions o = preset_options(f.family, preset);
      const FamilyTraining& t = family_training(f.family);
      const std::string what = std::string(f.name) + " " + preset;
      const TrainingWindows w = t.windows(o);
      EXPECT_GE(w.length, 1) << what;
      EXPECT_GE(w.stride, 1) << what;
      EXPECT_GE(w.val_length, 1) << what;
      EXPECT_GE(w.val_stride, 1) << what;
      EXPECT_GE(w.length, t.frames_per_window(o)) << what;
      EXPECT_GT(t.batch(o), 0) << what;
      EXPECT_GT(t.epochs(o), 0) << what;
      EXPECT_GT(t.step_gemm_mflop(o, 66), 0.0) << what;
      EXPECT_EQ(largest_step_gemm_mflop(o, 66), t.step_gemm_mflop(o, 66)) << what;
      const double lr = t.lr_at(o, 0, 1000);
      EXPECT_GT(lr, 0.0) << what;
      EXPECT_EQ(scheduled_lr(o, 500, 1000), t.lr_at(o, 500, 1000)) << what;
      EXPECT_LE(t.lr_at(o, 999, 1000), lr) << what;
    }
  }
  // The three families' own shapes: the RNN validates on m + n frames however it trains, the
  // VAE on whole phrases without overlap, the pose autoencoder on single poses.
  const ModelOptions rnn = preset_options(Family::Rnn, "quick");
  EXPECT_EQ(family_training(Family::Rnn).windows(rnn).val_length, rnn.rnn.lookback + rnn.rnn.predict);
  const ModelOptions vae = preset_options(Family::SeqVae, "quick");
  const TrainingWindows vw = family_training(Family::SeqVae).windows(vae);
  EXPECT_EQ(vw.val_length, vae.seq_vae.seq_len);
  EXPECT_EQ(vw.val_stride, vae.seq_vae.seq_len);
  EXPECT_EQ(family_training(Family::PoseAe).windows(preset_options(Family::PoseAe, "quick")).length, 1);
  // Only the RNN feeds itself (placement, σ fit); only the VAE keeps latent statistics.
  EXPECT_TRUE(family_training(Family::Rnn).feeds_itself);
  EXPECT_FALSE(family_training(Family::SeqVae).feeds_itself);
  EXPECT_NE(family_training(Family::SeqVae).latent_stats, nullptr);
  EXPECT_EQ(family_training(Family::Rnn).latent_stats, nullptr);
}
