#include "live/osc_layouts.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <algorithm>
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

// A joint's pose relative to its parent, in the parent's rotated frame (a Unity Transform's
// localPosition and localRotation); a root's is its world pose.
void local_pose(const LiveBody& body, const LiveFrame& f, int j, V3& p, Quat& q) {
  const int parent = body.has_rotations() ? body.parents[j] : -1;
  p = position(f, j);
  q = rotation(f, j);
  if (parent >= 0) {
    const Quat parent_inverse = rotation(f, parent).conjugate();
    p = parent_inverse * (p - position(f, parent));
    q = parent_inverse * q;
  }
  q.normalize();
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
    // AI-Toolbox's skeleton tools animate a hierarchy from the local pose.
    OscMessage pos_local{"/mocap/0/joint/pos_local", {}}, rot_local{"/mocap/0/joint/rot_local", {}};
    for (int j = 0; j < int(body.names.size()); ++j) {
      V3 p;
      Quat q;
      local_pose(body, f, j, p, q);
      for (float v : {p.x(), p.y(), p.z()}) pos_local.args.emplace_back(v);
      for (float v : {q.w(), q.x(), q.y(), q.z()}) rot_local.args.emplace_back(v);
    }
    out.push_back(std::move(pos_local));
    out.push_back(std::move(rot_local));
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
    V3 p;
    Quat q;
    local_pose(body, f, j, p, q);
    OscMessage bone{"/VMC/Ext/Bone/Pos", {body.names[j]}};
    add_pose(bone, p, q);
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

// Floats from argument `from` on; ints are taken as numbers too (some senders round).
bool floats_of(const OscMessage& m, size_t from, size_t count, float* out) {
  if (m.args.size() < from + count) return false;
  for (size_t i = 0; i < count; ++i) {
    const OscArg& a = m.args[from + i];
    if (const auto* f = std::get_if<float>(&a)) out[i] = *f;
    else if (const auto* n = std::get_if<int32_t>(&a)) out[i] = float(*n);
    else return false;
  }
  return true;
}

bool decode_aitoolbox(const LiveBody& body, const std::vector<OscMessage>& packet, LiveFrame& out,
                      std::string& error) {
  const size_t floats = body.names.size() * 3;
  for (const OscMessage& m : packet) {
    if (m.address != "/mocap/0/joint/pos_world") continue;
    out.positions.assign(floats, 0.0f);
    if (m.args.size() != floats || !floats_of(m, 0, floats, out.positions.data())) {
      error = fmt::format("{} ({} arguments, types {}): expected {} floats, x y z of the model's {} "
                          "joints",
                          m.address, m.args.size(), m.types().substr(0, 16), floats, body.names.size());
      return false;
    }
    return true;
  }
  return false;
}

// A VMC pose: s name, f px py pz, f qx qy qz qw.
bool vmc_pose(const OscMessage& m, std::string& name, V3& p, Quat& q) {
  float v[7];
  if (m.args.size() != 8 || !std::holds_alternative<std::string>(m.args[0]) || !floats_of(m, 1, 7, v))
    return false;
  name = std::get<std::string>(m.args[0]);
  p = V3(v[0], v[1], v[2]);
  q = Quat(v[6], v[3], v[4], v[5]).normalized();  // Eigen's order is w, x, y, z
  return true;
}

bool decode_vmc(const LiveBody& body, const std::vector<OscMessage>& packet, LiveFrame& out,
                std::string& error) {
  const int joints = int(body.names.size());
  std::vector<V3> p(joints, V3::Zero());
  std::vector<Quat> q(joints, Quat::Identity());
  std::vector<bool> seen(joints, false);
  V3 root_p = V3::Zero();
  Quat root_q = Quat::Identity();
  bool any_bone = false;
  for (const OscMessage& m : packet) {
    const bool bone = m.address == "/VMC/Ext/Bone/Pos";
    if (!bone && m.address != "/VMC/Ext/Root/Pos") continue;
    std::string name;
    V3 pos;
    Quat rot;
    if (!vmc_pose(m, name, pos, rot)) {
      error = fmt::format("{} (types {}): expected s name, f px py pz, f qx qy qz qw", m.address,
                          m.types());
      return false;
    }
    if (!bone) {
      root_p = pos, root_q = rot;
      continue;
    }
    any_bone = true;
    const auto it = std::find(body.names.begin(), body.names.end(), name);
    if (it == body.names.end()) continue;  // a bone the model has no joint for
    const int j = int(it - body.names.begin());
    p[j] = pos, q[j] = rot, seen[j] = true;
  }
  if (!any_bone) return false;
  std::vector<std::string> missing;
  for (int j = 0; j < joints; ++j)
    if (!seen[j]) missing.push_back("'" + body.names[j] + "'");
  if (!missing.empty()) {
    error = fmt::format("/VMC/Ext/Bone/Pos: {} of the model's {} joints missing ({}{})",
                        missing.size(), joints,
                        fmt::join(missing.begin(), missing.begin() + std::min<size_t>(missing.size(), 5), ", "),
                        missing.size() > 5 ? ", ..." : "");
    return false;
  }
  // Local to world through the parents (which come before their children), as vmc() made them.
  for (int j = 0; j < joints; ++j) {
    const int parent = body.has_rotations() ? body.parents[j] : -1;
    if (parent < 0) continue;
    p[j] = p[parent] + q[parent] * p[j];
    q[j] = q[parent] * q[j];
  }
  out.positions.resize(size_t(joints) * 3);
  out.rotations.clear();
  for (int j = 0; j < joints; ++j) {
    const V3 w = root_q * p[j] + root_p;
    for (int k = 0; k < 3; ++k) out.positions[size_t(j) * 3 + k] = w[k];
  }
  return true;
}

}  // namespace

bool decode_layout_frame(OscLayout layout, const LiveBody& body,
                         const std::vector<OscMessage>& packet, LiveFrame& out,
                         std::string& error) {
  error.clear();
  switch (layout) {
    case OscLayout::AiToolbox: return decode_aitoolbox(body, packet, out, error);
    case OscLayout::Vmc: return decode_vmc(body, packet, out, error);
    case OscLayout::Ram: break;
  }
  error = "the ram layout is not read as input";
  return false;
}

OscLayout parse_input_layout(const std::string& text) {
  if (text == "aitoolbox") return OscLayout::AiToolbox;
  if (text == "vmc") return OscLayout::Vmc;
  throw_bad_argument(fmt::format("input layout '{}': expected aitoolbox or vmc (ram is not read as input)", printable(text)));
}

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
  // AI-Toolbox's tools and RAM's openFrameworks scenes work in centimetres.
  if (layout == OscLayout::Ram || layout == OscLayout::AiToolbox) c.unit = Unit::Centimetre;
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
