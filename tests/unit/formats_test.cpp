// The format table (motion/formats.h): its rows agree with each other and with the readers and
// writers, every lookup names the table's formats when it fails, and encode_take writes every
// writable format, BVH and GLB included.
#include "motion/formats.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <set>

#include "export/character_export.h"
#include "motion/bvh.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

using test::error_of;

// A small take with a hierarchy, so that the fitted formats can be written too: hips, a leg
// and a spine that bend over four frames.
Motion small_take() {
  const std::string text =
      "HIERARCHY\n"
      "ROOT Hips\n{\n  OFFSET 0 90 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n"
      "  JOINT Chest\n  {\n    OFFSET 0 20 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT Head\n    {\n      OFFSET 0 25 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "      End Site\n      {\n        OFFSET 0 10 0\n      }\n    }\n  }\n"
      "  JOINT LeftUpLeg\n  {\n    OFFSET 10 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT LeftLeg\n    {\n      OFFSET 0 -45 0\n      CHANNELS 3 Zrotation Xrotation "
      "Yrotation\n"
      "      End Site\n      {\n        OFFSET 0 -45 0\n      }\n    }\n  }\n}\n"
      "MOTION\nFrames: 4\nFrame Time: 0.0333333\n"
      "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "1 0 0 5 0 0 10 0 0 5 0 0 -10 0 0 20 0 0\n"
      "2 0 1 10 0 0 20 0 0 10 0 0 -20 0 0 40 0 0\n"
      "3 0 2 15 5 0 30 0 0 15 0 0 -30 0 0 60 0 0\n";
  return parse_motion(text, "small.bvh");
}

double largest_difference(const Motion& a, const Motion& b) {
  double worst = 0.0;
  for (int p = 0; p < a.points; ++p) {
    int q = b.point_index(a.names[p]);
    if (q < 0 && p < b.points && b.names[p] == "p" + std::to_string(p))
      q = p;  // NPY keeps no names
    EXPECT_GE(q, 0) << a.names[p];
    if (q < 0) return INFINITY;
    for (int f = 0; f < a.frames; ++f)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(double(a.at(f, p)[c]) - double(b.at(f, q)[c])));
  }
  return worst;
}

TEST(Formats, RowsAreConsistent) {
  std::set<std::string> names, extensions;
  for (const FormatInfo& f : formats()) {
    EXPECT_TRUE(names.insert(f.name).second) << "two rows named " << f.name;
    EXPECT_TRUE(extensions.insert(f.extension).second) << "two rows with " << f.extension;
    EXPECT_EQ(std::string(".") + f.name, f.extension) << "extension and name differ: " << f.name;
    for (const char* c = f.extension; *c; ++c) EXPECT_FALSE(std::isupper(*c)) << f.extension;
    EXPECT_NE(std::string(f.content_type), "") << f.name;
    EXPECT_GT(std::string(f.description).size(), 10u) << f.name;
    EXPECT_TRUE(f.readable() || f.writable()) << f.name << " is neither read nor written";
    EXPECT_FALSE(f.fitted && f.encode) << f.name << ": a fitted format is encoded in export/";
    EXPECT_EQ(&format_info(f.format), &f);
    EXPECT_EQ(find_format(f.name), &f);
    EXPECT_EQ(find_format_for_path(std::string("dir.v2/take") + f.extension), &f);
    EXPECT_EQ(parse_format(f.name, FormatUse::Any), f.format);
    EXPECT_STREQ(to_string(f.format), f.name);
  }
  EXPECT_EQ(find_format_for_path("TAKE.C3D"), &format_info(Format::C3d));
  EXPECT_EQ(find_format("gif"), nullptr);
  EXPECT_EQ(find_format_for_path("take"), nullptr);
}

TEST(Formats, ListsFollowTheTable) {
  EXPECT_EQ(format_names(FormatUse::Read), "bvh, c3d, npy, json or csv");
  EXPECT_EQ(format_names(FormatUse::Write), "bvh, glb, c3d, npy, json or csv");
  EXPECT_EQ(format_extensions(FormatUse::WritePositions, " ", " "), ".c3d .npy .json .csv");
  EXPECT_EQ(format_extensions(FormatUse::WriteFitted), ".bvh or .glb");
  EXPECT_EQ(formats_for(FormatUse::Any).size(), formats().size());
  EXPECT_EQ(error_of([] { parse_format("gif", FormatUse::Write); }),
            "unknown format 'gif', expected bvh, glb, c3d, npy, json or csv");
  EXPECT_EQ(error_of([] { parse_format("glb"); }),
            "format 'glb' is not read here, expected bvh, c3d, npy, json or csv");
  EXPECT_EQ(error_of([] { format_from_path("out.gif", FormatUse::Write); }),
            "out.gif: unknown file type '.gif', expected .bvh, .glb, .c3d, .npy, .json or .csv");
  EXPECT_EQ(error_of([] { format_from_path("take.glb"); }),
            "take.glb: glTF files are not read here, expected .bvh, .c3d, .npy, .json or .csv");
  EXPECT_EQ(error_of([] { read_motion("take.glb"); }),
            "take.glb: glTF files are not read here, expected .bvh, .c3d, .npy, .json or .csv");
  EXPECT_EQ(error_of([] { encode_motion(Motion(1, 1, 30.0f), Format::Glb, "t.glb"); }),
            "t.glb: glTF output needs joint rotations; use `choreo export` (it fits a skeleton to "
            "the positions)");
}

// Every readable format reads back what encode_take writes for it, and every writable format
// is written by encode_take.
TEST(Formats, EveryReadableFormatReadsWhatItsEncoderWrites) {
  const Motion take = small_take();
  ASSERT_TRUE(take.skeleton);
  for (const FormatInfo& f : formats()) {
    if (!f.writable()) continue;
    const std::string name = std::string("take") + f.extension;
    const std::string bytes = encode_take(take, f.format, name);
    ASSERT_FALSE(bytes.empty()) << f.name;
    if (f.format == Format::Glb) {
      EXPECT_EQ(bytes.substr(0, 4), "glTF");
      continue;
    }
    ASSERT_TRUE(f.readable()) << f.name << " is written but not read: add its check here";
    const Motion back = parse_motion(bytes, name);
    EXPECT_EQ(back.frames, take.frames) << f.name;
    // BVH is fitted (its joints reproduce the take to within rounding); the others store the
    // positions as float32 or their shortest text.
    EXPECT_LT(largest_difference(take, back), f.fitted ? 1e-3 : 1e-4) << f.name;
    if (f.encode) EXPECT_EQ(bytes, encode_motion(take, f.format, name)) << f.name;
  }
}

}  // namespace
}  // namespace choreo
