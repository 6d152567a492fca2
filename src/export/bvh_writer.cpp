#include "export/bvh_writer.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>

#include "export/rotation.h"
#include "motion/error.h"

namespace choreo {

namespace {

// Fixed 6 decimals with trailing zeros dropped: exact enough for mm-level round trips (1e-6
// of a unit, 1e-6 degree), short enough that a long take stays small.
void append_number(std::string& out, double v) {
  if (std::abs(v) < 5e-7) v = 0.0;  // no "-0"
  std::string s = fmt::format("{:.6f}", v);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  out += s;
}

std::string indent(int depth) { return std::string(size_t(depth) * 2, ' '); }

}  // namespace

int channel_count(const BvhTake& take) {
  int n = 0;
  for (const BvhJoint& j : take.joints) n += j.translation ? 6 : 3;
  return n;
}

std::vector<int> channel_offsets(const BvhTake& take) {
  std::vector<int> out;
  int n = 0;
  for (const BvhJoint& j : take.joints) out.push_back(n), n += j.translation ? 6 : 3;
  return out;
}

std::vector<int> bvh_write_order(const BvhTake& take) {
  const int n = int(take.joints.size());
  std::vector<std::vector<int>> children(n);
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent >= 0) children[take.joints[i].parent].push_back(i);
  std::vector<int> order;
  std::function<void(int)> visit = [&](int j) {
    order.push_back(j);
    for (int c : children[j]) visit(c);
  };
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent < 0) visit(i);
  return order;
}

std::string format_bvh(const BvhTake& take) {
  const int n = int(take.joints.size());
  if (n == 0) throw_bad_argument("BVH export: the skeleton has no joints");
  for (int i = 0; i < n; ++i) {
    const BvhJoint& j = take.joints[i];
    if (j.name.empty() || j.name.find_first_of(" \t\r\n{}") != std::string::npos)
      throw_bad_argument("BVH export: joint name '" + j.name +
                         "' is empty or holds whitespace or braces");
    if (!is_rotation_order(j.rotation_order))
      throw_bad_argument("BVH export: joint " + j.name + ": rotation order '" + j.rotation_order +
                         "' is not one of XYZ XZY YXZ YZX ZXY ZYX");
    if (j.parent >= i) throw_bad_argument("BVH export: joint " + j.name + " comes before its parent");
  }
  const int channels = channel_count(take);
  if (take.values.size() != size_t(take.frames) * channels)
    throw_bad_argument(fmt::format("BVH export: {} values for {} frames of {} channels",
                                   take.values.size(), take.frames, channels));
  for (size_t k = 0; k < take.values.size(); ++k)
    if (!std::isfinite(take.values[k]))
      throw_bad_argument(fmt::format("BVH export: value {} of frame {} is not finite",
                                     k % channels, k / channels));

  std::vector<std::vector<int>> children(n);
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent >= 0) children[take.joints[i].parent].push_back(i);

  std::string out = "HIERARCHY\n";
  std::function<void(int, int)> write_joint = [&](int i, int depth) {
    const BvhJoint& j = take.joints[i];
    out += indent(depth) + (j.parent < 0 ? "ROOT " : "JOINT ") + j.name + "\n";
    out += indent(depth) + "{\n";
    out += indent(depth + 1) + "OFFSET ";
    for (int k = 0; k < 3; ++k) append_number(out, j.offset[k]), out += k < 2 ? " " : "\n";
    out += indent(depth + 1) + (j.translation ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3");
    for (char axis : j.rotation_order) out += std::string(" ") + axis + "rotation";
    out += "\n";
    for (int c : children[i]) write_joint(c, depth + 1);
    if (children[i].empty()) {
      out += indent(depth + 1) + "End Site\n" + indent(depth + 1) + "{\n";
      out += indent(depth + 2) + "OFFSET ";
      for (int k = 0; k < 3; ++k) append_number(out, j.end_site[k]), out += k < 2 ? " " : "\n";
      out += indent(depth + 1) + "}\n";
    }
    out += indent(depth) + "}\n";
  };
  const std::vector<int> order = bvh_write_order(take);
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent < 0) write_joint(i, 0);

  out += "MOTION\n";
  out += fmt::format("Frames: {}\n", take.frames);
  out += "Frame Time: ";
  out += fmt::format("{:.8f}\n", take.frame_time);
  const std::vector<int> first = channel_offsets(take);
  for (int f = 0; f < take.frames; ++f) {
    const double* row = &take.values[size_t(f) * channels];
    bool lead = true;
    for (int j : order) {
      const int count = take.joints[j].translation ? 6 : 3;
      for (int k = 0; k < count; ++k) {
        if (!lead) out += ' ';
        lead = false;
        append_number(out, row[first[j] + k]);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace choreo
