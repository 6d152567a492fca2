// `choreo duet join|split`, `choreo train duet`, `choreo generate --partner` and
// `choreo eval-motion --duet` run as a user would, on a real salsa couple and on synthetic
// couples; every refusal names what is wrong and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>

#include "duet/duet_take.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

namespace fs = std::filesystem;
using test::run_choreo;

std::string quote(const std::string& s) { return "'" + s + "'"; }

TEST(DuetCli, JoinsASalsaCoupleAndSplitsItIntoBvhPerDancer) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string lead = test::shared_file("cmu-salsa/60_02_scaled.bvh");
  const std::string follow = test::shared_file("cmu-salsa/61_02_scaled.bvh");
  const std::string dir = test::scratch_dir("duet-cli-salsa");
  auto r = run_choreo("duet join " + quote(lead) + " " + quote(follow) + " " + quote(dir + "/couple") +
                      " --format npy --fps 30");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // NPY keeps the names in the takes.json beside it.
  const Motion duet = read_motion(dir + "/couple/take_000.npy");
  EXPECT_TRUE(is_duet(duet)) << duet.names.front();
  EXPECT_EQ(duet.points, 86);
  EXPECT_EQ(duet.fps, 30.0f);
  r = run_choreo("duet split " + quote(dir + "/couple/take_000.npy") + " " + quote(dir + "/lead.bvh") + " " +
                 quote(dir + "/follow.bvh"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Motion him = read_motion(dir + "/lead.bvh"), her = read_motion(dir + "/follow.bvh");
  EXPECT_EQ(him.names, read_motion(lead).names);
  EXPECT_EQ(her.frames, duet.frames);
  // `choreo export` of a duet to BVH: one file per dancer.
  r = run_choreo("export " + quote(dir + "/couple/take_000.npy") + " " + quote(dir + "/both.bvh"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/both_lead.bvh"));
  EXPECT_TRUE(fs::exists(dir + "/both_follow.bvh"));
}

TEST(DuetCli, RefusesTakesOfDifferentLengthsNamingBothAndWritesNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("duet-cli-refuse");
  const auto r = run_choreo("duet join " + quote(test::shared_file("cmu-salsa/60_02_scaled.bvh")) + " " +
                            quote(test::shared_file("cmu-salsa/61_03_scaled.bvh")) + " " +
                            quote(dir + "/x.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("60_02_scaled.bvh has 2101 frames at 120 fps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("61_03_scaled.bvh 1830 frames at 120 fps: a duet's dancers must be frame-synchronised"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/x.json"));
}

TEST(DuetCli, TrainsGeneratesAndMeasuresAPartner) {
  const std::string dir = test::scratch_dir("duet-cli-train");
  fs::create_directories(dir + "/couples");
  for (int k = 0; k < 2; ++k) {
    const test::SyntheticCouple c = test::synthetic_couple(200, 30, 1.0f, 1.1f * k);
    write_motion(dir + "/couples/c" + std::to_string(k) + ".json", join_duet(c.lead, c.follow, "l", "f"));
  }
  const test::SyntheticCouple held = test::synthetic_couple(150, 30, 1.0f, 2.5f);
  write_motion(dir + "/held.json", join_duet(held.lead, held.follow, "l", "f"));
  write_motion(dir + "/lead.json", held.lead);
  const std::string model = dir + "/duet.choreo";
  auto r = run_choreo("train duet --data " + quote(dir + "/couples") + " --out " + quote(model) +
                      " --steps 20 --hidden 16 --layers 1 --batch 4 --window-seconds 2 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("duet partner, 2 couples, 20 steps"), std::string::npos) << r.output;
  r = run_choreo("info " + quote(model));
  EXPECT_NE(r.output.find("duet partner"), std::string::npos) << r.output;

  r = run_choreo("generate --model " + quote(model) + " --partner " + quote(dir + "/lead.json") +
                 " --role follow --out " + quote(dir + "/her.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Motion her = read_motion(dir + "/her.json");
  EXPECT_EQ(her.frames, 150);
  EXPECT_EQ(her.names, held.follow.names);
  r = run_choreo("generate --model " + quote(model) + " --partner " + quote(dir + "/held.json") +
                 " --role follow --as-duet --out " + quote(dir + "/pair.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Motion pair = read_motion(dir + "/pair.json");
  ASSERT_TRUE(is_duet(pair));
  // The real lead is kept as he was.
  EXPECT_EQ(split_duet(pair, "pair").lead.positions, held.lead.positions);

  r = run_choreo("eval-motion --duet " + quote(dir + "/pair.json") + " --reference " + quote(dir + "/couples") +
                 " --source " + quote(dir + "/held.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("partner distance"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("placement off the real couple's by"), std::string::npos) << r.output;

  // Refusals: each names the problem, and nothing is written.
  r = run_choreo("generate --model " + quote(model) + " --partner " + quote(dir + "/lead.json") +
                 " --role partner --out " + quote(dir + "/no1.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--role must be lead or follow, not 'partner'"), std::string::npos) << r.output;
  write_motion(dir + "/other.json", test::swinging_phrase(40, 5, 30));
  r = run_choreo("generate --model " + quote(model) + " --partner " + quote(dir + "/other.json") +
                 " --role follow --out " + quote(dir + "/no2.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("other.json has 5 points, the model's lead has 9"), std::string::npos) << r.output;
  r = run_choreo("train duet --data " + quote(dir + "/lead.json") + " --out " + quote(dir + "/no3.choreo") +
                 " --steps 2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("lead.json: a solo take: choreo train duet needs duet takes"), std::string::npos)
      << r.output;
  r = run_choreo("train duet --data " + quote(dir + "/couples") + " --out " + quote(dir + "/no4.choreo") +
                 " --mixtures 3");
  EXPECT_NE(r.output.find("--mixtures does not apply to a duet model"), std::string::npos) << r.output;
  r = run_choreo("generate --model " + quote(model) + " --frames 10 --out " + quote(dir + "/no5.json"));
  EXPECT_NE(r.output.find("is a duet partner model: give --partner TAKE and --role follow|lead"),
            std::string::npos)
      << r.output;
  // Both dancers unprompted: a solo RNN's dance, answered by the partner.
  r = run_choreo("train rnn --data " + quote(dir + "/lead.json") + " --out " + quote(dir + "/rnn.choreo") +
                 " --preset quick --layers 1 --hidden 16 --steps 8 --threads 1 --device cpu");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_choreo("generate --model " + quote(dir + "/rnn.choreo") + " --frames 40 --with-partner " + quote(model) +
                 " --format json --out " + quote(dir + "/both.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Motion both = read_motion(dir + "/both.json");
  EXPECT_TRUE(is_duet(both));
  EXPECT_EQ(split_duet(both, "both").follow.names, held.follow.names);
  r = run_choreo("generate --model " + quote(dir + "/rnn.choreo") + " --frames 40 --with-partner " +
                 quote(dir + "/lead.json") + " --out " + quote(dir + "/no6.json"));
  EXPECT_NE(r.output.find("--with-partner needs a duet partner model"), std::string::npos) << r.output;
  for (const char* f : {"/no1.json", "/no2.json", "/no3.choreo", "/no4.choreo", "/no5.json", "/no6.json"})
    EXPECT_FALSE(fs::exists(dir + f)) << f;
}

}  // namespace
}  // namespace choreo
