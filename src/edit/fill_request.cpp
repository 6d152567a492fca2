#include "edit/fill_request.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "motion/atomic_file.h"
#include "motion/error.h"

namespace choreo {

namespace {

std::string trim(std::string_view s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string_view::npos ? "" : std::string(s.substr(a, b - a + 1));
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  size_t begin = 0;
  while (true) {
    const size_t at = line.find(sep, begin);
    out.push_back(trim(std::string_view(line).substr(begin, at == std::string::npos ? std::string::npos : at - begin)));
    if (at == std::string::npos) break;
    begin = at + 1;
  }
  return out;
}

bool parse_number(const std::string& text, double* value) {
  if (text.empty()) return false;
  const char* first = text.data();
  if (*first == '+') ++first;
  auto [end, ec] = std::from_chars(first, text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(*value);
}

// "120" (a frame) or "2.5s" (seconds, rounded to the nearest frame); false when it is neither.
bool parse_frame(const std::string& text, float fps, int* frame) {
  double v = 0;
  if (!text.empty() && (text.back() == 's' || text.back() == 'S')) {
    if (!parse_number(trim(text.substr(0, text.size() - 1)), &v) || v < 0 || v * fps > 1e9) return false;
    *frame = int(std::lround(v * fps));
    return true;
  }
  if (!parse_number(text, &v) || v < 0 || v > 1e9 || v != std::floor(v)) return false;
  *frame = int(v);
  return true;
}

// A text's lines with their numbers, comments ('#' to the end) and blank lines dropped.
std::vector<std::pair<int, std::string>> content_lines(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in(text);
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (!line.empty()) out.emplace_back(number, line);
  }
  return out;
}

std::string some_names(const Motion& take) {
  std::string s;
  for (int i = 0; i < std::min(take.points, 4); ++i)
    s += fmt::format("{}'{}'", i ? ", " : "", printable(take.names[size_t(i)]));
  return s;
}

}  // namespace

Gap parse_gap(const std::string& text, float fps) {
  const auto fail = [&] {
    throw_bad_argument(fmt::format(
        "--gap '{}': expected S:E, the first frame made anew and the first kept after it (frames, "
        "e.g. 120:180, or seconds, e.g. 4s:6s)",
        printable(text)));
  };
  const size_t colon = text.find(':');
  if (colon == std::string::npos) fail();
  Gap g;
  if (!parse_frame(trim(text.substr(0, colon)), fps, &g.start) ||
      !parse_frame(trim(text.substr(colon + 1)), fps, &g.end))
    fail();
  return g;
}

std::vector<FillKey> parse_keys(const std::string& text, const std::string& name, const Motion& take) {
  std::vector<FillKey> keys;
  for (const auto& [number, line] : content_lines(text)) {
    const std::vector<std::string> cells = split(line, ',');
    const auto fail = [&, n = number](const std::string& what) { throw_at_line(name, size_t(n), what); };
    if (cells.size() != 2 && cells.size() != 5)
      fail(fmt::format("expected FRAME_OR_TIME, JOINT [, X, Y, Z] (2 or 5 cells), got {} cells",
                       cells.size()));
    FillKey k;
    k.line = number;
    if (!parse_frame(cells[0], take.fps, &k.frame))
      fail(fmt::format("expected a frame (60) or a time in seconds (2.0s), got '{}'", printable(cells[0])));
    if (k.frame >= take.frames)
      fail(fmt::format("frame {} is outside the take ({} frames, {:.2f} s)", k.frame, take.frames,
                       take.duration_seconds()));
    if (cells[1] != "*") {
      k.point = take.point_index(cells[1]);
      if (k.point < 0)
        fail(fmt::format("unknown joint '{}': the take's {} points are named e.g. {} ('*' is the whole body)",
                         printable(cells[1]), take.points, some_names(take)));
    }
    if (cells.size() == 5) {
      if (k.point < 0) fail("a whole-body key ('*') holds the take's own pose and takes no coordinates");
      Vec3 at{};
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        if (!parse_number(cells[size_t(2 + c)], &v))
          fail(fmt::format("expected a number for {}, got '{}'", "XYZ"[c], printable(cells[size_t(2 + c)])));
        at[size_t(c)] = float(v);
      }
      k.at = at;
    }
    keys.push_back(k);
  }
  return keys;
}

std::vector<FillKey> read_keys(const std::string& path, const Motion& take) {
  return parse_keys(read_file(path), path, take);
}

std::vector<PathPoint> parse_path(const std::string& text, const std::string& name) {
  std::vector<PathPoint> path;
  bool first = true;
  for (const auto& [number, line] : content_lines(text)) {
    std::string row = line;
    for (char& c : row)
      if (c == ';' || c == '\t') c = ',';
    const std::vector<std::string> cells = split(row, ',');
    double v[3] = {0, 0, 0};
    const bool numbers = cells.size() == 3 && parse_number(cells[0], &v[0]) &&
                         parse_number(cells[1], &v[1]) && parse_number(cells[2], &v[2]);
    if (!numbers && first && cells.size() == 3 && !parse_number(cells[0], &v[0])) {
      first = false;  // a header row ("time,x,z")
      continue;
    }
    first = false;
    if (!numbers)
      throw_at_line(name, size_t(number),
                    fmt::format("expected TIME, X, Z (seconds and the two horizontal coordinates), got '{}'",
                                printable(line)));
    if (v[0] < 0) throw_at_line(name, size_t(number), fmt::format("time {} is before the take's start", v[0]));
    if (!path.empty() && v[0] <= path.back().seconds)
      throw_at_line(name, size_t(number),
                    fmt::format("times must ascend: {} s after {} s", v[0], path.back().seconds));
    path.push_back({v[0], float(v[1]), float(v[2])});
  }
  if (path.empty()) throw_bad_input(name, "no path rows: expected lines of TIME, X, Z");
  return path;
}

std::vector<PathPoint> read_path(const std::string& path) { return parse_path(read_file(path), path); }

void validate_fill_request(FillRequest& r, const Motion& take) {
  if (r.gaps.empty()) throw_bad_argument("nothing to fill: give at least one gap S:E");
  for (const Gap& g : r.gaps) {
    if (g.end <= g.start)
      throw_bad_argument(fmt::format("gap {}:{} is empty: the end must come after the start", g.start, g.end));
    if (g.end > take.frames)
      throw_bad_argument(fmt::format("gap {}:{} is outside the take, which has {} frames", g.start,
                                     g.end, take.frames));
    if (g.end - g.start >= take.frames)
      throw_bad_argument(fmt::format("gap {}:{} covers the whole take: keep some frames to fill from",
                                     g.start, g.end));
  }
  std::sort(r.gaps.begin(), r.gaps.end(), [](const Gap& a, const Gap& b) { return a.start < b.start; });
  for (size_t i = 1; i < r.gaps.size(); ++i)
    if (r.gaps[i].start <= r.gaps[i - 1].end)
      throw_bad_argument(fmt::format(
          "gaps {}:{} and {}:{} overlap or touch: ask for one gap {}:{}", r.gaps[i - 1].start,
          r.gaps[i - 1].end, r.gaps[i].start, r.gaps[i].end, r.gaps[i - 1].start,
          std::max(r.gaps[i - 1].end, r.gaps[i].end)));
  const auto in_gap = [&](int frame) {
    for (const Gap& g : r.gaps)
      if (frame >= g.start && frame < g.end) return true;
    return false;
  };
  const std::string where = r.keys_file.empty() ? "key" : r.keys_file;
  for (const FillKey& k : r.keys) {
    const std::string at = k.line > 0 ? fmt::format("{}:{}", where, k.line) : where;
    if (!in_gap(k.frame))
      throw_bad_argument(fmt::format("{}: the key at frame {} is outside every gap ({}): a key "
                                     "steers frames that are made anew",
                                     at, k.frame,
                                     [&] {
                                       std::string s;
                                       for (const Gap& g : r.gaps) s += fmt::format("{}{}:{}", s.empty() ? "" : ", ", g.start, g.end);
                                       return s;
                                     }()));
    if (k.point < -1 || k.point >= take.points)
      throw_bad_argument(fmt::format("{}: point {} is not one of the take's {} points", at, k.point, take.points));
    if (!r.joints.empty()) {
      if (k.point < 0)
        throw_bad_argument(fmt::format("{}: a whole-body key cannot steer a body region: name a "
                                       "joint of the region instead",
                                       at));
      if (!std::binary_search(r.joints.begin(), r.joints.end(), k.point))
        throw_bad_argument(fmt::format("{}: the key's joint '{}' is outside the body region being "
                                       "made anew, where the input's own motion is kept",
                                       at, printable(take.names[size_t(k.point)])));
    }
  }
  if (!r.path.empty()) {
    if (!r.joints.empty())
      throw_bad_argument(fmt::format("{}: a floor path moves the whole body; it cannot go with a "
                                     "body region (--joints), whose rest stays the input's",
                                     r.path_file.empty() ? "path" : r.path_file));
    bool any = false;
    for (const PathPoint& p : r.path) any = any || in_gap(int(std::lround(p.seconds * take.fps)));
    if (!any)
      throw_bad_argument(fmt::format(
          "{}: no path row falls inside a gap ({:.2f}-{:.2f} s): the path steers frames made anew",
          r.path_file.empty() ? "path" : r.path_file, r.path.front().seconds, r.path.back().seconds));
  }
}

}  // namespace choreo
