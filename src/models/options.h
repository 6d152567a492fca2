// Hyperparameters of the three model families, one options struct each, with the paper's
// defaults ("Beyond Imitation", sections LSTM+MDN, Autoencoder Methods, Results and Discussion).
// Torch-free: the CLI, the studio and the model file read and write these without LibTorch.
//
//   ModelOptions o = preset_options(Family::PoseAe, "quick");
//   o.pose_ae.latent = 16;                  // explicit settings override the preset
//   nlohmann::json j = to_json(o);          // stored in every model file
#pragma once

#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "models/family.h"

namespace choreo {

// How the RNN sees the data during training.
enum class RnnMode {
  Windows,       // the paper: sliding windows of m frames, loss on the next n frames only
  TeacherForced, // chunks of consecutive frames, loss at every timestep; each frame seen once
};
const char* to_string(RnnMode mode);  // "windows" | "teacher-forced"
RnnMode parse_rnn_mode(const std::string& text);

// LSTM+MDN. The paper: 3 LSTM layers of 32..512 units, m = 10..128, n = 1..4, Adam lr 1e-5.
// The paper preset takes the largest size (512) and the smallest window (m = 10).
struct LstmMdnOptions {
  int lookback = 10;          // m: frames of context, 1..128
  int predict = 1;            // n: frames proposed at once, 1..4
  int layers = 3;
  int hidden = 512;
  int mixtures = 3;           // K Gaussians
  bool per_dim_sigma = false; // false: one σ per component (the paper's appendix)
  double pca = 0.0;           // keep this fraction of the variance (e.g. 0.95); 0 = no PCA
  RnnMode mode = RnnMode::Windows;
  int chunk = 64;             // teacher-forced: timesteps per training sequence
  // Scheduled sampling (parallel, one extra no-grad pass): this fraction of the input frames is
  // replaced by the network's own prediction of that frame, so that it learns to recover from
  // its mistakes instead of freezing or drifting once it feeds itself (cf. acLSTM, Zhou et al.
  // 2018). 0 = plain teacher forcing (choreo 0.1).
  double self_feed = 0.25;
  // Opt-in, not yet the default: the MDN proposes each next frame as an offset from the frame
  // just read. Trained on absolute positions (the paper) the means barely move and the noise
  // does the dancing (the mean rollout stands still in 97 % of frames on Bandai-Namco); as
  // offsets the validation NLL is far better (-275 vs -231 after the quick preset's 1200
  // steps), but sampled rollouts accumulate their noise and run away (speed 5x real, jerk 14x):
  // it needs training on its own multi-step rollouts first. Generation keeps every RNN's
  // frames on the floor (preprocess/placement.h), which such a model needs most.
  bool residual = false;
  // Opt-in, with residual: the dancer travels. Frames are not centred (the pipeline keeps where
  // in the room they stand) and every training window is shifted by a random horizontal offset
  // in ±0.5 canonical units, so that the network learns to move across the floor wherever it
  // starts. Centred frames dance on the spot, and half of a Bandai-Namco dancer's point speed
  // is travel. Applies without PCA only.
  bool travel = false;
  // The network also proposes how far the dancer's centre moves each frame: two more channels
  // beside the centred pose (the centre's horizontal step, in canonical units times a gain
  // fitted on the training data, ModelMeta::travel_gain), and generated takes travel by it.
  // Centred frames alone dance on the spot: they keep 70-75 % of a salsa dancer's point speed.
  // Needs centred frames that keep their facing, without PCA.
  bool travel_velocity = false;
  double lr = 1e-5;
  int batch = 64;             // windows (or chunks) per step
  int epochs = 10;
  bool operator==(const LstmMdnOptions&) const = default;
};

// Pose autoencoder: D -> 64 -> 64 -> 32 -> 64 -> 64 -> D, LeakyReLU(0.2), MSE, Adam 1e-4.
struct PoseAeOptions {
  int layers = 2;             // hidden layers on each side
  int hidden = 64;
  int latent = 32;
  double lr = 1e-4;
  int batch = 128;
  int epochs = 50;
  double offset_augment = 0.0;  // > 0: random horizontal offsets in [0, this) (canonical units)
  // Every training pose turned by a random angle about the up axis and stretched by a random
  // factor in [0.9, 1.1] along the up axis and across it, so that the encoder meets other
  // dancers' facings and proportions. false = no augmentation (choreo 0.1).
  bool augment = true;
  bool operator==(const PoseAeOptions&) const = default;
};

// Sequence VAE: phrases of l frames; encoder LSTM(3 x 384) -> dense 256 (ReLU) -> mu, log var;
// decoder dense(z) -> repeat over l -> LSTM(3 x 384) -> linear to D.
struct SeqVaeOptions {
  int seq_len = 128;          // l
  int layers = 3;
  int hidden = 384;
  int dense = 256;
  int latent = 256;
  double lr = 1e-3;
  int batch = 32;
  int epochs = 50;
  int stride = 16;            // frames between the starts of consecutive training phrases
  // "elbo" (default): the evidence lower bound of a Gaussian decoder with standard deviation
  // recon_mm, summed over the phrase, + beta * KL, beta ramped up from 0 over the first
  // kl_warmup of the steps, each latent unit's KL floored at free_bits nats (so that no unit is
  // switched off early). The prior then is the latent space's real scale and σ = 1 means one
  // standard deviation of the dancer's phrases. "mse" (the paper's notebook, choreo 0.1):
  // mean MSE / resolution² + kl_weight * KL; the KL is so light that the posterior becomes a
  // point and σ moves nothing.
  std::string loss = "elbo";
  double recon_mm = 15.0;
  // "elbo"'s reconstruction term: "gaussian" (squared error per coordinate over 2 recon_mm²)
  // or "distance" (each point's distance from its target over recon_mm: a Laplace-like decoder
  // whose loss is the held-out measure itself, the mean point error, not its square).
  std::string recon = "gaussian";
  // Phrases read by eval, vary and the studio: the encoder's μ, then this many Adam steps on
  // μ alone against the phrase's ELBO (reconstruction + β KL, the encoder's σ kept): the
  // latent that best explains a phrase the encoder never saw, not the encoder's first guess.
  // 0 = the encoder's μ (choreo before 2026-12-22, the paper).
  int refine_steps = 0;
  double beta = 1.0;
  double kl_warmup = 0.25;
  double free_bits = 0.05;
  double kl_weight = 1e-4;            // "mse" only
  // The reconstruction MSE is divided by the square of the capture resolution expressed in
  // canonical units (resolution_mm * scale / millimetres per source unit): an error of one
  // resolution step costs 1. When the source unit is unknown, resolution_mm is read as a
  // fraction 1/1000 of the canonical cube (the width of the cube ~ a 1-2 m body).
  double resolution_mm = 1.0;
  bool rotate = true;         // random rotation θ ∈ [0, 2π) about the up axis, one per batch
  // The decoder's LSTM also reads where in the phrase it is (t/l, sin and cos of 2πt/l, 3
  // channels beside dense(z)): with z alone repeated over l steps it must invent the phrase's
  // timing itself and tends to decode a pose that barely moves. false = the paper's decoder.
  bool time_input = true;
  // "lstm" (the paper: LSTM encoder and decoder), "conv" (1-D convolutions over time, see
  // models/seq_vae.h; seq_len a multiple of 8) or "conv-grid" (the same convolutions, the
  // latent a grid of latent / (seq_len / 8) channels at each of the seq_len / 8 times).
  std::string arch = "lstm";
  // arch "conv-grid": frames between the latent grid's times, 8 (three halvings, L/8 times), 4
  // or 2 (the encoder halves fewer times and keeps its depth with unstrided convolutions).
  int latent_every = 8;
  // Training phrases are replayed at a random speed in [1/time_warp, time_warp] (log-uniform,
  // one per phrase, linear interpolation between frames): other dancers move the same figures
  // faster or slower. 1 = off.
  double time_warp = 1.0;
  // The LSTM layers' matrix products in bfloat16 (models/lstm_bptt.h), on CPUs that multiply it
  // in hardware (AVX512_BF16 or AMX); gates, cell state, weights and the optimizer stay fp32.
  // The paper-size step is 2.1x PirouNet's (0.85x in fp32) and held-out quality did not drop
  // (docs/benchmarks.md). Elsewhere, on CUDA and for the conv arches it changes nothing.
  bool bf16 = true;
  // Regularisers against the conv VAE learning its training takes by heart (training loss 72
  // against validation 136 on Bandai-Namco, held-out takes worse still); all off by default.
  // Decoupled weight decay (AdamW): after every step the weights (not the biases) shrink by
  // lr * weight_decay of themselves, whatever the gradient's scale.
  double weight_decay = 0.0;
  // arch "conv" and "conv-grid": dropout of this fraction of every hidden feature map, encoder
  // and decoder, during training only.
  double dropout = 0.0;
  // The encoder reads each training phrase with Gaussian noise of this standard deviation (mm)
  // on every coordinate; the decoder must still reconstruct the clean phrase (denoising).
  double input_noise_mm = 0.0;
  // This fraction of the training phrases is played backwards: every pose stays a real pose and
  // the joints' paths stay smooth, only the direction of time changes. 0 = off.
  double time_reverse = 0.0;
  // The learning rate follows a half cosine from lr at the first step to lr * lr_end at the
  // last (of --steps, or of the epochs). 1 = constant (choreo 0.2).
  double lr_end = 1.0;
  bool operator==(const SeqVaeOptions&) const = default;
};

// Settings shared by every family: the data split, preprocessing and the training run.
struct CommonOptions {
  double val_split = 0.2;        // last 20 % of every take (by time) is validation
  bool remove_orientation = false;
  // Half of the training windows are reflected left for right (points paired by name): the
  // same figures danced to the other side.
  bool mirror = false;
  bool center = true;
  bool normalize = true;
  long long steps = 0;           // total optimizer steps; 0 = use the family's epochs
  int epochs = 0;                // 0 = the family's default
  unsigned long long seed = 1;
  int checkpoint_every = 500;    // steps between checkpoints (and validations)
  int max_val_windows = 2048;    // validation uses at most this many windows (evenly spaced)
  bool operator==(const CommonOptions&) const = default;
};

// The version of the stored options' layout, "schema" in to_json: bump it when a key is added,
// renamed or reinterpreted, with the upgrade step from the version before (options.cpp).
constexpr int kOptionsSchema = 2;

// Compared whole by the tests that read the model file back.
struct ModelOptions {
  Family family = Family::Rnn;
  std::string preset = "paper";
  LstmMdnOptions rnn;
  PoseAeOptions pose_ae;
  SeqVaeOptions seq_vae;
  CommonOptions common;
  bool operator==(const ModelOptions&) const = default;
};

// "paper" (the structs' own defaults: the paper's sizes) or "quick" (trains a usable model of
// each family on a 2-core CPU in minutes; what `choreo train` and the studio start from). Throws choreo::Error (BadArgument) for other names.
ModelOptions preset_options(Family family, const std::string& preset);

// The settings table (options.cpp): every tunable option declared once, with its flat key (the
// --config key, the `choreo train --KEY` flag, the studio's JSON key), the families it applies
// to, the member it sets, its range and its help. apply_settings, validate and `choreo train
// --help` all read it; the defaults are the structs' own, the presets' are preset_options.
enum class SettingType { Int, Real, Bool, Text };
struct SettingInfo {
  std::string key;                // "lookback"
  SettingType type = SettingType::Int;
  std::vector<Family> families;   // those it applies to
  std::string help;               // one line, for --help
  // Numbers: the range validate() checks, its first row's where a family has a row of its own.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string choices;            // Text: the allowed values, space-separated ("" = any)
};
// One entry per key, in the order `choreo train --help` lists them.
const std::vector<SettingInfo>& setting_keys();

// Why an RNN's options leave out its travel (LstmMdnOptions::travel_velocity needs centred
// frames that keep their facing, without PCA), or null where they do not. The trainer then
// trains without it and says why, as it does for mirror images.
const char* travel_clash(const ModelOptions& options);

// Applies every key of `j` to the family's options; unknown keys throw naming `what` and the
// key; "preset" and "family" are skipped (chosen before the settings are applied).
void apply_settings(ModelOptions& options, const nlohmann::json& j, const std::string& what);
// The table's ranges and the few rules across settings; throws choreo::Error (BadArgument)
// naming the key: "lookback 200 is out of range: expected 1 to 128".
void validate(const ModelOptions& options);

// The options as the model file stores them: {"schema", "family", "preset", "rnn": {...},
// "pose_ae": {...}, "seq_vae": {...}, "common": {...}}, every row of the settings table under
// its file key, whatever the family. Generated from the table, both ways.
nlohmann::json to_json(const ModelOptions& options);
// Reads what to_json wrote, and every older schema: a file without "schema" (choreo 0.1 to
// 0.2.1) lacks the keys added since, and reads each as what it was trained with. Throws
// choreo::Error (BadInput) naming the key: "model options: key 'rnn.lookback' is missing",
// "model options: schema 3 was written by a newer choreo; this one reads schema 2 and older".
ModelOptions model_options_from_json(const nlohmann::json& j);

}  // namespace choreo
