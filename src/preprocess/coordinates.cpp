#include "preprocess/coordinates.h"

#include <string>

#include "motion/error.h"

namespace choreo {

namespace {

void rotate_y_to_z(float* p) {  // (x, y, z) -> (x, -z, y)
  const float y = p[1], z = p[2];
  p[1] = -z;
  p[2] = y;
}

void rotate_z_to_y(float* p) {  // (x, y, z) -> (x, z, -y)
  const float y = p[1], z = p[2];
  p[1] = z;
  p[2] = -y;
}

}  // namespace

void convert_up_axis(Motion& m, UpAxis up) {
  if (m.up == up) return;
  auto rotate = up == UpAxis::Z ? rotate_y_to_z : rotate_z_to_y;
  for (size_t i = 0; i + 2 < m.positions.size(); i += 3) rotate(&m.positions[i]);
  if (m.skeleton)
    for (Vec3& o : m.skeleton->offsets) rotate(o.data());
  m.up = up;
}

void convert_unit(Motion& m, Unit to) {
  if (m.unit == Unit::Unknown)
    throw_bad_argument(std::string("cannot convert to ") + to_string(to) +
                       ": the motion's unit is unknown (give the source unit explicitly)");
  if (to == Unit::Unknown)
    throw_bad_argument(std::string("cannot convert from ") + to_string(m.unit) +
                       " to an unknown unit: expected mm, cm or m");
  if (m.unit == to) return;
  const double factor = millimetres_per_unit(m.unit) / millimetres_per_unit(to);
  for (float& v : m.positions) v = float(v * factor);
  if (m.skeleton)
    for (Vec3& o : m.skeleton->offsets)
      for (float& v : o) v = float(v * factor);
  m.unit = to;
}

}  // namespace choreo
