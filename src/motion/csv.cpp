// CSV reader and writer: a header row names the columns, then one row per frame. Parsing works
// on string_views with std::from_chars (no iostreams), so a large export reads at memory speed.
#include "motion/csv.h"

#include <charconv>
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/limits.h"

namespace choreo {

namespace {

constexpr float kDefaultFps = 30.0f;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Splits one line at commas into `cells` (reused between rows to avoid allocations).
void split_cells(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

// Lines without their '\n' (a trailing '\r' is removed by trim), numbered from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const size_t nl = text_.find('\n', pos_);
    const size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  size_t number() const { return number_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

bool is_blank(std::string_view line) {
  for (char c : line)
    if (c != ' ' && c != '\t' && c != '\r') return false;  // ",,," is a row of gaps, not blank
  return true;
}

// "LKNE_x", "LKNE:X", "LKNE.x", "LKNE x" -> {"LKNE", "x"}; the suffix is lower-cased.
struct ColumnName {
  std::string base;
  std::string suffix;
};
ColumnName split_column(std::string_view name) {
  const size_t sep = name.find_last_of("_:. ");
  if (sep == std::string_view::npos || sep == 0 || sep + 1 == name.size()) return {std::string(name), ""};
  return {std::string(trim(name.substr(0, sep))), lower(name.substr(sep + 1))};
}

struct Layout {
  enum class Lead { None, Frame, Time } lead = Lead::None;
  std::vector<std::string> names;   // one per point
  std::vector<int> column_of;       // points*3: the cell index holding each coordinate
  size_t columns = 0;
};

Layout parse_header(const std::vector<std::string_view>& cells, const std::string& name) {
  Layout layout;
  layout.columns = cells.size();
  size_t first = 0;
  const std::string lead = lower(cells[0]);
  if (lead == "frame") layout.lead = Layout::Lead::Frame, first = 1;
  if (lead == "time") layout.lead = Layout::Lead::Time, first = 1;
  auto fail = [&](size_t i, const std::string& message) {
    throw_at_line(name, 1, "column " + std::to_string(i + 1) + " (" + std::string(cells[i]) + "): " + message);
  };
  const char* axes = "xyz";
  std::unordered_set<std::string> seen;  // a linear scan per point was quadratic in wide headers
  int axis = 3;  // the next expected axis of the current point; 3 = between points
  for (size_t i = first; i < cells.size(); ++i) {
    const ColumnName col = split_column(cells[i]);
    const bool same_point = !layout.names.empty() && col.base == layout.names.back();
    if (axis < 3) {
      const std::string expected = layout.names.back() + "_" + axes[axis];
      if (!same_point || col.suffix != std::string(1, axes[axis]))
        fail(i, "expected " + expected + " (a point's columns come as name_x, name_y, name_z)");
      layout.column_of.push_back(int(i));
      ++axis;
      continue;
    }
    if (col.suffix == "x") {
      if (!seen.insert(col.base).second) fail(i, "point '" + col.base + "' appears twice");
      layout.names.push_back(col.base);
      layout.column_of.push_back(int(i));
      axis = 1;
      continue;
    }
    // Further channels of the point just read ("LKNE_residual") are ignored.
    if (same_point && !col.suffix.empty() && col.suffix != "y" && col.suffix != "z") continue;
    fail(i, "expected a point column named like NAME_x, NAME_y, NAME_z");
  }
  if (axis < 3)
    throw_at_line(name, 1, "point '" + layout.names.back() + "' has no " +
                               (axis == 1 ? std::string("y and z columns") : std::string("z column")));
  if (layout.names.empty())
    throw_at_line(name, 1, "the header names no point columns, expected frame,NAME_x,NAME_y,NAME_z,...");
  return layout;
}

// Parses one cell; NaN for a gap (empty or "NaN"). `header` names the column in errors.
template <typename T>
T parse_cell(std::string_view cell, const std::string& name, size_t line, size_t column,
                 std::string_view header) {
  if (cell.empty()) return T(NAN);
  std::string_view digits = cell;
  if (digits.front() == '+') digits.remove_prefix(1);
  T value = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  const bool whole = ec == std::errc() && end == digits.data() + digits.size();
  if (whole && std::isnan(value)) return value;
  if (!whole || !std::isfinite(value)) {
    // from_chars reports out-of-range for subnormals and huge values; those are not data.
    throw_at_line(name, line,
                  "column " + std::to_string(column + 1) + " (" + std::string(header) + "): '" +
                      std::string(cell) + "' is not " + (whole ? "a finite number" : "a number"));
  }
  return value;
}

}  // namespace

Motion parse_csv(std::string_view text, const std::string& name, const ReadOptions& options) {
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> cells;
  if (!lines.next(line) || is_blank(line))
    throw_at_line(name, 1, "expected a header row like frame,NAME_x,NAME_y,NAME_z");
  if (const uint64_t n = uint64_t(std::count(line.begin(), line.end(), ',')) + 1; n > kMaxCsvColumns)
    throw_at_line(name, 1, "the header has " + std::to_string(n) + " columns, more than choreo's limit of " +
                               std::to_string(kMaxCsvColumns));
  split_cells(line, cells);
  const std::vector<std::string_view> header = cells;  // views into `text`, which outlives us
  const Layout layout = parse_header(header, name);
  const int points = int(layout.names.size());
  check_motion_size(name, 0, uint64_t(points));

  std::vector<float> positions;
  std::vector<uint8_t> valid;
  std::vector<double> times;
  bool any_gap = false;
  size_t previous_time_line = 0;
  while (lines.next(line)) {
    if (is_blank(line)) continue;
    // Counted before splitting, so a row of a billion commas is not split into a billion cells.
    if (const size_t n = size_t(std::count(line.begin(), line.end(), ',')) + 1; n != layout.columns)
      throw_at_line(name, lines.number(),
                    "row has " + std::to_string(n) + " columns, expected " +
                        std::to_string(layout.columns) + " like the header");
    check_motion_size(name, valid.size() / size_t(points) + 1, size_t(points));
    split_cells(line, cells);
    if (layout.lead == Layout::Lead::Time) {
      const double t = parse_cell<double>(cells[0], name, lines.number(), 0, header[0]);
      if (std::isnan(t))
        throw_at_line(name, lines.number(), "column 1 (" + std::string(header[0]) + "): '" +
                                                std::string(cells[0]) + "' is not a number");
      if (!times.empty() && !(t > times.back()))
        throw_at_line(name, lines.number(),
                      "time " + std::string(cells[0]) + " is not after the time on line " +
                          std::to_string(previous_time_line));
      times.push_back(t);
      previous_time_line = lines.number();
    }
    for (int p = 0; p < points; ++p) {
      float xyz[3];
      bool ok = true;
      for (int c = 0; c < 3; ++c) {
        const int column = layout.column_of[p * 3 + c];
        xyz[c] = parse_cell<float>(cells[column], name, lines.number(), column, header[column]);
        ok = ok && !std::isnan(xyz[c]);
      }
      if (!ok) xyz[0] = xyz[1] = xyz[2] = 0.0f, any_gap = true;
      positions.insert(positions.end(), xyz, xyz + 3);
      valid.push_back(ok ? 1 : 0);
    }
  }

  Motion m;
  m.frames = int(positions.size() / (size_t(points) * 3));
  m.points = points;
  m.names = layout.names;
  m.positions = std::move(positions);
  if (any_gap) m.valid = std::move(valid);
  m.fps = options.fps > 0 ? options.fps : kDefaultFps;
  if (options.fps <= 0 && times.size() >= 2) {
    double fps = double(times.size() - 1) / (times.back() - times.front());
    // Times printed with a few decimals give 119.998 for 120 fps; snap when that close.
    if (std::abs(fps - std::round(fps)) < 1e-4 * fps) fps = std::round(fps);
    m.fps = float(fps);
  }
  return m;
}

Motion read_csv(const std::string& path, const ReadOptions& options) {
  return parse_csv(read_motion_file(path), path, options);
}

std::string encode_csv(const Motion& motion) {
  for (const auto& n : motion.names)
    if (n.empty() || n.find_first_of(",\"\r\n") != std::string::npos || trim(n) != n)
      throw_bad_argument("point name '" + n + "' cannot be written to CSV (it is empty, holds a "
                         "comma, quote or line break, or starts or ends with a space)");
  std::string out = "frame";
  for (const auto& n : motion.names) out += "," + n + "_x," + n + "_y," + n + "_z";
  out += '\n';
  out.reserve(out.size() + size_t(motion.frames) * (8 + size_t(motion.points) * 3 * 12));
  char buf[32];
  for (int f = 0; f < motion.frames; ++f) {
    out += std::to_string(f);
    for (int p = 0; p < motion.points; ++p) {
      const float* xyz = motion.at(f, p);
      const bool ok = motion.is_valid(f, p) && std::isfinite(xyz[0]) && std::isfinite(xyz[1]) &&
                      std::isfinite(xyz[2]);
      for (int c = 0; c < 3; ++c) {
        out += ',';
        if (!ok) continue;  // a gap is an empty cell
        // Shortest text that reads back to the identical float.
        auto r = std::to_chars(buf, buf + sizeof(buf), xyz[c]);
        out.append(buf, r.ptr);
      }
    }
    out += '\n';
  }
  return out;
}

void write_csv(const std::string& path, const Motion& motion) {
  write_file_atomically(path, encode_csv(motion));
}

}  // namespace choreo
