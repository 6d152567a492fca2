// Presets, flat settings keys (shared by CLI flags and --config files), range checks and JSON.
#include "models/options.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "motion/error.h"

namespace choreo {

const char* to_string(Family family) {
  switch (family) {
    case Family::Rnn: return "rnn";
    case Family::PoseAe: return "pose-ae";
    case Family::SeqVae: return "seq-vae";
  }
  return "?";
}

Family parse_family(const std::string& text) {
  if (text == "rnn") return Family::Rnn;
  if (text == "pose-ae") return Family::PoseAe;
  if (text == "seq-vae") return Family::SeqVae;
  throw_bad_argument(fmt::format("unknown model family '{}': expected rnn, pose-ae or seq-vae", text));
}

const char* to_string(RnnMode mode) {
  return mode == RnnMode::Windows ? "windows" : "teacher-forced";
}

RnnMode parse_rnn_mode(const std::string& text) {
  if (text == "windows") return RnnMode::Windows;
  if (text == "teacher-forced") return RnnMode::TeacherForced;
  throw_bad_argument(fmt::format("unknown RNN mode '{}': expected windows or teacher-forced", text));
}

ModelOptions preset_options(Family family, const std::string& preset) {
  ModelOptions o;
  o.family = family;
  o.preset = preset;
  if (preset == "paper") {
    // The paper's architectures exactly; what v2 adds to them is training and generation.
    o.seq_vae.time_input = false;
    return o;
  }
  if (preset != "quick")
    throw_bad_argument(fmt::format("unknown preset '{}': expected paper or quick", preset));
  // Sizes that train a usable model on a 2-core CPU in a few minutes.
  o.rnn.layers = 2;
  o.rnn.hidden = 128;
  o.rnn.lr = 1e-3;
  o.rnn.mode = RnnMode::TeacherForced;
  o.rnn.epochs = 20;
  o.pose_ae.epochs = 20;
  o.pose_ae.lr = 1e-3;
  o.seq_vae.seq_len = 32;
  o.seq_vae.layers = 2;
  o.seq_vae.hidden = 128;
  o.seq_vae.dense = 128;
  o.seq_vae.latent = 32;
  o.seq_vae.stride = 8;
  o.seq_vae.epochs = 20;
  // A length in steps, not epochs, so the time does not grow with the corpus: a few minutes
  // per family on one core of the development machine (docs/benchmarks.md, "Quality").
  // --epochs or --steps replace it.
  o.common.steps = family == Family::Rnn ? 1200 : family == Family::SeqVae ? 8000 : 20000;
  if (family == Family::SeqVae) {
    // Convolutions over time: on Bandai-Namco, 2000 steps took 59 s instead of 257 s and
    // reconstructed held-out phrases to 59 mm instead of 80 mm; 8000 steps, 49 mm (free bits
    // 0.05, as the LSTM VAE has).
    o.seq_vae.arch = "conv";
    // Each latent unit keeps at least 0.2 nats: on Bandai-Namco (8000 steps) held-out
    // reconstruction 44.8 instead of 48.7 mm and σ3/σ0.5 2.95 instead of 2.45, samples still
    // moving (stagnation 0). With the LSTM VAE 0.5 had made samples stand still.
    o.seq_vae.free_bits = 0.2;
    // Phrases turned to face forward learn faster than phrases turned at random (held-out
    // error 74 vs 90 mm after 2500 steps on Bandai-Namco); generation puts the facing back. The trainer falls back to random turns for figures without named hips/shoulders.
    o.common.remove_orientation = true;
    o.seq_vae.rotate = false;
  }
  return o;
}

namespace {

template <typename T>
T get_as(const nlohmann::json& v, const std::string& what, const std::string& key) {
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception&) {
    throw_bad_argument(fmt::format("{}: key '{}': expected a {}, got {}", what, key,
                                   std::is_same_v<T, bool>          ? "boolean"
                                   : std::is_same_v<T, std::string> ? "string"
                                   : std::is_integral_v<T>          ? "integer"
                                                                    : "number",
                                   v.dump()));
  }
}

}  // namespace

void apply_settings(ModelOptions& o, const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) throw_bad_argument(fmt::format("{}: expected a JSON object of settings", what));
  const bool rnn = o.family == Family::Rnn, ae = o.family == Family::PoseAe,
             vae = o.family == Family::SeqVae;
  for (const auto& [key, v] : j.items()) {
    auto i = [&] { return get_as<long long>(v, what, key); };
    auto d = [&] { return get_as<double>(v, what, key); };
    auto b = [&] { return get_as<bool>(v, what, key); };
    auto unused = [&] {
      throw_bad_argument(fmt::format("{}: key '{}' does not apply to a {} model", what, key,
                                     to_string(o.family)));
    };
    if (key == "preset" || key == "family") {
      continue;  // chosen before the settings are applied
    } else if (key == "layers") {
      (rnn ? o.rnn.layers : ae ? o.pose_ae.layers : o.seq_vae.layers) = int(i());
    } else if (key == "hidden") {
      (rnn ? o.rnn.hidden : ae ? o.pose_ae.hidden : o.seq_vae.hidden) = int(i());
    } else if (key == "latent") {
      if (rnn) unused();
      (ae ? o.pose_ae.latent : o.seq_vae.latent) = int(i());
    } else if (key == "lr") {
      (rnn ? o.rnn.lr : ae ? o.pose_ae.lr : o.seq_vae.lr) = d();
    } else if (key == "batch") {
      (rnn ? o.rnn.batch : ae ? o.pose_ae.batch : o.seq_vae.batch) = int(i());
    } else if (key == "epochs") {
      o.common.epochs = int(i());
      o.common.steps = 0;  // an explicit epoch count replaces a preset's length in steps
    } else if (key == "steps") {
      o.common.steps = i();
    } else if (key == "val-split") {
      o.common.val_split = d();
    } else if (key == "seed") {
      o.common.seed = static_cast<unsigned long long>(i());
    } else if (key == "checkpoint-every") {
      o.common.checkpoint_every = int(i());
    } else if (key == "remove-orientation") {
      o.common.remove_orientation = b();
    } else if (key == "seq-len") {
      if (!vae) unused();
      o.seq_vae.seq_len = int(i());
    } else if (key == "stride") {
      if (!vae) unused();
      o.seq_vae.stride = int(i());
    } else if (key == "dense") {
      if (!vae) unused();
      o.seq_vae.dense = int(i());
    } else if (key == "kl-weight") {
      if (!vae) unused();
      o.seq_vae.kl_weight = d();
    } else if (key == "resolution-mm") {
      if (!vae) unused();
      o.seq_vae.resolution_mm = d();
    } else if (key == "rotate") {
      if (!vae) unused();
      o.seq_vae.rotate = b();
    } else if (key == "lookback") {
      if (!rnn) unused();
      o.rnn.lookback = int(i());
    } else if (key == "predict") {
      if (!rnn) unused();
      o.rnn.predict = int(i());
    } else if (key == "mixtures") {
      if (!rnn) unused();
      o.rnn.mixtures = int(i());
    } else if (key == "pca") {
      if (!rnn) unused();
      o.rnn.pca = d();
    } else if (key == "per-dim-sigma") {
      if (!rnn) unused();
      o.rnn.per_dim_sigma = b();
    } else if (key == "mode") {
      if (!rnn) unused();
      o.rnn.mode = parse_rnn_mode(get_as<std::string>(v, what, key));
    } else if (key == "chunk") {
      if (!rnn) unused();
      o.rnn.chunk = int(i());
    } else if (key == "self-feed") {
      if (!rnn) unused();
      o.rnn.self_feed = d();
    } else if (key == "residual") {
      if (!rnn) unused();
      o.rnn.residual = b();
    } else if (key == "travel") {
      if (!rnn) unused();
      o.rnn.travel = b();
    } else if (key == "augment") {
      if (!ae) unused();
      o.pose_ae.augment = b();
    } else if (key == "vae-loss") {
      if (!vae) unused();
      o.seq_vae.loss = get_as<std::string>(v, what, key);
    } else if (key == "recon-mm") {
      if (!vae) unused();
      o.seq_vae.recon_mm = d();
    } else if (key == "beta") {
      if (!vae) unused();
      o.seq_vae.beta = d();
    } else if (key == "kl-warmup") {
      if (!vae) unused();
      o.seq_vae.kl_warmup = d();
    } else if (key == "time-input") {
      if (!vae) unused();
      o.seq_vae.time_input = b();
    } else if (key == "arch") {
      if (!vae) unused();
      o.seq_vae.arch = get_as<std::string>(v, what, key);
    } else if (key == "free-bits") {
      if (!vae) unused();
      o.seq_vae.free_bits = d();
    } else if (key == "offset-augment") {
      if (!ae) unused();
      o.pose_ae.offset_augment = d();
    } else {
      throw_bad_argument(fmt::format("{}: unknown setting '{}'", what, key));
    }
  }
}

namespace {

void check_range(const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw_bad_argument(fmt::format("--{} {} is out of range: expected {} to {}", name, v, lo, hi));
}

}  // namespace

void validate(const ModelOptions& o) {
  check_range("val-split", o.common.val_split, 0.0, 0.9);
  check_range("epochs", o.common.epochs, 0, 1e6);
  check_range("steps", double(o.common.steps), 0, 1e12);
  check_range("checkpoint-every", o.common.checkpoint_every, 1, 1e9);
  switch (o.family) {
    case Family::Rnn:
      check_range("lookback", o.rnn.lookback, 1, 128);
      check_range("predict", o.rnn.predict, 1, 4);
      check_range("layers", o.rnn.layers, 1, 8);
      check_range("hidden", o.rnn.hidden, 4, 4096);
      check_range("mixtures", o.rnn.mixtures, 1, 64);
      check_range("pca", o.rnn.pca, 0.0, 1.0);
      check_range("chunk", o.rnn.chunk, 2, 4096);
      check_range("lr", o.rnn.lr, 1e-12, 10);
      check_range("batch", o.rnn.batch, 1, 1 << 20);
      check_range("self-feed", o.rnn.self_feed, 0.0, 1.0);
      break;
    case Family::PoseAe:
      check_range("layers", o.pose_ae.layers, 1, 8);
      check_range("hidden", o.pose_ae.hidden, 1, 4096);
      check_range("latent", o.pose_ae.latent, 1, 4096);
      check_range("lr", o.pose_ae.lr, 1e-12, 10);
      check_range("batch", o.pose_ae.batch, 1, 1 << 20);
      check_range("offset-augment", o.pose_ae.offset_augment, 0, 100);
      break;
    case Family::SeqVae:
      check_range("seq-len", o.seq_vae.seq_len, 2, 4096);
      check_range("layers", o.seq_vae.layers, 1, 8);
      check_range("hidden", o.seq_vae.hidden, 4, 4096);
      check_range("dense", o.seq_vae.dense, 1, 4096);
      check_range("latent", o.seq_vae.latent, 1, 4096);
      check_range("lr", o.seq_vae.lr, 1e-12, 10);
      check_range("batch", o.seq_vae.batch, 1, 1 << 20);
      check_range("stride", o.seq_vae.stride, 1, 1 << 20);
      check_range("kl-weight", o.seq_vae.kl_weight, 0, 1e6);
      check_range("resolution-mm", o.seq_vae.resolution_mm, 1e-6, 1e6);
      if (o.seq_vae.arch != "lstm" && o.seq_vae.arch != "conv")
        throw_bad_argument(fmt::format("arch '{}': expected lstm or conv", o.seq_vae.arch));
      if (o.seq_vae.arch == "conv" && o.seq_vae.seq_len % 8 != 0)
        throw_bad_argument(fmt::format("seq-len {}: the conv VAE needs a multiple of 8", o.seq_vae.seq_len));
      if (o.seq_vae.loss != "elbo" && o.seq_vae.loss != "mse")
        throw_bad_argument(fmt::format("--vae-loss '{}': expected elbo or mse", o.seq_vae.loss));
      check_range("recon-mm", o.seq_vae.recon_mm, 1e-3, 1e4);
      check_range("beta", o.seq_vae.beta, 0, 1e3);
      check_range("kl-warmup", o.seq_vae.kl_warmup, 0.0, 1.0);
      check_range("free-bits", o.seq_vae.free_bits, 0.0, 10.0);
      break;
  }
}

nlohmann::json to_json(const ModelOptions& o) {
  nlohmann::json j;
  j["family"] = to_string(o.family);
  j["preset"] = o.preset;
  j["rnn"] = {{"lookback", o.rnn.lookback}, {"predict", o.rnn.predict}, {"layers", o.rnn.layers},
              {"hidden", o.rnn.hidden}, {"mixtures", o.rnn.mixtures},
              {"per_dim_sigma", o.rnn.per_dim_sigma}, {"pca", o.rnn.pca},
              {"mode", to_string(o.rnn.mode)}, {"chunk", o.rnn.chunk}, {"lr", o.rnn.lr},
              {"batch", o.rnn.batch}, {"epochs", o.rnn.epochs}, {"self_feed", o.rnn.self_feed},
              {"residual", o.rnn.residual}, {"travel", o.rnn.travel}};
  j["pose_ae"] = {{"layers", o.pose_ae.layers}, {"hidden", o.pose_ae.hidden},
                  {"latent", o.pose_ae.latent}, {"lr", o.pose_ae.lr},
                  {"batch", o.pose_ae.batch}, {"epochs", o.pose_ae.epochs},
                  {"offset_augment", o.pose_ae.offset_augment}, {"augment", o.pose_ae.augment}};
  j["seq_vae"] = {{"seq_len", o.seq_vae.seq_len}, {"layers", o.seq_vae.layers},
                  {"hidden", o.seq_vae.hidden}, {"dense", o.seq_vae.dense},
                  {"latent", o.seq_vae.latent}, {"lr", o.seq_vae.lr},
                  {"batch", o.seq_vae.batch}, {"epochs", o.seq_vae.epochs},
                  {"stride", o.seq_vae.stride}, {"kl_weight", o.seq_vae.kl_weight},
                  {"resolution_mm", o.seq_vae.resolution_mm}, {"rotate", o.seq_vae.rotate},
                  {"loss", o.seq_vae.loss}, {"recon_mm", o.seq_vae.recon_mm},
                  {"beta", o.seq_vae.beta}, {"kl_warmup", o.seq_vae.kl_warmup},
                  {"free_bits", o.seq_vae.free_bits}, {"time_input", o.seq_vae.time_input},
                  {"arch", o.seq_vae.arch}};
  j["common"] = {{"val_split", o.common.val_split},
                 {"remove_orientation", o.common.remove_orientation},
                 {"center", o.common.center}, {"normalize", o.common.normalize},
                 {"steps", o.common.steps}, {"epochs", o.common.epochs},
                 {"seed", o.common.seed}, {"checkpoint_every", o.common.checkpoint_every},
                 {"max_val_windows", o.common.max_val_windows}};
  return j;
}

ModelOptions model_options_from_json(const nlohmann::json& j) {
  try {
    ModelOptions o;
    o.family = parse_family(j.at("family").get<std::string>());
    o.preset = j.value("preset", "paper");
    const auto& r = j.at("rnn");
    o.rnn.lookback = r.at("lookback");
    o.rnn.predict = r.at("predict");
    o.rnn.layers = r.at("layers");
    o.rnn.hidden = r.at("hidden");
    o.rnn.mixtures = r.at("mixtures");
    o.rnn.per_dim_sigma = r.at("per_dim_sigma");
    o.rnn.pca = r.at("pca");
    o.rnn.mode = parse_rnn_mode(r.at("mode").get<std::string>());
    o.rnn.chunk = r.at("chunk");
    o.rnn.lr = r.at("lr");
    o.rnn.batch = r.at("batch");
    o.rnn.epochs = r.at("epochs");
    // Keys added in choreo 0.2; a file without them was trained the 0.1 way.
    o.rnn.self_feed = r.value("self_feed", 0.0);
    o.rnn.residual = r.value("residual", false);
    o.rnn.travel = r.value("travel", false);
    const auto& a = j.at("pose_ae");
    o.pose_ae.layers = a.at("layers");
    o.pose_ae.hidden = a.at("hidden");
    o.pose_ae.latent = a.at("latent");
    o.pose_ae.lr = a.at("lr");
    o.pose_ae.batch = a.at("batch");
    o.pose_ae.epochs = a.at("epochs");
    o.pose_ae.offset_augment = a.at("offset_augment");
    o.pose_ae.augment = a.value("augment", false);
    const auto& v = j.at("seq_vae");
    o.seq_vae.seq_len = v.at("seq_len");
    o.seq_vae.layers = v.at("layers");
    o.seq_vae.hidden = v.at("hidden");
    o.seq_vae.dense = v.at("dense");
    o.seq_vae.latent = v.at("latent");
    o.seq_vae.lr = v.at("lr");
    o.seq_vae.batch = v.at("batch");
    o.seq_vae.epochs = v.at("epochs");
    o.seq_vae.stride = v.at("stride");
    o.seq_vae.kl_weight = v.at("kl_weight");
    o.seq_vae.resolution_mm = v.at("resolution_mm");
    o.seq_vae.rotate = v.at("rotate");
    o.seq_vae.loss = v.value("loss", "mse");
    o.seq_vae.recon_mm = v.value("recon_mm", 15.0);
    o.seq_vae.beta = v.value("beta", 1.0);
    o.seq_vae.kl_warmup = v.value("kl_warmup", 0.25);
    o.seq_vae.free_bits = v.value("free_bits", 0.05);
    o.seq_vae.time_input = v.value("time_input", false);
    o.seq_vae.arch = v.value("arch", "lstm");
    const auto& c = j.at("common");
    o.common.val_split = c.at("val_split");
    o.common.remove_orientation = c.at("remove_orientation");
    o.common.center = c.at("center");
    o.common.normalize = c.at("normalize");
    o.common.steps = c.at("steps");
    o.common.epochs = c.at("epochs");
    o.common.seed = c.at("seed");
    o.common.checkpoint_every = c.at("checkpoint_every");
    o.common.max_val_windows = c.at("max_val_windows");
    return o;
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::BadInput, fmt::format("model options: {}", e.what()));
  }
}

}  // namespace choreo
