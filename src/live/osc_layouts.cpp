#include "live/osc_layouts.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "motion/error.h"

namespace choreo {

namespace {

using Quat = Eigen::Quaternionf;
using V3 = Eigen::Vector3f;

V3 position(const LiveFrame& f, int j) {
  return V3(f.positions[size_t(j) * 3], f.positions[size_t(j) * 3 + 1],
            f.positions[size_t(j) * 3 + 2]);
}

Quat rotation(const LiveFrame& f, int j) {
  if (f.rotations.empty()) return Quat::Identity();
  const float* r = &f.rotations[size_t(j) * 4];
  return Quat(r[0], r[1], r[2], r[3]);  // Eigen's order is w, x, y, z
}

std::vector<OscMessage> aitoolbox(const LiveBody& body, const LiveFrame& f) {
  std::vector<OscMessage> out;
  OscMessage pos{"/mocap/0/joint/pos_world", {}};
  for (float v : f.positions) pos.args.emplace_back(v);
  out.push_back(std::move(pos));
  if (!f.rotations.empty()) {
    OscMessage rot{"/mocap/0/joint/rot_world", {}};
    for (float v : f.rotations) rot.args.emplace_back(v);
    out.push_back(std::move(rot));
  }
  return out;
}

void add_pose(OscMessage& m, const V3& p, const Quat& q) {
  for (float v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) m.args.emplace_back(v);
}

// VMC bones are local, as a Unity Transform's localPosition and localRotation: relative to the
// parent joint, in the parent's rotated frame. Without a skeleton every joint is its own bone at
// its world position with no rotation.
std::vector<OscMessage> vmc(const LiveBody& body, const LiveFrame& f, double seconds) {
  std::vector<OscMessage> out;
  OscMessage root{"/VMC/Ext/Root/Pos", {std::string("root")}};
  add_pose(root, V3::Zero(), Quat::Identity());
  out.push_back(std::move(root));
  const int joints = int(body.names.size());
  for (int j = 0; j < joints; ++j) {
    const int parent = body.has_rotations() ? body.parents[j] : -1;
    V3 p = position(f, j);
    Quat q = rotation(f, j);
    if (parent >= 0) {
      const Quat parent_inverse = rotation(f, parent).conjugate();
      p = parent_inverse * (p - position(f, parent));
      q = parent_inverse * q;
    }
    OscMessage bone{"/VMC/Ext/Bone/Pos", {body.names[j]}};
    add_pose(bone, p, q.normalized());
    out.push_back(std::move(bone));
  }
  out.push_back({"/VMC/Ext/OK", {int32_t(1)}});
  out.push_back({"/VMC/Ext/T", {float(seconds)}});
  return out;
}

std::vector<OscMessage> ram(const LiveBody& body, const LiveFrame& f, double seconds,
                            const std::string& actor) {
  const int joints = int(body.names.size());
  OscMessage m{"/ram/skeleton", {actor, int32_t(joints)}};
  for (int j = 0; j < joints; ++j) {
    m.args.emplace_back(body.names[j]);
    const V3 p = position(f, j);
    for (float v : {p.x(), p.y(), p.z()}) m.args.emplace_back(v);
    // openFrameworks' ofQuaternion(angle, axis), which RAM builds from these, takes degrees.
    const Eigen::AngleAxisf aa(rotation(f, j));
    const V3 axis = aa.angle() > 1e-6f ? aa.axis() : V3::UnitY();
    for (float v : {aa.angle() * float(180.0 / M_PI), axis.x(), axis.y(), axis.z()})
      m.args.emplace_back(v);
  }
  m.args.emplace_back(float(seconds));
  return {m};
}

}  // namespace

OscLayout parse_osc_layout(const std::string& text) {
  if (text == "aitoolbox") return OscLayout::AiToolbox;
  if (text == "vmc") return OscLayout::Vmc;
  if (text == "ram") return OscLayout::Ram;
  throw_bad_argument(fmt::format("layout '{}': expected aitoolbox, vmc or ram", printable(text)));
}

const char* to_string(OscLayout layout) {
  switch (layout) {
    case OscLayout::AiToolbox: return "aitoolbox";
    case OscLayout::Vmc: return "vmc";
    case OscLayout::Ram: return "ram";
  }
  return "?";
}

ReceiverConvention default_convention(OscLayout layout) {
  ReceiverConvention c;
  if (layout == OscLayout::Vmc) c.left_handed = true;
  if (layout == OscLayout::Ram) c.unit = Unit::Centimetre;
  return c;
}

std::vector<OscMessage> layout_messages(OscLayout layout, const LiveBody& body,
                                        const LiveFrame& frame, double seconds,
                                        const std::string& actor) {
  switch (layout) {
    case OscLayout::AiToolbox: return aitoolbox(body, frame);
    case OscLayout::Vmc: return vmc(body, frame, seconds);
    case OscLayout::Ram: return ram(body, frame, seconds, actor);
  }
  return {};
}

}  // namespace choreo
