// BVH reader: the HIERARCHY becomes a joint table with per-joint channel index tables; the MOTION
// lines are then parsed straight into forward kinematics, one frame at a time, so no per-token
// strings are built and nothing is parsed twice. This is the ingest hot path (docs/benchmarks.md).
#include "motion/bvh.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/limits.h"

namespace choreo {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr size_t kMaxTokenInMessage = 40;

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
bool is_inline_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// "'token'" for messages, or "end of file" for the empty token; long tokens are cut.
std::string describe(std::string_view token) {
  if (token.empty()) return "end of file";
  if (token.size() > kMaxTokenInMessage)
    return "'" + printable(token.substr(0, kMaxTokenInMessage)) + "...'";
  return "'" + printable(token) + "'";
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// A whole-token number; BVH writers sometimes emit a leading '+', which from_chars rejects.
bool parse_number(std::string_view token, double& value) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && ptr == last && first != last && std::isfinite(value);
}

bool parse_count(std::string_view token, int& value) {
  const char* last = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), last, value);
  return ec == std::errc() && ptr == last && !token.empty() && value >= 0;
}

// The frame-line number parser. Mocap writers print short decimals ("-0.53398", "1.87007e-05"):
// when the digits fit in 53 bits and the power of ten is at most 1e22, both are exact doubles and
// one IEEE multiply or divide gives the correctly rounded value (Clinger's fast path), identical
// to std::from_chars, which handles everything else. Returns nullptr when no number starts at p.
[[gnu::always_inline]] inline const char* parse_frame_number(const char* p, const char* end,
                                                          double& value) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* q = p;
  const bool negative = q < end && *q == '-';
  if (q < end && (*q == '-' || *q == '+')) ++q;
  uint64_t mantissa = 0;  // cannot wrap: at most 19 digits take the fast path
  int exponent = 0;
  const char* digits_begin = q;
  while (q < end && unsigned(*q - '0') < 10) {
    mantissa = mantissa * 10 + unsigned(*q - '0');
    ++q;
  }
  size_t integer_part = size_t(q - digits_begin);
  size_t fraction_part = 0;
  if (q < end && *q == '.') {
    ++q;
    const char* fraction_begin = q;
    while (q < end && unsigned(*q - '0') < 10) {
      mantissa = mantissa * 10 + unsigned(*q - '0');
      ++q;
    }
    fraction_part = size_t(q - fraction_begin);
    exponent = -int(fraction_part);
  }
  const size_t digits = integer_part + fraction_part;
  bool fast = digits > 0 && digits <= 19;
  if (fast && q < end && (*q == 'e' || *q == 'E')) {
    const char* e = q + 1;
    const bool e_negative = e < end && *e == '-';
    if (e < end && (*e == '-' || *e == '+')) ++e;
    int e_value = 0, e_digits = 0;
    while (e < end && unsigned(*e - '0') < 10 && e_digits < 6) {
      e_value = e_value * 10 + (*e - '0');
      ++e;
      ++e_digits;
    }
    fast = e_digits > 0 && e_digits < 6;
    exponent += e_negative ? -e_value : e_value;
    q = e;
  }
  if (fast && mantissa <= (uint64_t(1) << 53) && exponent >= -22 && exponent <= 22) {
    double v = double(mantissa);
    v = exponent < 0 ? v / kPow10[-exponent] : v * kPow10[exponent];
    value = negative ? -v : v;
    return q;
  }
  const char* first = p < end && *p == '+' ? p + 1 : p;
  auto [ptr, ec] = std::from_chars(first, end, value);
  if (ec != std::errc() || !std::isfinite(value)) return nullptr;
  return ptr;
}

// sin and cos of an angle in degrees. The reduction to [-45, 45] degrees is done in degrees, so
// it is exact for the multi-turn root angles some takes carry, and the Taylor polynomials of
// degree 11/12 on [-pi/4, pi/4] err by under 1e-11, far below the float32 positions they feed.
// Replaces libm's sincos, which was a fifth of the ingest time.
void sincos_degrees(double degrees, double& s, double& c) {
  // A hostile 1e300 would overflow the int64 quadrant below and leave r huge (NaN positions);
  // fmod is exact, and no real angle is this large, so the fast path never pays for it.
  if (!(std::abs(degrees) < 1e15)) degrees = std::fmod(degrees, 360.0);
  const double turns = degrees * (1.0 / 90.0);
  // Rounded by an inline cast (nearbyint is a libm call); |turns| < 1.2e13 here, so it is exact.
  const double quadrant = double(int64_t(turns + (turns < 0 ? -0.5 : 0.5)));
  const double r = (degrees - quadrant * 90.0) * kDegToRad;
  const double r2 = r * r;
  const double sr =
      r * (1 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 + r2 * (-1.0 / 39916800))))));
  const double cr =
      1 + r2 * (-1.0 / 2 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600))))));
  switch (int64_t(quadrant) & 3) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

// Whitespace-separated tokens of the hierarchy, with the line each one starts on.
class Cursor {
 public:
  explicit Cursor(std::string_view text) : text_(text) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
  }

  std::string_view next() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    token_line_ = line_;
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  // The rest of the current line, trimmed; the newline itself is left for next().
  std::string_view rest_of_line() {
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    return trim(text_.substr(start, pos_ - start));
  }

  size_t token_line() const { return token_line_; }
  size_t line() const { return line_; }
  size_t pos() const { return pos_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t line_ = 1;
  size_t token_line_ = 1;
};

enum Axis { kX = 0, kY = 1, kZ = 2 };

struct Joint {
  std::string name;
  int parent = -1;
  bool end_site = false;
  size_t line = 0;            // where the joint was opened, for brace errors
  double offset[3] = {0, 0, 0};
  int position_index[3] = {-1, -1, -1};  // frame column per axis, -1 = take the OFFSET
  int rotations = 0;
  int rotation_axis[3] = {0, 0, 0};      // in channel order
  int rotation_index[3] = {0, 0, 0};
  JointChannels channels;
};

struct Hierarchy {
  std::vector<Joint> joints;  // file order, End Sites included; parents come first
  int channel_count = 0;      // numbers per frame line
};

class HierarchyParser {
 public:
  HierarchyParser(Cursor& cursor, const std::string& name) : in_(cursor), name_(name) {}

  [[noreturn]] void fail(size_t line, const std::string& message) {
    throw_at_line(name_, line, message);
  }

  // Reads from "HIERARCHY" through "MOTION" (consumed).
  Hierarchy parse() {
    std::string_view tok = in_.next();
    if (tok != "HIERARCHY") fail(in_.token_line(), "expected 'HIERARCHY', got " + describe(tok));
    tok = in_.next();
    if (tok != "ROOT") fail(in_.token_line(), "expected 'ROOT' after 'HIERARCHY', got " + describe(tok));
    while (tok == "ROOT") {
      parse_root();
      tok = in_.next();
    }
    if (tok == "}") fail(in_.token_line(), "unbalanced '}': no joint is open");
    if (tok != "MOTION")
      fail(in_.token_line(), "expected 'MOTION' after the hierarchy, got " + describe(tok));
    if (h_.channel_count == 0)
      fail(in_.token_line(), "the hierarchy declares no CHANNELS, so the frames carry no motion");
    return std::move(h_);
  }

 private:
  int open_joint(int parent, bool end_site, std::string name) {
    const size_t line = in_.token_line();
    if (name.empty()) fail(line, "expected a joint name after " +
                                     std::string(parent < 0 ? "'ROOT'" : "'JOINT'"));
    std::string_view tok = in_.next();
    if (tok != "{")
      fail(in_.token_line(), "expected '{' after '" +
                                 (end_site ? std::string("End Site")
                                           : (parent < 0 ? "ROOT " : "JOINT ") + printable(name)) +
                                 "', got " + describe(tok));
    if (h_.joints.size() >= kMaxPoints)
      fail(line, "more than " + std::to_string(kMaxPoints) + " joints and End Sites (choreo's limit)");
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.end_site = end_site;
    j.line = line;
    h_.joints.push_back(std::move(j));
    return int(h_.joints.size()) - 1;
  }

  // ROOT was just read; reads the root's block and all its descendants. Iterative so that a
  // deeply nested (or hostile) file cannot overflow the stack.
  void parse_root() {
    std::vector<int> open;
    open.push_back(open_joint(-1, false, std::string(in_.rest_of_line())));
    while (!open.empty()) {
      if (open.size() > kMaxBvhDepth)
        fail(in_.token_line(), "joints nest deeper than " + std::to_string(kMaxBvhDepth) +
                                   " levels (choreo's limit)");
      const int current = open.back();
      std::string_view tok = in_.next();
      const size_t line = in_.token_line();
      if (tok == "OFFSET") {
        read_offset(h_.joints[current]);
      } else if (tok == "CHANNELS") {
        if (h_.joints[current].end_site) fail(line, "an End Site cannot have CHANNELS");
        read_channels(h_.joints[current]);
      } else if (tok == "JOINT") {
        if (h_.joints[current].end_site) fail(line, "an End Site cannot have child joints");
        open.push_back(open_joint(current, false, std::string(in_.rest_of_line())));
      } else if (tok == "End") {
        std::string_view site = in_.next();
        if (site != "Site") fail(in_.token_line(), "expected 'Site' after 'End', got " + describe(site));
        if (h_.joints[current].end_site) fail(line, "an End Site cannot have an End Site");
        open.push_back(open_joint(current, true, h_.joints[current].name + "_end"));
      } else if (tok == "}") {
        open.pop_back();
      } else {
        const Joint& j = h_.joints[current];
        const std::string what =
            j.end_site ? "the End Site of '" + printable(h_.joints[j.parent].name) + "'"
                       : "joint '" + printable(j.name) + "'";
        if (tok.empty() || tok == "MOTION" || tok == "ROOT")
          fail(line, "expected '}' to close " + what + " (opened on line " +
                         std::to_string(j.line) + "), got " + describe(tok));
        fail(line, "unexpected " + describe(tok) + " in " + what +
                       ", expected OFFSET, CHANNELS, JOINT, End Site or '}'");
      }
    }
  }

  void read_offset(Joint& j) {
    for (double& v : j.offset) {
      std::string_view tok = in_.next();
      if (!parse_number(tok, v))
        fail(in_.token_line(), "expected 3 numbers after OFFSET, got " + describe(tok));
    }
  }

  void read_channels(Joint& j) {
    const size_t line = in_.token_line();
    if (!j.channels.names.empty())
      fail(line, "joint '" + printable(j.name) + "' has a second CHANNELS line");
    std::string_view tok = in_.next();
    int declared = 0;
    if (in_.token_line() != line || !parse_count(tok, declared))
      fail(line, "expected a channel count after CHANNELS, got " + describe(tok));
    std::string_view rest = in_.rest_of_line();
    std::vector<std::string_view> listed;
    while (!rest.empty()) {
      size_t end = 0;
      while (end < rest.size() && !is_space(rest[end])) ++end;
      listed.push_back(rest.substr(0, end));
      rest = trim(rest.substr(end));
    }
    if (int(listed.size()) != declared)
      fail(line, "CHANNELS declares " + std::to_string(declared) + " channels but lists " +
                     std::to_string(listed.size()));
    for (std::string_view c : listed) {
      const bool position = c.size() == 9 && c.substr(1) == "position";
      const bool rotation = c.size() == 9 && c.substr(1) == "rotation";
      const int axis = c.empty() ? -1 : c[0] == 'X' ? kX : c[0] == 'Y' ? kY : c[0] == 'Z' ? kZ : -1;
      if (!(position || rotation) || axis < 0)
        fail(line, "unknown channel " + describe(c) +
                       ", expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation");
      if (std::find(j.channels.names.begin(), j.channels.names.end(), c) != j.channels.names.end())
        fail(line, "channel '" + std::string(c) + "' is listed twice");
      const int column = h_.channel_count++;
      if (position) {
        j.position_index[axis] = column;
        j.channels.has_translation = true;
      } else {
        j.rotation_axis[j.rotations] = axis;
        j.rotation_index[j.rotations] = column;
        ++j.rotations;
        j.channels.rotation_order += c[0];
      }
      j.channels.names.emplace_back(c);
    }
  }

  Cursor& in_;
  const std::string& name_;
  Hierarchy h_;
};

// The compact per-joint table the frame loop walks; only the joints that are computed.
struct FkJoint {
  int parent;  // index into the FkJoint table, -1 for a root
  double offset[3];
  int position_index[3];
  int rotations;
  int rotation_index[3];
  // Right-multiplying by a rotation about X mixes columns Y,Z; about Y: Z,X; about Z: X,Y.
  int rotation_columns[3][2];
};

// A rigid transform: rotation stored by columns (r[col][row]) so that right-multiplying by an
// axis rotation touches two columns only; t is the translation.
struct Transform {
  double r[3][3];
  double t[3];
};

// Frame rate from Frame Time: writers print 1/30 as 0.0333333 and 1/120 as 0.008333, so a rate
// within 0.05 % of an integer is that integer (29.97 stays 29.97).
float fps_from_frame_time(double frame_time) {
  const double rate = 1.0 / frame_time;
  const double nearest = std::round(rate);
  if (nearest >= 1 && std::abs(rate - nearest) <= 5e-4 * nearest) return float(nearest);
  return float(rate);
}

// Guess of the unit from the rest-pose height (max - min along the up axis over all joints and
// End Sites with every rotation at zero): a human figure is ~1.7 m tall, so 500+ is
// millimetres, 50+ is centimetres, 0.5..3 is metres; anything else (a hand, a toy, a scaled rig)
// stays unknown.
Unit guess_unit(const Hierarchy& h, int up) {
  std::vector<double> height(h.joints.size());
  double lo = 0, hi = 0;
  for (size_t i = 0; i < h.joints.size(); ++i) {
    const Joint& j = h.joints[i];
    height[i] = (j.parent < 0 ? 0.0 : height[j.parent]) + j.offset[up];
    lo = i == 0 ? height[i] : std::min(lo, height[i]);
    hi = i == 0 ? height[i] : std::max(hi, height[i]);
  }
  const double extent = hi - lo;
  if (extent >= 500) return Unit::Millimetre;
  if (extent > 50) return Unit::Centimetre;
  if (extent >= 0.5 && extent <= 3) return Unit::Metre;
  return Unit::Unknown;
}

bool name_has(const std::string& name, std::initializer_list<std::string_view> words) {
  std::string lower = name;
  for (auto& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (std::string_view w : words)
    if (lower.find(w) != std::string::npos) return true;
  return false;
}
bool is_head(const std::string& name) { return name_has(name, {"head"}); }
bool is_foot(const std::string& name) { return name_has(name, {"foot", "toe", "ankle", "heel"}); }

// The axis a head-minus-feet vector points along: Y or Z when one of them clearly dominates
// (more than 0.7 of the length, i.e. within about 45 degrees) and is positive; otherwise none.
std::optional<UpAxis> axis_of(const double v[3]) {
  const double length = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(length > 0)) return std::nullopt;
  if (v[1] > 0.7 * length) return UpAxis::Y;
  if (v[2] > 0.7 * length) return UpAxis::Z;
  return std::nullopt;
}

// Head minus the mean of the feet, in the rest pose (every rotation zero); nullopt when the
// hierarchy names no head or no foot joint.
std::optional<UpAxis> rest_pose_up(const Hierarchy& h) {
  std::vector<std::array<double, 3>> at(h.joints.size());
  double head[3] = {0, 0, 0}, feet[3] = {0, 0, 0};
  int heads = 0, feet_count = 0;
  for (size_t i = 0; i < h.joints.size(); ++i) {
    const Joint& j = h.joints[i];
    for (int a = 0; a < 3; ++a) at[i][a] = (j.parent < 0 ? 0.0 : at[j.parent][a]) + j.offset[a];
    if (j.end_site) continue;  // named after its joint ("Head_end"), which already counts
    const bool at_head = is_head(j.name), at_foot = is_foot(j.name);
    heads += at_head, feet_count += at_foot;
    for (int a = 0; a < 3; ++a) {
      if (at_head) head[a] += at[i][a];
      if (at_foot) feet[a] += at[i][a];
    }
  }
  if (heads == 0 || feet_count == 0) return std::nullopt;
  double v[3];
  for (int a = 0; a < 3; ++a) v[a] = head[a] / heads - feet[a] / feet_count;
  return axis_of(v);
}

// The same over the animation: the per-axis median of head minus feet over (up to 2,000 evenly
// spaced) frames, so that a dancer bending, lying or jumping for a while does not decide it.
std::optional<UpAxis> animation_up(const Motion& m) {
  std::vector<int> heads, feet;
  for (int i = 0; i < m.points; ++i) {
    if (is_head(m.names[i])) heads.push_back(i);
    if (is_foot(m.names[i])) feet.push_back(i);
  }
  if (heads.empty() || feet.empty() || m.frames == 0) return std::nullopt;
  const int step = std::max(1, m.frames / 2000);
  std::array<std::vector<double>, 3> samples;
  for (int f = 0; f < m.frames; f += step)
    for (int a = 0; a < 3; ++a) {
      double head = 0, foot = 0;
      for (int i : heads) head += m.at(f, i)[a];
      for (int i : feet) foot += m.at(f, i)[a];
      samples[a].push_back(head / double(heads.size()) - foot / double(feet.size()));
    }
  double v[3];
  for (int a = 0; a < 3; ++a) {
    auto mid = samples[a].begin() + samples[a].size() / 2;
    std::nth_element(samples[a].begin(), mid, samples[a].end());
    v[a] = *mid;
  }
  return axis_of(v);
}

}  // namespace

Motion parse_bvh(std::string_view text, const std::string& name, const ReadOptions& options) {
  Cursor in(text);
  HierarchyParser parser(in, name);
  const Hierarchy h = parser.parse();
  auto fail = [&](size_t line, const std::string& message) { throw_at_line(name, line, message); };

  // Frames: N / Frame Time: T
  std::string_view tok = in.next();
  if (tok != "Frames:") fail(in.token_line(), "expected 'Frames:', got " + describe(tok));
  const size_t frames_line = in.token_line();
  tok = in.next();
  int frame_count = 0;
  if (!parse_count(tok, frame_count))
    fail(in.token_line(), "expected a frame count after 'Frames:', got " + describe(tok));
  if (uint64_t(frame_count) > kMaxFrames)
    fail(in.token_line(), "'Frames: " + std::to_string(frame_count) + "' exceeds choreo's limit of " +
                              std::to_string(kMaxFrames) + " frames");
  tok = in.next();
  std::string_view time_tok = tok == "Frame" ? in.next() : std::string_view();
  if (tok != "Frame" || time_tok != "Time:")
    fail(in.token_line(), "expected 'Frame Time:', got " + describe(tok));
  tok = in.next();
  double frame_time = 0;
  if (!parse_number(tok, frame_time) || frame_time <= 0)
    fail(in.token_line(),
         "expected a positive frame time in seconds after 'Frame Time:', got " + describe(tok));
  const size_t time_line = in.token_line();
  std::string_view trailing = in.rest_of_line();
  if (!trailing.empty()) fail(time_line, "unexpected " + describe(trailing) + " after the frame time");

  // Which joints become points, and the FK table in file order.
  std::vector<FkJoint> fk;
  std::vector<int> fk_of_joint(h.joints.size(), -1);
  Motion m;
  Skeleton skeleton;
  for (size_t i = 0; i < h.joints.size(); ++i) {
    const Joint& j = h.joints[i];
    if (j.end_site && !options.bvh_end_sites) continue;
    FkJoint f;
    f.parent = j.parent < 0 ? -1 : fk_of_joint[j.parent];
    std::copy(std::begin(j.offset), std::end(j.offset), f.offset);
    std::copy(std::begin(j.position_index), std::end(j.position_index), f.position_index);
    f.rotations = j.rotations;
    for (int k = 0; k < 3; ++k) {
      f.rotation_columns[k][0] = (j.rotation_axis[k] + 1) % 3;
      f.rotation_columns[k][1] = (j.rotation_axis[k] + 2) % 3;
    }
    std::copy(std::begin(j.rotation_index), std::end(j.rotation_index), f.rotation_index);
    fk_of_joint[i] = int(fk.size());
    fk.push_back(f);
    m.names.push_back(j.name);
    skeleton.parents.push_back(f.parent);
    skeleton.offsets.push_back({float(j.offset[0]), float(j.offset[1]), float(j.offset[2])});
    skeleton.channels.push_back(j.channels);
  }
  const int points = int(fk.size());
  const int columns = h.channel_count;
  check_motion_size(name, uint64_t(frame_count), uint64_t(points));

  // Each frame line holds `columns` numbers, at least two bytes each (digit + separator), so a
  // header that declares more frames than the rest of the file can hold is caught by the
  // truncation check below before anything is written past this allocation.
  const size_t remaining = text.size() - in.pos();
  size_t capacity = std::min<size_t>(frame_count, remaining / (2 * size_t(columns)) + 1);
  m.points = points;
  m.fps = fps_from_frame_time(frame_time);
  m.positions.assign(capacity * points * 3, 0.0f);

  std::vector<double> values(columns);
  std::vector<Transform> world(points);
  const char* p = text.data() + in.pos();
  const char* const end = text.data() + text.size();
  size_t line = in.line();  // the line `p` is on (it points at the Frame Time line's newline)
  if (p < end) ++p;          // step over that newline
  ++line;

  int frame = 0;
  while (frame < frame_count) {
    if (p >= end)
      fail(line, "file ends after " + std::to_string(frame) + " of the " +
                     std::to_string(frame_count) + " frames declared by 'Frames:' on line " +
                     std::to_string(frames_line));
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    if (!eol) eol = end;

    // Numbers of this line into `values`; blank lines are skipped.
    int n = 0;
    const char* q = p;
    for (;;) {
      while (q < eol && is_inline_space(*q)) ++q;
      if (q == eol) break;
      double v = 0;
      const char* ptr = parse_frame_number(q, eol, v);
      if (!ptr || (ptr < eol && !is_inline_space(*ptr))) {
        const char* stop = q;
        while (stop < eol && !is_inline_space(*stop)) ++stop;
        fail(line, "frame " + std::to_string(frame + 1) + ", value " + std::to_string(n + 1) +
                       ": expected a number, got " +
                       describe(std::string_view(q, size_t(stop - q))));
      }
      if (n < columns) values[n] = v;
      ++n;
      q = ptr;
    }
    if (n != 0 && n != columns)
      fail(line, "frame " + std::to_string(frame + 1) + " has " + std::to_string(n) +
                     " values, expected " + std::to_string(columns));
    p = eol < end ? eol + 1 : end;
    ++line;
    if (n == 0) continue;

    // Forward kinematics: world = parent_world * T(translation) * R1 * R2 * R3, with the
    // rotations in channel order; a joint's position channels replace its OFFSET per axis.
    if (size_t(frame) >= capacity) {  // cannot happen by the bound above; cheap insurance
      capacity = std::min<size_t>(frame_count, capacity * 2);
      m.positions.resize(capacity * points * 3);
    }
    float* out = m.positions.data() + size_t(frame) * points * 3;
    for (int i = 0; i < points; ++i) {
      const FkJoint& f = fk[i];
      Transform& w = world[i];
      double t[3];
      for (int a = 0; a < 3; ++a) t[a] = f.position_index[a] < 0 ? f.offset[a] : values[f.position_index[a]];
      if (f.parent < 0) {
        w = Transform{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {t[0], t[1], t[2]}};
      } else {
        const Transform& pw = world[f.parent];
        for (int r = 0; r < 3; ++r)
          w.t[r] = pw.t[r] + pw.r[0][r] * t[0] + pw.r[1][r] * t[1] + pw.r[2][r] * t[2];
        std::memcpy(w.r, pw.r, sizeof w.r);
      }
      for (int k = 0; k < f.rotations; ++k) {
        double s, c;
        sincos_degrees(values[f.rotation_index[k]], s, c);
        const int ci = f.rotation_columns[k][0], cj = f.rotation_columns[k][1];
        for (int r = 0; r < 3; ++r) {
          const double a = w.r[ci][r], b = w.r[cj][r];
          w.r[ci][r] = c * a + s * b;
          w.r[cj][r] = c * b - s * a;
        }
      }
      out[3 * i + 0] = float(w.t[0]);
      out[3 * i + 1] = float(w.t[1]);
      out[3 * i + 2] = float(w.t[2]);
    }
    ++frame;
  }

  // Only blank lines may follow the declared frames.
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    if (!eol) eol = end;
    if (!trim(std::string_view(p, size_t(eol - p))).empty())
      fail(line, "more frame lines than the " + std::to_string(frame_count) +
                     " declared by 'Frames:' on line " + std::to_string(frames_line));
    p = eol < end ? eol + 1 : end;
    ++line;
  }

  m.frames = frame_count;
  m.positions.resize(size_t(frame_count) * points * 3);
  m.skeleton = std::move(skeleton);

  // BVH has no up axis field; Y is the convention. The animation (where the positions are)
  // decides when it shows head above feet along Y or Z, else the rest pose; else unknown.
  std::optional<UpAxis> up = animation_up(m);
  if (!up) up = rest_pose_up(h);
  m.up = up.value_or(UpAxis::Y);
  m.up_known = up.has_value();
  m.unit = guess_unit(h, m.up == UpAxis::Z ? kZ : kY);
  return m;
}

Motion read_bvh(const std::string& path, const ReadOptions& options) {
  const std::string text = read_motion_file(path);
  return parse_bvh(text, path, options);
}

}  // namespace choreo
