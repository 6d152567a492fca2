#include "preprocess/gaps.h"

#include <algorithm>

#include "motion/error.h"

namespace choreo {

GapFill parse_gap_fill(const std::string& text) {
  if (text == "linear") return GapFill::Linear;
  if (text == "cubic") return GapFill::Cubic;
  throw_bad_argument("gap fill must be 'linear' or 'cubic', got '" + text + "'");
}

int GapReport::filled_samples() const {
  int n = 0;
  for (const auto& g : markers) n += g.filled;
  return n;
}

int GapReport::left_samples() const {
  int n = 0;
  for (const auto& g : markers) n += g.left;
  return n;
}

std::string GapReport::describe() const {
  if (markers.empty()) return "no gaps\n";
  std::string out;
  for (const auto& g : markers) {
    out += g.name + ": " + std::to_string(g.gaps) + (g.gaps == 1 ? " gap, " : " gaps, ") +
           std::to_string(g.filled) + (g.filled == 1 ? " sample filled" : " samples filled");
    if (g.left) out += ", " + std::to_string(g.left) + " left missing (no valid sample)";
    out += "\n";
  }
  return out;
}

namespace {

// Fills frames (a, b) exclusive of point p, where a and b are valid.
void fill_interior(Motion& m, int p, int a, int b, GapFill method) {
  const double span = b - a;
  const float* pa = m.at(a, p);
  const float* pb = m.at(b, p);
  // End tangents per frame: one-frame differences outside the gap, else the chord.
  double ta[3], tb[3];
  for (int c = 0; c < 3; ++c) {
    const double chord = (pb[c] - pa[c]) / span;
    ta[c] = a > 0 && m.is_valid(a - 1, p) ? pa[c] - m.at(a - 1, p)[c] : chord;
    tb[c] = b + 1 < m.frames && m.is_valid(b + 1, p) ? m.at(b + 1, p)[c] - pb[c] : chord;
  }
  for (int f = a + 1; f < b; ++f) {
    const double t = (f - a) / span;
    float* o = m.at(f, p);
    for (int c = 0; c < 3; ++c) {
      if (method == GapFill::Linear) {
        o[c] = float((1 - t) * pa[c] + t * pb[c]);
      } else {
        const double t2 = t * t, t3 = t2 * t;
        o[c] = float((2 * t3 - 3 * t2 + 1) * pa[c] + (t3 - 2 * t2 + t) * span * ta[c] +
                     (-2 * t3 + 3 * t2) * pb[c] + (t3 - t2) * span * tb[c]);
      }
    }
  }
}

}  // namespace

GapReport fill_gaps(Motion& m, GapFill method) {
  GapReport report;
  if (!m.has_mask()) return report;
  std::vector<uint8_t> filled_mask = m.valid;
  for (int p = 0; p < m.points; ++p) {
    MarkerGaps g;
    g.point = p;
    g.name = p < int(m.names.size()) ? m.names[p] : "p" + std::to_string(p);
    int last_valid = -1;
    for (int f = 0; f <= m.frames; ++f) {
      const bool ok = f < m.frames && m.is_valid(f, p);
      if (f < m.frames && !ok) continue;
      const int gap = f - last_valid - 1;  // missing samples between last_valid and f
      if (gap > 0) {
        ++g.gaps;
        if (last_valid < 0 && f == m.frames) {
          g.left = gap;  // no valid sample at all
          break;
        }
        if (last_valid < 0 || f == m.frames) {  // leading or trailing: hold the nearest sample
          const int src = last_valid < 0 ? f : last_valid;
          for (int k = last_valid + 1; k < f; ++k) std::copy_n(m.at(src, p), 3, m.at(k, p));
        } else {
          fill_interior(m, p, last_valid, f, method);
        }
        for (int k = last_valid + 1; k < f; ++k) filled_mask[size_t(k) * m.points + p] = 1;
        g.filled += gap;
      }
      last_valid = f;
    }
    if (g.gaps) report.markers.push_back(g);
  }
  m.valid = std::move(filled_mask);
  if (std::all_of(m.valid.begin(), m.valid.end(), [](uint8_t v) { return v != 0; }))
    m.valid.clear();
  return report;
}

}  // namespace choreo
