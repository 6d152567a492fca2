// The SVG strip of stick figures: one row per take, `columns` figures per row, every bone a line.
#include <gtest/gtest.h>

#include "export/strip_svg.h"
#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(StripSvg, OneFigurePerColumnAndOneLinePerEdge) {
  Motion a = test::swinging_phrase(60, 4, 30.0f);
  a.edges = {Edge{{0}, {1}}, Edge{{1}, {2}}, Edge{{2}, {3}}};
  Motion b = a.slice(0, 20);
  StripOptions o;
  o.columns = 5;
  const std::string svg = render_strip_svg({{"real <take>", a}, {"generated", b}}, o);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(count(svg, "<g "), 10u);       // 2 rows x 5 figures
  EXPECT_EQ(count(svg, "<line "), 30u);    // 3 edges each
  EXPECT_NE(svg.find("real &lt;take&gt;"), std::string::npos);  // labels are escaped
  EXPECT_NE(svg.find(">2.0 s<"), std::string::npos);  // the last frame of the 2 s take
  EXPECT_NE(svg.find(">0.6 s<"), std::string::npos);  // ... and of the 20-frame one
}

TEST(StripSvg, BadInputIsAClearError) {
  EXPECT_THROW(render_strip_svg({}, {}), Error);
  StripOptions o;
  o.columns = 0;
  EXPECT_THROW(render_strip_svg({{"a", test::swinging_phrase(10, 2, 30.0f)}}, o), Error);
  try {
    render_strip_svg({{"empty", Motion(0, 2, 30.0f)}}, {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("take 'empty' has no frames"), std::string::npos);
  }
}

}  // namespace
}  // namespace choreo
