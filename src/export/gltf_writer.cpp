#include "export/gltf_writer.h"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "export/rotation.h"
#include "motion/error.h"

namespace choreo {

namespace {

using json = nlohmann::json;

constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr double kRadians = M_PI / 180.0;

// The binary chunk and the JSON that describes its pieces.
struct Buffer {
  std::string bytes;
  json views = json::array();
  json accessors = json::array();

  int view(const void* data, size_t size, int target) {
    while (bytes.size() % 4) bytes.push_back('\0');
    json v = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", size}};
    if (target) v["target"] = target;
    bytes.append(static_cast<const char*>(data), size);
    views.push_back(v);
    return int(views.size()) - 1;
  }
  // Floats grouped `width` at a time (1 SCALAR, 3 VEC3, 4 VEC4, 16 MAT4); min/max written where
  // the format asks for them (animation times, vertex positions).
  int floats(const std::vector<float>& v, int width, int target, bool bounds) {
    static const char* types[] = {"", "SCALAR", "", "VEC3", "VEC4"};
    const int view_index = view(v.data(), v.size() * sizeof(float), target);
    json a = {{"bufferView", view_index}, {"componentType", kFloat},
              {"count", v.size() / width}, {"type", width == 16 ? "MAT4" : types[width]}};
    if (bounds) {
      std::vector<float> lo(width, INFINITY), hi(width, -INFINITY);
      for (size_t i = 0; i < v.size(); ++i)
        lo[i % width] = std::min(lo[i % width], v[i]), hi[i % width] = std::max(hi[i % width], v[i]);
      a["min"] = lo, a["max"] = hi;
    }
    accessors.push_back(a);
    return int(accessors.size()) - 1;
  }
  template <typename T>
  int integers(const std::vector<T>& v, int component, const char* type, int count, int target) {
    const int view_index = view(v.data(), v.size() * sizeof(T), target);
    accessors.push_back({{"bufferView", view_index}, {"componentType", component},
                         {"count", count}, {"type", type}});
    return int(accessors.size()) - 1;
  }
};

// The figure: capsules in the bind pose (world coordinates), each bound to one joint.
struct Figure {
  std::vector<float> positions, normals, weights;
  std::vector<uint16_t> joints;
  std::vector<uint32_t> indices;

  void capsule(const Vec3d& a, const Vec3d& b, double radius, int joint) {
    constexpr int kAround = 12, kCap = 4;  // segments around; rings per hemisphere
    Vec3d axis = b - a;
    const double length = axis.norm();
    axis = length > 1e-9 ? Vec3d(axis / length) : Vec3d::UnitY();
    const Vec3d helper = std::abs(axis.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitZ();
    const Vec3d u = axis.cross(helper).normalized(), v = axis.cross(u);
    const uint32_t first = uint32_t(positions.size() / 3);
    auto vertex = [&](const Vec3d& centre, const Vec3d& normal) {
      const Vec3d p = centre + radius * normal;
      for (int k = 0; k < 3; ++k) positions.push_back(float(p[k])), normals.push_back(float(normal[k]));
      for (uint16_t j : {uint16_t(joint), uint16_t(0), uint16_t(0), uint16_t(0)}) joints.push_back(j);
      for (float w : {1.0f, 0.0f, 0.0f, 0.0f}) weights.push_back(w);
    };
    vertex(a, -axis);  // bottom pole
    // Rings from the bottom hemisphere's first latitude to the top's last; the equators of the
    // two hemispheres are the cylinder's ends.
    int rings = 0;
    for (int half = 0; half < 2; ++half)
      for (int i = half == 0 ? 1 : 0; i <= (half == 0 ? kCap : kCap - 1); ++i) {
        const double phi = (half == 0 ? -M_PI / 2 : 0.0) + M_PI / 2 * double(i) / kCap;
        const Vec3d& centre = half == 0 ? a : b;
        for (int k = 0; k < kAround; ++k) {
          const double theta = 2 * M_PI * k / kAround;
          vertex(centre, std::cos(phi) * (std::cos(theta) * u + std::sin(theta) * v) +
                             std::sin(phi) * axis);
        }
        ++rings;
      }
    vertex(b, axis);  // top pole
    const uint32_t top = first + 1 + uint32_t(rings * kAround);
    auto ring = [&](int r, int k) { return first + 1 + uint32_t(r * kAround + (k % kAround)); };
    for (int k = 0; k < kAround; ++k) {
      indices.insert(indices.end(), {first, ring(0, k + 1), ring(0, k)});
      indices.insert(indices.end(), {top, ring(rings - 1, k), ring(rings - 1, k + 1)});
    }
    for (int r = 0; r + 1 < rings; ++r)
      for (int k = 0; k < kAround; ++k) {
        indices.insert(indices.end(), {ring(r, k), ring(r, k + 1), ring(r + 1, k + 1)});
        indices.insert(indices.end(), {ring(r, k), ring(r + 1, k + 1), ring(r + 1, k)});
      }
  }
};

std::string lower(const std::string& name) {
  std::string out;
  for (char c : name) out += char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool is_head(const std::string& name) {
  const std::string n = lower(name);
  return n.find("head") != std::string::npos && n.find("end") == std::string::npos;
}

// The trunk is drawn thicker than the limbs (the capture's and the rigs' words for it).
bool is_trunk(const std::string& name) {
  const std::string n = lower(name);
  for (const char* w : {"hip", "pelvis", "spine", "chest", "abdomen", "back", "torso"})
    if (n.find(w) != std::string::npos) return true;
  return false;
}

void check_finite(double v, const std::string& what) {
  if (!std::isfinite(v)) throw_bad_argument("glTF: " + what + " is not finite");
}

}  // namespace

std::string format_glb(const BvhTake& take, const GlbOptions& options) {
  const int n = int(take.joints.size());
  if (n == 0) throw_bad_argument("glTF: the take has no joints");
  if (take.frames < 1) throw_bad_argument("glTF: the take has no frames");
  if (!(take.frame_time > 0)) throw_bad_argument("glTF: the frame time must be positive");
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent >= i)
      throw_bad_argument("glTF: joint '" + take.joints[i].name + "' comes before its parent");
  const int channels = channel_count(take);
  if (take.values.size() != size_t(take.frames) * channels)
    throw_bad_argument("glTF: the take's values do not fill its frames");
  for (double v : take.values) check_finite(v, "a channel value");
  const std::vector<int> first = channel_offsets(take);

  std::vector<std::vector<int>> children(n);
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent >= 0) children[take.joints[i].parent].push_back(i);

  // Per frame: every joint's local rotation (quaternion, on the same side as the previous
  // frame's so that linear interpolation takes the short way) and translation.
  std::vector<std::vector<float>> rotation(n), translation(n);
  for (int i = 0; i < n; ++i) {
    const BvhJoint& j = take.joints[i];
    Eigen::Quaterniond previous(1, 0, 0, 0);
    for (int f = 0; f < take.frames; ++f) {
      const double* v = &take.values[size_t(f) * channels + first[i]];
      if (j.translation) {
        for (int k = 0; k < 3; ++k) translation[i].push_back(float(v[k]));
        v += 3;
      }
      Eigen::Quaterniond q(euler_to_matrix(j.rotation_order,
                                           Vec3d(v[0], v[1], v[2]) * kRadians));
      q.normalize();
      if (q.dot(previous) < 0) q.coeffs() = -q.coeffs();
      previous = q;
      for (double c : {q.x(), q.y(), q.z(), q.w()}) rotation[i].push_back(float(c));
    }
  }

  // The rest (bind) pose: offsets, the root where the take begins, every rotation identity.
  std::vector<Vec3d> rest_local(n), bind(n);
  for (int i = 0; i < n; ++i) {
    const BvhJoint& j = take.joints[i];
    rest_local[i] = Vec3d(j.offset[0], j.offset[1], j.offset[2]);
    if (j.translation)
      rest_local[i] = Vec3d(translation[i][0], translation[i][1], translation[i][2]);
    for (int k = 0; k < 3; ++k) check_finite(rest_local[i][k], "joint '" + j.name + "''s offset");
    bind[i] = j.parent >= 0 ? Vec3d(bind[j.parent] + rest_local[i]) : rest_local[i];
  }

  Buffer buffer;
  json nodes = json::array();
  for (int i = 0; i < n; ++i) {
    json node = {{"name", take.joints[i].name},
                 {"translation", {rest_local[i][0], rest_local[i][1], rest_local[i][2]}}};
    nodes.push_back(node);
  }
  // End Sites: leaf nodes, so a viewer shows where the head, hands and toes end.
  std::vector<Vec3d> end_of(n);
  std::vector<bool> has_end(n, false);
  for (int i = 0; i < n; ++i) {
    const BvhJoint& j = take.joints[i];
    if (!children[i].empty()) continue;
    const Vec3d e(j.end_site[0], j.end_site[1], j.end_site[2]);
    has_end[i] = true;
    end_of[i] = bind[i] + e;
    children[i].push_back(int(nodes.size()));
    nodes.push_back({{"name", j.name + "_end"}, {"translation", {e[0], e[1], e[2]}}});
  }
  for (int i = 0; i < n; ++i)
    if (!children[i].empty()) nodes[i]["children"] = children[i];
  json scene_nodes = json::array();
  for (int i = 0; i < n; ++i)
    if (take.joints[i].parent < 0) scene_nodes.push_back(i);

  json doc = {{"asset", {{"version", "2.0"}, {"generator", options.generator}}},
              {"scene", 0}};

  // The animation.
  std::vector<float> times(take.frames);
  for (int f = 0; f < take.frames; ++f) times[f] = float(f * take.frame_time);
  const int time_accessor = buffer.floats(times, 1, 0, true);
  json samplers = json::array(), targets = json::array();
  auto channel = [&](int node, const std::vector<float>& values, int width, const char* path) {
    samplers.push_back({{"input", time_accessor}, {"output", buffer.floats(values, width, 0, false)},
                        {"interpolation", "LINEAR"}});
    targets.push_back({{"sampler", int(samplers.size()) - 1}, {"target", {{"node", node}, {"path", path}}}});
  };
  for (int i = 0; i < n; ++i) {
    if (take.joints[i].translation) channel(i, translation[i], 3, "translation");
    channel(i, rotation[i], 4, "rotation");
  }
  doc["animations"] = json::array({{{"name", options.animation}, {"samplers", samplers},
                                    {"channels", targets}}});

  if (options.mesh) {
    // Sizes from the body: the figure is drawn for a human of the skeleton's height.
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < n; ++i) {
      lo = std::min({lo, bind[i].y(), has_end[i] ? end_of[i].y() : INFINITY});
      hi = std::max({hi, bind[i].y(), has_end[i] ? end_of[i].y() : -INFINITY});
    }
    const double height = std::max(hi - lo, 1e-3);
    Figure figure;
    for (int i = 0; i < n; ++i) {
      const bool head = is_head(take.joints[i].name);
      bool drawn = false;
      for (int c : children[i]) {
        // A joint that moves freely under its parent (Bandai-Namco's Hips under the floor point
        // joint_Root) hangs from no bone.
        if (c < n && take.joints[c].translation) continue;
        const Vec3d e = c < n ? bind[c] : end_of[i];
        const double length = (e - bind[i]).norm();
        if (length < 0.02 * height) continue;
        const double r = head ? 0.055 * height
                         : is_trunk(take.joints[i].name)
                             ? 0.045 * height
                             : std::clamp(0.16 * length, 0.012 * height, 0.035 * height);
        figure.capsule(bind[i], e, r, i);
        drawn = true;
      }
      // A head whose End Site sits on it (Bandai-Namco's): a head above it, along the neck.
      const int parent = take.joints[i].parent;
      if (head && !drawn && parent >= 0) {
        const Vec3d up = (bind[i] - bind[parent]).normalized();
        figure.capsule(bind[i] + up * 0.04 * height, bind[i] + up * 0.09 * height, 0.055 * height, i);
      }
    }
    if (!figure.indices.empty()) {
      const int vertex_count = int(figure.positions.size() / 3);
      json attributes = {
          {"POSITION", buffer.floats(figure.positions, 3, kArrayBuffer, true)},
          {"NORMAL", buffer.floats(figure.normals, 3, kArrayBuffer, false)},
          {"JOINTS_0", buffer.integers(figure.joints, kUnsignedShort, "VEC4", vertex_count, kArrayBuffer)},
          {"WEIGHTS_0", buffer.floats(figure.weights, 4, kArrayBuffer, false)}};
      const int index_accessor = buffer.integers(figure.indices, kUnsignedInt, "SCALAR",
                                                 int(figure.indices.size()), kElementArrayBuffer);
      doc["meshes"] = json::array({{{"name", "figure"},
                                    {"primitives", json::array({{{"attributes", attributes},
                                                                 {"indices", index_accessor},
                                                                 {"material", 0}}})}}});
      doc["materials"] = json::array(
          {{{"name", "figure"},
            {"pbrMetallicRoughness",
             {{"baseColorFactor", {0.80, 0.74, 0.68, 1.0}}, {"metallicFactor", 0.0},
              {"roughnessFactor", 0.8}}}}});
      // Inverse bind matrices: the bind pose turns nothing, so each is a translation back.
      std::vector<float> inverse_bind;
      for (int i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r)
            inverse_bind.push_back(c == r ? 1.0f : (c == 3 && r < 3 ? float(-bind[i][r]) : 0.0f));
      std::vector<int> joint_nodes(n);
      for (int i = 0; i < n; ++i) joint_nodes[i] = i;
      doc["skins"] = json::array({{{"name", "skeleton"},
                                   {"joints", joint_nodes},
                                   {"skeleton", int(scene_nodes[0])},
                                   {"inverseBindMatrices", buffer.floats(inverse_bind, 16, 0, false)}}});
      // A skinned mesh's node sits at the scene's root: the skin, not the node, places it.
      scene_nodes.push_back(int(nodes.size()));
      nodes.push_back({{"name", "figure"}, {"mesh", 0}, {"skin", 0}});
    }
  }
  doc["nodes"] = nodes;
  doc["scenes"] = json::array({{{"name", "choreo"}, {"nodes", scene_nodes}}});
  doc["bufferViews"] = buffer.views;
  doc["accessors"] = buffer.accessors;
  while (buffer.bytes.size() % 4) buffer.bytes.push_back('\0');
  doc["buffers"] = json::array({{{"byteLength", buffer.bytes.size()}}});

  std::string text = doc.dump();
  while (text.size() % 4) text.push_back(' ');
  auto u32 = [](std::string& s, uint32_t v) {
    char b[4];
    std::memcpy(b, &v, 4);  // GLB is little-endian, as every machine choreo builds on
    s.append(b, 4);
  };
  std::string glb;
  u32(glb, 0x46546C67);  // "glTF"
  u32(glb, 2);
  u32(glb, uint32_t(12 + 8 + text.size() + 8 + buffer.bytes.size()));
  u32(glb, uint32_t(text.size()));
  u32(glb, 0x4E4F534A);  // "JSON"
  glb += text;
  u32(glb, uint32_t(buffer.bytes.size()));
  u32(glb, 0x004E4942);  // "BIN\0"
  glb += buffer.bytes;
  return glb;
}

}  // namespace choreo
