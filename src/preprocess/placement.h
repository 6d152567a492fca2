// Where a generated frame may stand: on the dancer's floor, and (for a model trained on centred
// frames) at the centre its training frames all had. Fitted once on the training data, stored in
// the model file (meta "placement", every RNN trained since choreo 0.2.1) and applied to every
// frame an RNN feeds itself, beside the body projection. It touches only frames outside the
// training range; a network that proposes each frame as an offset from the last one otherwise
// lets a small bias add up: after 30 s the figure floats metres above the floor or sinks below
// it, leaves the place where every training frame stood, and the LSTM, reading inputs it never
// saw, runs away. Torch-free; canonical frames.
//
//   Placement where = fit_placement(canonical.data(), rows, points, static_points, up, centred);
//   keep_in_place(where, frame);          // (points*3) one generated frame, in place
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct Placement {
  int up = 1;  // coordinate index of the up axis (1 for Y up, 2 for Z up)
  // The height of the frame's lowest moving point: 0.5th and 99.5th percentile over the
  // training frames (feet on the floor ... the highest jump).
  float floor_low = 0.0f, floor_high = 0.0f;
  // A centred model: the horizontal mean of the moving points that every training frame had.
  std::optional<std::pair<float, float>> centre;
  std::vector<int> fixed;  // static points (0 in canonical frames): never moved
  int points = 0;
  bool empty() const { return points == 0; }

  nlohmann::json to_json() const;
  // Throws choreo::Error for a malformed object or an index outside [0, points).
  static Placement from_json(const nlohmann::json& j, int points);
};

// rows x (points*3) canonical training frames.
Placement fit_placement(const float* frames, long long rows, int points,
                        const std::vector<int>& static_points, UpAxis up, bool centred);

// Shifts one frame (points*3 floats, in place) vertically so that its lowest moving point lies
// within [floor_low, floor_high], and, for a centred model, horizontally onto the centre. The
// pose itself is left as it is.
void keep_in_place(const Placement& where, float* frame);

}  // namespace choreo
