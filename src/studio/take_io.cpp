#include "studio/take_io.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "export/character_export.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/presets.h"

namespace choreo::studio {

Motion decode_motion(const std::string& bytes, const std::string& name,
                     const ReadOptions& options) {
  return parse_motion(bytes, name, options);
}

nlohmann::json take_metadata(const Motion& m) {
  std::vector<Edge> edges = m.edges;
  if (edges.empty() && m.skeleton) edges = edges_from_skeleton(*m.skeleton);
  nlohmann::json edge_list = nlohmann::json::array();
  for (const auto& e : edges) edge_list.push_back({{"from", e.from}, {"to", e.to}});

  float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                 std::numeric_limits<float>::max()};
  float hi[3] = {-lo[0], -lo[1], -lo[2]};
  bool any = false;
  for (int f = 0; f < m.frames; ++f)
    for (int p = 0; p < m.points; ++p) {
      if (!m.is_valid(f, p)) continue;
      const float* v = m.at(f, p);
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
      any = true;
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], v[c]);
        hi[c] = std::max(hi[c], v[c]);
      }
    }
  if (!any) lo[0] = lo[1] = lo[2] = hi[0] = hi[1] = hi[2] = 0.0f;

  nlohmann::json j = {
      {"names", m.names},
      {"edges", edge_list},
      {"fps", m.fps},
      {"up", to_string(m.up)},
      {"unit", to_string(m.unit)},
      {"frames", m.frames},
      {"points", m.points},
      {"has_mask", m.has_mask()},
      {"missing_samples", m.missing_samples()},
      {"bounds", {{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}}},
  };
  j["parents"] = m.skeleton ? nlohmann::json(m.skeleton->parents) : nlohmann::json(nullptr);
  // The body regions the Vary and Direct panels offer for this take.
  j["regions"] = regions_of(m);
  return j;
}

std::string frames_little_endian(const Motion& m) {
  static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);
  const size_t count = size_t(m.frames) * m.points * 3;
  std::vector<float> out(m.positions.begin(), m.positions.begin() + count);
  if (m.has_mask()) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int f = 0; f < m.frames; ++f)
      for (int p = 0; p < m.points; ++p)
        if (!m.is_valid(f, p)) {
          float* v = &out[(size_t(f) * m.points + p) * 3];
          v[0] = v[1] = v[2] = nan;
        }
  }
  std::string bytes(count * 4, '\0');
  // x86 and ARM hosts are little endian; swap on the rare big-endian one.
  const uint16_t probe = 1;
  const bool little = *reinterpret_cast<const uint8_t*>(&probe) == 1;
  if (little) {
    std::memcpy(bytes.data(), out.data(), bytes.size());
  } else {
    for (size_t i = 0; i < count; ++i) {
      uint32_t u;
      std::memcpy(&u, &out[i], 4);
      for (int b = 0; b < 4; ++b) bytes[i * 4 + b] = char((u >> (8 * b)) & 0xff);
    }
  }
  return bytes;
}

ExportedFile export_motion(const Motion& motion, const std::string& format,
                           const std::string& name, const std::string& rig) {
  const Rig on = parse_rig(rig);
  const FormatInfo* info = find_format(format);
  if (!info || !info->writable())
    throw_bad_argument("export format '" + format + "': expected " +
                       format_names(FormatUse::Write));
  if (!info->fitted && rig != "source")
    throw_bad_argument("rig: applies to " + format_names(FormatUse::WriteFitted, ", ", " and ") +
                       " exports only");
  CharacterOptions o;
  o.rig = on;
  return {encode_take(motion, info->format, name, o), info->name, info->content_type};
}

nlohmann::json formats_json() {
  nlohmann::json list = nlohmann::json::array();
  for (const FormatInfo& f : formats())
    list.push_back({{"name", f.name},
                    {"extension", f.extension},
                    {"label", f.label},
                    {"content_type", f.content_type},
                    {"description", f.description},
                    {"read", f.readable()},
                    {"write", f.writable()},
                    {"fitted", f.fitted}});
  return {{"formats", list}};
}

}  // namespace choreo::studio
