// The sampling controls a user turns — a variation's σ, the RNN's σ scale, temperature, noise
// and drift times — each with its one range and its one check, so that the CLI's flags, the
// studio's fields, an OSC message and the library refuse the same values with the same words:
// "sigma must be in [0, 100], got 120". Torch-free.
//
//   check_control(kSigma, o.sigma);                       // throws choreo::Error (BadArgument)
//   if (auto why = control_error(kTemperature, t)) ...;   // the same message, not thrown (OSC)
//
// Why these ranges: every bound is the one some caller already kept, chosen because the code is
// correct throughout it. σ and the σ scale stop at 100 (as the live stream and the model file's
// fitted "sigma_scale" did): the paper's σ is useful below 4, z = μ + σ·S·ε is still a finite
// float far past 100 but the decoder (or the Gaussian) then answers noise, and an unbounded σ
// overflows to inf and NaN frames. The temperature stops at 100 too: the component pick is
// exp(Δlogit / τ) and at 100 it is already as good as uniform; the live stream and the studio
// refused more. The noise and drift times stop at an hour, far beyond any take's length.
// NaN is outside every range.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace choreo {

struct SamplingControl {
  std::string_view name;  // as the studio's field and the takes.json key spell it
  double min = 0, max = 0;
};

inline constexpr SamplingControl kSigma{"sigma", 0,
                                        100};  // a VAE's σ; live: also the RNN's σ scale
inline constexpr SamplingControl kSigmaScale{"sigma_scale", 0,
                                             100};  // the RNN's Gaussian σ multiplier
inline constexpr SamplingControl kTemperature{"temperature", 0, 100};  // the RNN's component pick
inline constexpr SamplingControl kNoiseSeconds{"noise_seconds", 0, 3600};
inline constexpr SamplingControl kDriftSeconds{"drift_seconds", 0, 3600};

// The message for a value outside the control's range ("sigma must be in [0, 100], got -1"),
// or nullopt for one inside it.
std::optional<std::string> control_error(const SamplingControl& control, double value);

// Throws choreo::Error (BadArgument) with control_error's message.
void check_control(const SamplingControl& control, double value);

}  // namespace choreo
