// The options a model file stores (models/options.h, to_json / model_options_from_json): every
// row of the settings table is written and read back, files of older schemas read as they
// always have, and a file of a newer schema is refused by name.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "models/model_file.h"
#include "models/options.h"
#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

using test::error_of;

// Two valid values of a setting, at least one of them not its default: its choices, or two
// points inside its range.
std::vector<nlohmann::json> values_of(const SettingInfo& s) {
  const double lo = std::isfinite(s.min) ? s.min : 0.0;
  switch (s.type) {
    case SettingType::Bool: return {true, false};
    case SettingType::Text: {
      std::vector<nlohmann::json> out;
      std::istringstream choices(s.choices);
      for (std::string c; choices >> c;) out.push_back(c);
      if (out.empty()) out = {"some text", "other text"};
      return out;
    }
    case SettingType::Int: return {(long long)(lo) + 1, (long long)(lo) + 2};
    case SettingType::Real: {
      const double span = std::isfinite(s.max) ? s.max - lo : 1.0;
      return {lo + 0.25 * span, lo + 0.75 * span};
    }
  }
  return {};
}

TEST(ModelOptionsFile, EveryKeyOfTheTableRoundTrips) {
  for (const SettingInfo& s : setting_keys()) {
    for (Family f : s.families) {
      const ModelOptions paper = preset_options(f, "paper");
      bool moved = false;
      for (const nlohmann::json& v : values_of(s)) {
        ModelOptions o = paper;
        apply_settings(o, {{s.key, v}}, "test");
        EXPECT_NO_THROW(validate(o)) << s.key << " " << v;
        moved = moved || !(o == paper);
        const nlohmann::json stored = to_json(o);
        EXPECT_EQ(stored["schema"], kOptionsSchema);
        EXPECT_TRUE(model_options_from_json(stored) == o)
            << s.key << " = " << v << " for " << to_string(f) << " reads back otherwise";
      }
      EXPECT_TRUE(moved) << s.key << " for " << to_string(f) << ": no value other than the default";
    }
  }
  // What is stored without being a setting: the family, the preset, each family's own epochs
  // and the choices only the code makes.
  ModelOptions o = preset_options(Family::SeqVae, "quick");
  o.rnn.epochs = 3;
  o.pose_ae.epochs = 4;
  o.seq_vae.epochs = 5;
  o.common.center = false;
  o.common.normalize = false;
  o.common.max_val_windows = 7;
  o.common.seed = 18446744073709551615ull;  // the largest seed survives its trip through JSON
  EXPECT_TRUE(model_options_from_json(to_json(o)) == o);
}

// The options of a model file written before any key of kAddedKeys existed, as choreo wrote
// them then: no "schema", no "preset".
const char* kSchemaOneFile = R"({"family": "rnn",
  "rnn": {"batch": 64, "chunk": 64, "epochs": 10, "hidden": 16, "layers": 1, "lookback": 10,
          "lr": 0.001, "mixtures": 3, "mode": "teacher-forced", "pca": 0.0, "per_dim_sigma": false,
          "predict": 1},
  "pose_ae": {"batch": 128, "epochs": 50, "hidden": 64, "latent": 32, "layers": 2, "lr": 0.0001,
              "offset_augment": 0.0},
  "seq_vae": {"batch": 32, "dense": 256, "epochs": 50, "hidden": 384, "kl_weight": 0.0001,
              "latent": 256, "layers": 3, "lr": 0.001, "resolution_mm": 1.0, "rotate": true,
              "seq_len": 128, "stride": 16},
  "common": {"center": true, "checkpoint_every": 500, "epochs": 20, "max_val_windows": 2048,
             "normalize": true, "remove_orientation": false, "seed": 1, "steps": 30,
             "val_split": 0.2}})";

// Every key added since, as a file without it was trained (the choreo 0.1 recipe): what
// model_options_from_json has read a missing key as since each was added.
const char* kAddedKeys = R"({
  "rnn": {"self_feed": 0.0, "residual": false, "travel": false, "travel_velocity": false},
  "pose_ae": {"augment": false},
  "seq_vae": {"loss": "mse", "recon_mm": 15.0, "recon": "gaussian", "refine_steps": 0,
              "beta": 1.0, "kl_warmup": 0.25, "free_bits": 0.05, "time_input": false,
              "arch": "lstm", "latent_every": 8, "time_warp": 1.0, "bf16": false,
              "weight_decay": 0.0, "dropout": 0.0, "input_noise_mm": 0.0, "time_reverse": 0.0,
              "lr_end": 1.0},
  "common": {"mirror": false}})";

TEST(ModelOptionsFile, AFileWithoutTheSchemaReadsEveryMissingKeyAsItWasTrained) {
  const nlohmann::json old = nlohmann::json::parse(kSchemaOneFile);
  const ModelOptions o = model_options_from_json(old);
  EXPECT_EQ(o.preset, "paper");
  EXPECT_EQ(o.rnn.hidden, 16);  // what the file says, it keeps
  EXPECT_EQ(o.rnn.mode, RnnMode::TeacherForced);
  EXPECT_EQ(o.common.steps, 30);

  // The file as this choreo writes it: the old keys as they were, the added ones at their
  // old-file defaults, and the schema.
  nlohmann::json expected = old;
  expected.merge_patch(nlohmann::json::parse(kAddedKeys));
  expected["schema"] = kOptionsSchema;
  expected["preset"] = "paper";
  EXPECT_EQ(to_json(o), expected);

  // And a file of schema 1 that lacks only one of them.
  nlohmann::json one = expected;
  one.erase("schema");
  one["seq_vae"]["lr_end"] = 0.5;
  one["seq_vae"].erase("dropout");
  one["seq_vae"]["loss"] = "elbo";
  const ModelOptions v = model_options_from_json(one);
  EXPECT_EQ(v.seq_vae.lr_end, 0.5);
  EXPECT_EQ(v.seq_vae.dropout, 0.0);
  EXPECT_EQ(v.seq_vae.loss, "elbo");
}

TEST(ModelOptionsFile, TheFileStoresEveryKeyItEverStoredUnderTheSameName) {
  // The file keys are the model files' own: a setting renamed on the command line keeps them.
  nlohmann::json all = nlohmann::json::parse(kSchemaOneFile);
  all.merge_patch(nlohmann::json::parse(kAddedKeys));
  std::set<std::string> expected = {"schema", "family", "preset"}, written;
  for (const auto& [group, keys] : all.items())
    if (keys.is_object())
      for (const auto& [key, v] : keys.items()) expected.insert(group + "." + key);
  const nlohmann::json stored = to_json(ModelOptions{});
  for (const auto& [group, keys] : stored.items()) {
    if (!keys.is_object()) {
      written.insert(group);
      continue;
    }
    for (const auto& [key, v] : keys.items()) written.insert(group + "." + key);
  }
  EXPECT_EQ(written, expected);
}

TEST(ModelOptionsFile, AFileOfThisSchemaMustHoldEveryKeyOfTheRightType) {
  const nlohmann::json good = to_json(preset_options(Family::Rnn, "quick"));
  const auto error = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j);
    try {
      model_options_from_json(j);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error([](nlohmann::json& j) { j["seq_vae"].erase("dropout"); }),
            "model options: key 'seq_vae.dropout' is missing");
  EXPECT_EQ(error([](nlohmann::json& j) { j.erase("common"); }),
            "model options: key 'common' is missing");
  EXPECT_EQ(error([](nlohmann::json& j) { j["rnn"] = 5; }),
            "model options: key 'rnn': expected an object, got 5");
  EXPECT_EQ(error([](nlohmann::json& j) { j["rnn"]["lookback"] = "ten"; }),
            "model options: key 'rnn.lookback': expected an integer, got \"ten\"");
  EXPECT_EQ(error([](nlohmann::json& j) { j["rnn"]["mode"] = "sideways"; }),
            "model options: key 'rnn.mode': unknown RNN mode 'sideways': expected windows or "
            "teacher-forced");
  EXPECT_EQ(error([](nlohmann::json& j) { j["family"] = "gan"; }),
            "model options: key 'family': unknown model family 'gan': expected rnn, pose-ae or "
            "seq-vae");
  EXPECT_EQ(error([](nlohmann::json& j) { j["schema"] = "2"; }),
            "model options: key 'schema': expected an integer from 1, got \"2\"");
}

TEST(ModelOptionsFile, AFileOfANewerSchemaIsRefusedNamingTheFileAndBothVersions) {
  nlohmann::json meta = {{"options", to_json(ModelOptions{})},
                         {"pipeline", nlohmann::json::object()},
                         {"shape", nlohmann::json::object()}};
  meta["options"]["schema"] = kOptionsSchema + 1;
  EXPECT_EQ(error_of([&] { model_meta_from_json(meta, "new.choreo"); }),
            fmt::format("new.choreo: model options: schema {} was written by a newer choreo; this "
                        "one reads schema {} and older (update choreo)",
                        kOptionsSchema + 1, kOptionsSchema));
}

}  // namespace
}  // namespace choreo
