// Every --format option and format list on the command line comes from the format table
// (motion/formats.h): a format outside it is refused naming the table's formats.
#include <gtest/gtest.h>

#include <filesystem>

#include "motion/formats.h"
#include "test_support.h"

namespace choreo {
namespace {

using test::run_choreo;

std::string quote(const std::string& s) { return "'" + s + "'"; }

TEST(FormatsCli, UnknownFormatIsRefusedNamingTheTable) {
  const std::string dir = test::scratch_dir("formats-cli");
  // Refused while the flags are read: no model is opened and nothing is written.
  for (const std::string command :
       {"generate", "sample", "vary --input x.bvh", "fill --input x.bvh --gap 1:2"}) {
    SCOPED_TRACE(command);
    auto r =
        run_choreo(command + " --model missing.pt --out " + quote(dir + "/out") + " --format gif");
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(
        r.output.find("--format: unknown format 'gif', expected " + format_names(FormatUse::Write)),
        std::string::npos)
        << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));

  // A duet is two figures: the formats that hold points as they are, not BVH or GLB.
  auto duet = run_choreo("duet join a.json b.json " + quote(dir + "/duet") + " --format bvh");
  EXPECT_NE(duet.exit_code, 0) << duet.output;
  EXPECT_NE(duet.output.find("format 'bvh' is not written here, expected " +
                             format_names(FormatUse::WritePositions)),
            std::string::npos)
      << duet.output;
}

TEST(FormatsCli, HelpListsTheTable) {
  auto generate = run_choreo("generate --help");
  EXPECT_NE(generate.output.find("{" + format_names(FormatUse::Write, ",", ",") + "}"),
            std::string::npos)
      << generate.output;
  auto exported = run_choreo("export --help");
  EXPECT_NE(exported.output.find("(" + format_extensions(FormatUse::Read, " ", " ") + ")"),
            std::string::npos)
      << exported.output;
  EXPECT_NE(exported.output.find("(" + format_extensions(FormatUse::Write, " ", " ") + ")"),
            std::string::npos)
      << exported.output;
}

}  // namespace
}  // namespace choreo
