#include "generate/sampling_controls.h"

#include <fmt/format.h>

#include "motion/error.h"

namespace choreo {

std::optional<std::string> control_error(const SamplingControl& c, double value) {
  if (value >= c.min && value <= c.max) return std::nullopt;  // NaN fails both
  return fmt::format("{} must be in [{:g}, {:g}], got {:g}", c.name, c.min, c.max, value);
}

void check_control(const SamplingControl& c, double value) {
  if (std::optional<std::string> why = control_error(c, value)) throw_bad_argument(*why);
}

}  // namespace choreo
