// The settings table (models/options.cpp): every key is declared once and the same table
// answers --config files, `choreo train` flags, validation and --help.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "models/options.h"
#include "models/setting_switches.h"
#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

using test::error_of;

TEST(Settings, EveryKeyAppliesToItsFamiliesAndOnlyThose) {
  std::set<std::string> seen;
  for (const SettingInfo& s : setting_keys()) {
    EXPECT_TRUE(seen.insert(s.key).second) << "twice in setting_keys(): " << s.key;
    EXPECT_FALSE(s.help.empty()) << s.key;
    for (Family f : {Family::Rnn, Family::PoseAe, Family::SeqVae}) {
      ModelOptions o = preset_options(f, "quick");
      if (std::count(s.families.begin(), s.families.end(), f) == 0) {
        EXPECT_EQ(error_of([&] {
                    apply_settings(o, {{s.key, 1}}, "c.json");
                  }),
                  "c.json: key '" + s.key + "' does not apply to a " + to_string(f) + " model");
      } else if (s.type == SettingType::Bool) {
        apply_settings(o, {{s.key, true}}, "c.json");
        EXPECT_NO_THROW(validate(o)) << s.key;
      }
    }
  }
  for (const char* key : {"lookback", "latent", "seq-len", "free-bits", "arch", "epochs", "seed",
                          "weight-decay", "dropout", "input-noise-mm", "time-reverse",
                          "lr-end"})
    EXPECT_TRUE(seen.count(key)) << key;
}

TEST(Settings, ErrorsNameTheKeyNotAFlag) {
  ModelOptions rnn = preset_options(Family::Rnn, "paper");
  apply_settings(rnn, {{"lookback", 200}}, "c.json");
  EXPECT_EQ(error_of([&] { validate(rnn); }), "lookback 200 is out of range: expected 1 to 128");
  ModelOptions ae = preset_options(Family::PoseAe, "paper");
  apply_settings(ae, {{"hidden", 0}}, "c.json");  // the pose AE's own range starts at 1
  EXPECT_EQ(error_of([&] { validate(ae); }), "hidden 0 is out of range: expected 1 to 4096");
  ModelOptions vae = preset_options(Family::SeqVae, "paper");
  apply_settings(vae, {{"vae-loss", "l1"}}, "c.json");
  EXPECT_EQ(error_of([&] { validate(vae); }), "vae-loss 'l1': expected elbo or mse");
  EXPECT_EQ(error_of([&] {
              apply_settings(vae, {{"latnet", 8}}, "c.json");
            }),
            "c.json: unknown setting 'latnet'");
  EXPECT_EQ(error_of([&] {
              apply_settings(vae, {{"latent", "big"}}, "c.json");
            }),
            "c.json: key 'latent': expected an integer, got \"big\"");
  // An explicit epoch count replaces the quick preset's length in steps.
  ModelOptions quick = preset_options(Family::Rnn, "quick");
  ASSERT_GT(quick.common.steps, 0);
  apply_settings(quick, {{"epochs", 3}}, "c.json");
  EXPECT_EQ(quick.common.steps, 0);
  EXPECT_EQ(quick.common.epochs, 3);
}

TEST(Settings, TheVaeRegularisersRoundTripAndFilesWithoutThemReadThemAsOff) {
  ModelOptions vae = preset_options(Family::SeqVae, "paper");
  EXPECT_EQ(vae.seq_vae.weight_decay, 0.0);
  EXPECT_EQ(vae.seq_vae.dropout, 0.0);
  EXPECT_EQ(vae.seq_vae.input_noise_mm, 0.0);
  EXPECT_EQ(vae.seq_vae.time_reverse, 0.0);
  EXPECT_EQ(vae.seq_vae.lr_end, 1.0);
  apply_settings(vae, nlohmann::json::parse(R"({"weight-decay": 0.1, "dropout": 0.2,
                   "input-noise-mm": 5, "time-reverse": 0.5,
                   "lr-end": 0.1})"), "c.json");
  nlohmann::json j = to_json(vae);
  const ModelOptions back = model_options_from_json(j);
  EXPECT_EQ(back.seq_vae.weight_decay, 0.1);
  EXPECT_EQ(back.seq_vae.dropout, 0.2);
  EXPECT_EQ(back.seq_vae.input_noise_mm, 5.0);
  EXPECT_EQ(back.seq_vae.time_reverse, 0.5);
  EXPECT_EQ(back.seq_vae.lr_end, 0.1);
  for (const char* key : {"weight_decay", "dropout", "input_noise_mm", "time_reverse", "lr_end"})
    j["seq_vae"].erase(key);
  j.erase("schema");  // files before these keys came before the schema
  const ModelOptions old = model_options_from_json(j);  // a file written before these existed
  EXPECT_EQ(old.seq_vae.weight_decay, 0.0);
  EXPECT_EQ(old.seq_vae.dropout, 0.0);
  EXPECT_EQ(old.seq_vae.input_noise_mm, 0.0);
  EXPECT_EQ(old.seq_vae.time_reverse, 0.0);
  EXPECT_EQ(old.seq_vae.lr_end, 1.0);
  apply_settings(vae, {{"dropout", 0.95}}, "c.json");
  EXPECT_EQ(error_of([&] { validate(vae); }), "dropout 0.95 is out of range: expected 0 to 0.9");
}

TEST(Settings, TrainHelpListsEveryValueKeyWithItsHelp) {
  const auto r = test::run_choreo("train --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const SettingInfo& s : setting_keys()) {
    if (s.type == SettingType::Bool) continue;  // spelled as switches (--no-rotate, --residual)
    EXPECT_NE(r.output.find("--" + s.key), std::string::npos) << s.key;
    EXPECT_NE(r.output.find(s.help.substr(0, 20)), std::string::npos) << s.key;
  }
}

TEST(Settings, TheQuickPresetIsAConfigFile) {
  // What a user's --config would say, applied to the structs' defaults.
  ModelOptions vae;
  vae.family = Family::SeqVae;
  vae.preset = "quick";
  apply_settings(vae, nlohmann::json::parse(R"({"layers": 2, "hidden": 256, "seq-len": 32,
                   "dense": 128, "latent": 64, "stride": 8, "epochs": 20, "steps": 12000,
                   "arch": "conv-grid", "mirror": true, "free-bits": 0.2, "remove-orientation": true,
                   "rotate": false, "time-warp": 1.5, "lr": 5e-4,
                   "refine-steps": 50})"),
                 "quick.json");
  EXPECT_EQ(to_json(preset_options(Family::SeqVae, "quick")), to_json(vae));
  const ModelOptions rnn = preset_options(Family::Rnn, "quick");
  EXPECT_EQ(rnn.rnn.layers, 2);
  EXPECT_EQ(rnn.rnn.hidden, 128);
  EXPECT_EQ(rnn.rnn.lr, 1e-3);
  EXPECT_EQ(rnn.rnn.mode, RnnMode::TeacherForced);
  EXPECT_EQ(rnn.common.steps, 1200);  // the steps come after the epochs, which reset them
  EXPECT_EQ(rnn.common.epochs, 20);
  const ModelOptions ae = preset_options(Family::PoseAe, "quick");
  EXPECT_EQ(ae.pose_ae.lr, 1e-3);
  EXPECT_EQ(ae.pose_ae.hidden, 128);
  EXPECT_EQ(ae.pose_ae.latent, 32);
  EXPECT_EQ(ae.common.steps, 20000);
  EXPECT_FALSE(preset_options(Family::SeqVae, "paper").seq_vae.time_input);
  EXPECT_EQ(error_of([] { preset_options(Family::Rnn, "fast"); }),
            "unknown preset 'fast': expected paper or quick");
}

TEST(Settings, EveryBooleanKeyIsASwitchOfTrainAndHelpListsIt) {
  // The flags `choreo train` has always had, and the key and value each sets.
  std::set<std::tuple<std::string, std::string, bool>> expected = {
      {"per-dim-sigma", "per-dim-sigma", true},
      {"residual", "residual", true},
      {"travel", "travel", true},
      {"no-augment", "augment", false},
      {"no-rotate", "rotate", false},
      {"no-time-input", "time-input", false},
      {"remove-orientation", "remove-orientation", true},
      {"keep-orientation", "remove-orientation", false},
      {"mirror", "mirror", true},
      {"no-mirror", "mirror", false},
      {"no-bf16", "bf16", false},
      {"travel-velocity", "travel-velocity", true},
      {"no-travel-velocity", "travel-velocity", false}};
  std::set<std::tuple<std::string, std::string, bool>> actual;
  std::set<std::string> switched;
  for (const SettingSwitch& s : setting_switches()) {
    actual.insert({s.flag, s.key, s.value});
    switched.insert(s.key);
    auto info = std::find_if(setting_keys().begin(), setting_keys().end(),
                             [&](const SettingInfo& i) { return i.key == s.key; });
    ASSERT_NE(info, setting_keys().end()) << s.flag;
    EXPECT_EQ(info->type, SettingType::Bool) << s.flag;
    EXPECT_FALSE(s.help.empty()) << s.flag;
  }
  EXPECT_EQ(actual, expected);
  for (const SettingInfo& s : setting_keys()) {
    if (s.type == SettingType::Bool) EXPECT_TRUE(switched.count(s.key)) << "no switch: " << s.key;
  }

  const auto r = test::run_choreo("train --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const SettingSwitch& s : setting_switches()) {
    EXPECT_NE(r.output.find("--" + s.flag + " "), std::string::npos) << s.flag;
    EXPECT_NE(r.output.find(s.help.substr(0, 20)), std::string::npos) << s.flag;
  }
}

}  // namespace
}  // namespace choreo
