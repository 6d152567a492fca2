#include "export/strip_svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "eval/motion_metrics.h"
#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

std::string escape_xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Screen coordinates of a point: across = the first horizontal axis, up = the up axis.
struct Projection {
  int across = 0, up = 1;
};

void mean_of(const Motion& m, int f, const std::vector<int>& g, double* out) {
  out[0] = out[1] = out[2] = 0;
  for (int p : g)
    for (int k = 0; k < 3; ++k) out[k] += m.at(f, p)[k];
  for (int k = 0; k < 3; ++k) out[k] /= double(std::max<size_t>(1, g.size()));
}

}  // namespace

std::string render_strip_svg(const std::vector<StripRow>& rows, const StripOptions& o) {
  if (rows.empty()) throw_bad_argument("strip: no takes to draw");
  if (o.columns < 1) throw_bad_argument(fmt::format("strip: columns must be >= 1, got {}", o.columns));
  Projection pr;
  pr.up = up_index(rows.front().take.up);
  pr.across = 0;
  // Frames per row, and one scale for all: the tallest extent of any figure in any drawn frame.
  std::vector<std::vector<int>> frames(rows.size());
  double extent = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const Motion& m = rows[r].take;
    if (m.frames < 1) throw_bad_argument(fmt::format("strip: take '{}' has no frames", rows[r].label));
    int last = m.frames - 1;
    if (o.seconds > 0 && m.fps > 0) last = std::min(last, int(std::lround(o.seconds * m.fps)) - 1);
    last = std::max(0, last);
    for (int c = 0; c < o.columns; ++c)
      frames[r].push_back(o.columns == 1 ? 0 : int(std::lround(double(c) * last / (o.columns - 1))));
    for (int f : frames[r]) {
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      for (int p = 0; p < m.points; ++p) {
        if (!m.is_valid(f, p)) continue;
        const float* x = m.at(f, p);
        lo[0] = std::min(lo[0], double(x[pr.across])), hi[0] = std::max(hi[0], double(x[pr.across]));
        lo[1] = std::min(lo[1], double(x[pr.up])), hi[1] = std::max(hi[1], double(x[pr.up]));
      }
      if (hi[0] >= lo[0]) extent = std::max({extent, hi[0] - lo[0], hi[1] - lo[1]});
    }
  }
  if (!(extent > 0)) extent = 1;
  const int cell = o.cell_pixels, label_w = 120, pad = 8, time_h = 14;
  const int row_h = cell + time_h;  // each row's figures, then its own time line
  const double scale = (cell - 2.0 * pad) / extent;
  const int width = label_w + o.columns * cell, height = int(rows.size()) * row_h + 4;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n",
      width, height, width, height);
  for (size_t r = 0; r < rows.size(); ++r) {
    const Motion& m = rows[r].take;
    const std::vector<Edge> edges = integrity_edges(m);
    const int top = int(r) * row_h;
    svg += fmt::format("<text x=\"6\" y=\"{}\">{}</text>\n", top + cell / 2, escape_xml(rows[r].label));
    // The ground line of the row: the lowest point of the take's drawn frames.
    double ground = 1e300;
    for (int f : frames[r])
      for (int p = 0; p < m.points; ++p)
        if (m.is_valid(f, p)) ground = std::min(ground, double(m.at(f, p)[pr.up]));
    for (int c = 0; c < o.columns; ++c) {
      const int f = frames[r][size_t(c)];
      // Each figure centred across its cell; heights shared by the row (jumps stay visible).
      double centre = 0;
      int n = 0;
      for (int p = 0; p < m.points; ++p)
        if (m.is_valid(f, p)) centre += m.at(f, p)[pr.across], ++n;
      centre = n ? centre / n : 0;
      const double cx = label_w + c * cell + cell / 2.0, base = top + cell - pad;
      auto sx = [&](double v) { return cx + (v - centre) * scale; };
      auto sy = [&](double v) { return base - (v - ground) * scale; };
      svg += fmt::format("<g stroke=\"#223\" stroke-width=\"1.6\" stroke-linecap=\"round\">");
      for (const Edge& e : edges) {
        bool ok = true;
        for (int p : e.from) ok = ok && m.is_valid(f, p);
        for (int p : e.to) ok = ok && m.is_valid(f, p);
        if (!ok) continue;
        double a[3], b[3];
        mean_of(m, f, e.from, a);
        mean_of(m, f, e.to, b);
        svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\"/>",
                           sx(a[pr.across]), sy(a[pr.up]), sx(b[pr.across]), sy(b[pr.up]));
      }
      if (edges.empty())
        for (int p = 0; p < m.points; ++p)
          if (m.is_valid(f, p))
            svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"1.5\"/>",
                               sx(m.at(f, p)[pr.across]), sy(m.at(f, p)[pr.up]));
      svg += "</g>\n";
      svg += fmt::format("<text x=\"{:.0f}\" y=\"{}\" text-anchor=\"middle\" fill=\"#888\" "
                         "font-size=\"10\">{:.1f} s</text>\n",
                         cx, top + cell + time_h - 3, m.fps > 0 ? f / m.fps : double(f));
    }
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace choreo
