// The LSTM+MDN generation loop in the model's own space: a FastLstm copy of the network's LSTM,
// the MDN head as one GEMV/GEMM, and sampling from the mixture. Internal to choreo_ml (LibTorch
// types in the constructor only): Model::rollout (models/model.h) is the one RNN rollout that
// everything else calls, generate_rnn (generate/rnn_generate.h) the public entry point.
//
// Legend: B takes generated together, S seed frames, Dm model dims (points*3, or PCA
// components), K mixtures, n frames proposed per step, O = n*Dm.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "models/fast_lstm.h"
#include "models/lstm_mdn.h"

namespace choreo {

// The fields mean what RolloutOptions' fields of the same names mean (models/model.h).
struct MdnSampling {
  // Softmax temperature of the component pick: weights ∝ exp(logit / τ). τ → 0 picks the most
  // likely component; τ = 1 samples the model's own mixture weights.
  float temperature = 1.0f;
  float sigma_scale = 1.0f;  // the chosen Gaussian's σ is multiplied by this
  // Per model dimension (Dm floats), replacing sigma_scale where given: a σ for one body region
  // (RolloutOptions::sigma_points). Empty: sigma_scale everywhere.
  std::vector<float> dim_scale;
  bool mean = false;         // take the most likely component's mean (no randomness)
  // Correlation ρ in [0, 1) of the sampling noise from one frame to the next: every frame's
  // noise is still N(0, 1) (each frame a fair draw from the mixture), but it drifts instead of
  // jumping, for the Gaussian and for the component pick alike: two AR(1) stages in a row,
  // u_t = ρ u_{t-1} + √(1-ρ²) η_t, v_t = ρ v_{t-1} + √(1-ρ²) u_t, ε_t = v_t scaled to unit
  // variance. 0 = independent draws per frame (choreo 0.1): positions then tremble.
  float smoothness = 0.0f;
};

class RnnSampler {
 public:
  explicit RnnSampler(const LstmMdnImpl& net);

  int dims() const { return dims_; }            // Dm
  int predict() const { return predict_; }      // n
  int mixtures() const { return mixtures_; }    // K

  // Zeroes the LSTM state for B takes.
  void reset(int batch);
  // One timestep: x (B, Dm). Updates the head's output for the next sample().
  void feed(const float* x);
  // Draws the next n frames of every take from the mixture proposed after the last feed():
  // out (B, n, Dm). rngs[b] drives take b.
  void sample(const MdnSampling& s, std::vector<std::mt19937_64>& rngs, float* out);

  // A rollout that goes on, one proposal per call: begin() takes each take's seed (B, S, Dm),
  // then every next() proposes the following n frames of every take, (B, n, Dm).
  // stateful: feed the seed once and then each new frame (one LSTM step per frame);
  // otherwise every proposal re-reads the last `lookback` frames from a zero state, as the
  // sliding-window training saw them. A new block is fed at the next call, not at once, so a
  // rollout's last block costs no LSTM step. `constrain`, when set, rewrites each proposed
  // block (B * n frames of Dm floats) in place before it is kept and fed back (the body
  // projection). fresh_noise = false keeps the correlated noise running across a begin(): a
  // stream that restarts from frames it played does not jump to new noise.
  using Constrain = std::function<void(float* frames, int count)>;
  void begin(const float* seed, int batch, int seed_frames, int lookback, bool stateful,
             bool fresh_noise = true);
  void next(const MdnSampling& s, std::vector<std::mt19937_64>& rngs, float* out,
            const Constrain& constrain = nullptr);
  // Starts the correlated noise afresh at the next sample() (a new seed replays its dance).
  void restart_noise() { noise_batch_ = 0; }
  // Takes back the last `blocks` blocks that next() made, as if they had never been made: the
  // next call samples again from the mixture they were drawn from (no LSTM step, so a stream
  // whose queued frames were dropped by a control change redraws the first one at once). The
  // random generators and the noise go on. False (nothing changed) when fewer blocks are kept:
  // next() keeps the last `keep_proposals` blocks' (0, the default, keeps none: a one-shot
  // rollout never rewinds).
  bool rewind(int blocks);
  void keep_proposals(size_t blocks) { max_kept_ = blocks; }

  // begin() and next() until `frames` new frames are made: returns (B, frames, Dm).
  std::vector<float> rollout(const float* seed, int batch, int seed_frames, int frames,
                             int lookback, bool stateful, const MdnSampling& s,
                             std::vector<std::mt19937_64>& rngs,
                             const Constrain& constrain = nullptr);

 private:
  FastLstm lstm_;
  int dims_ = 0, predict_ = 1, mixtures_ = 1, hidden_ = 0, outputs_ = 0;
  bool per_dim_sigma_ = false;
  bool residual_ = false;  // means are offsets from the last frame fed (LstmMdnOptions::residual)
  std::vector<float> last_x_;  // (B, Dm) that frame
  torch::Tensor head_wt_;  // (H, K + K*O + S): the head's weight, transposed view
  torch::Tensor head_w_;   // (K + K*O + S, H)
  torch::Tensor head_b_;   // (K + K*O + S)
  torch::Tensor h_;        // (B, H) the top LSTM output, wrapped for the GEMM
  torch::Tensor y_;        // (B, K + K*O + S)
  int batch_ = 0;
  // The correlated noise per take: O Gaussian values and one for the component pick. Kept
  // across reset(): the sliding-window rollout resets the LSTM before every proposal.
  std::vector<float> noise_;  // (B, 2 stages, O + 1)
  int noise_batch_ = 0;
  // The stream between next() calls: each take's last `window_rows_` frames (B, capacity, Dm),
  // oldest first, of which the newest `unfed_` are not yet fed (stateful).
  std::vector<float> window_;
  int capacity_ = 0, window_rows_ = 0, unfed_ = 0, lookback_ = 1;
  bool stateful_ = false;
  void feed_window_rows(int from, int to);
  // What next() needs to draw a block again: the state just before it was sampled.
  struct Proposal {
    std::vector<float> y, last_x, window, h, c;  // h, c: the LSTM state (stateful only)
    int window_rows = 0;
  };
  size_t max_kept_ = 0;
  std::vector<Proposal> kept_;  // oldest first
  bool proposed_ = false;       // y_ already holds the next block's mixture (after rewind)
};

}  // namespace choreo
