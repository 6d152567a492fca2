// The generation record (motion/take_record.h): one vocabulary, every field round-trips, the
// words of older takes.json files still load, and a bad record says which field of which file.
#include "motion/take_record.h"

#include <gtest/gtest.h>

#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

TEST(TakeRecord, EveryFieldRoundTrips) {
  GeneratedTakeRecord r;
  r.kind = TakeKind::Vary;
  r.model = "/abs/phrases.choreo";
  r.seed = 18446744073709551615ull;  // the largest seed a uint64 holds
  r.sigma = 1.5f;
  r.temperature = 0.1f;
  r.source = "/abs/take.bvh";
  r.start = 200;
  r.frames = 64;
  r.fps = 29.97f;
  r.file = "take_003.npy";
  r.extra = {{"joints", "arms"}, {"clean_feet", {{"contacts", 3}}}, {"prompt", nullptr}};
  const nlohmann::json j = r.to_json();
  // Written as typed: 0.1 and 29.97, not the float's long double expansion.
  EXPECT_EQ(j.dump(),
            R"({"clean_feet":{"contacts":3},"file":"take_003.npy","fps":29.97,"frames":64,)"
            R"("joints":"arms","kind":"vary","model":"/abs/phrases.choreo","prompt":null,)"
            R"("seed":18446744073709551615,"sigma":1.5,"source":"/abs/take.bvh","start":200,)"
            R"("temperature":0.1})");
  const GeneratedTakeRecord back = GeneratedTakeRecord::from_json(j, "takes.json");
  EXPECT_EQ(back.to_json(), j);
  EXPECT_EQ(back.kind, TakeKind::Vary);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.sigma, 1.5f);
  EXPECT_EQ(back.temperature, 0.1f);
  EXPECT_EQ(back.start, 200);
  EXPECT_EQ(back.fps, 29.97f);
  EXPECT_EQ(back.extra, r.extra);
}

TEST(TakeRecord, AbsentFieldsStayAbsent) {
  GeneratedTakeRecord r;
  r.kind = TakeKind::Duet;
  EXPECT_EQ(r.to_json().dump(), R"({"kind":"duet"})");
  // null is how older files said "none".
  const GeneratedTakeRecord s = GeneratedTakeRecord::from_json(
      {{"kind", "vae-sample"}, {"source", nullptr}, {"start", nullptr}, {"phrase_frames", 16}},
      "t");
  EXPECT_TRUE(s.source.empty());
  EXPECT_FALSE(s.start.has_value());
  EXPECT_EQ(s.to_json().dump(), R"({"kind":"sample","phrase_frames":16})");
}

TEST(TakeRecord, EveryWordIsOneKindAndTheOldWordsMap) {
  for (TakeKind k :
       {TakeKind::Continue, TakeKind::Vary, TakeKind::Sample, TakeKind::Fill, TakeKind::LatentPath,
        TakeKind::Perturb, TakeKind::Piece, TakeKind::Partner, TakeKind::Duet})
    EXPECT_EQ(parse_take_kind(to_string(k)), k) << to_string(k);
  // The studio's words, which its workspace has stored all along.
  EXPECT_EQ(to_string(TakeKind::Continue), "continue");
  EXPECT_EQ(to_string(TakeKind::LatentPath), "latent-path");
  // What `choreo generate`, `vary` and `sample` wrote before the vocabulary was one.
  EXPECT_EQ(parse_take_kind("rnn"), TakeKind::Continue);
  EXPECT_EQ(parse_take_kind("vae-vary"), TakeKind::Vary);
  EXPECT_EQ(parse_take_kind("vae-sample"), TakeKind::Sample);
  EXPECT_EQ(GeneratedTakeRecord::from_json({{"kind", "vae-vary"}}, "t").to_json()["kind"], "vary");
  EXPECT_EQ(test::error_of([] { parse_take_kind("remix"); }),
            "kind 'remix': expected continue, vary, sample, fill, latent-path, perturb, piece, "
            "duet-partner, duet");
}

TEST(TakeRecord, ABadRecordNamesTheFileAndTheField) {
  EXPECT_EQ(
      test::error_of([] {
        GeneratedTakeRecord::from_json({{"kind", "vary"}, {"seed", -1}}, "d/takes.json: takes[0]");
      }),
      "d/takes.json: takes[0]: \"seed\": expected a whole number >= 0, got -1");
  EXPECT_EQ(test::error_of([] {
              GeneratedTakeRecord::from_json({{"kind", "vary"}, {"sigma", "big"}}, "t");
            }),
            "t: \"sigma\": expected a number, got \"big\"");
  EXPECT_EQ(test::error_of([] {
              GeneratedTakeRecord::from_json({{"kind", 3}}, "t");
            }),
            "t: \"kind\": expected a string naming what made the take, got 3");
  // An index written by hand need not say: it is read for its shape.
  EXPECT_FALSE(GeneratedTakeRecord::from_json({{"file", "a.npy"}}, "t").kind.has_value());
  EXPECT_EQ(test::error_of([] {
              GeneratedTakeRecord::from_json({{"kind", "remix"}}, "t");
            }),
            "t: kind 'remix': expected continue, vary, sample, fill, latent-path, perturb, piece, "
            "duet-partner, duet");
}

TEST(TakeIndex, EncodesAndParsesBack) {
  TakeIndex index;
  Motion shape;
  shape.points = 2;
  shape.names = {"hip", "head"};
  shape.fps = 30;
  index.shape = shape;
  for (int k = 0; k < 2; ++k) {
    GeneratedTakeRecord r;
    r.kind = TakeKind::Continue;
    r.seed = uint64_t(k);
    r.file = "take_00" + std::to_string(k) + ".npy";
    r.frames = 40;
    r.fps = 30;
    index.takes.push_back(r);
  }
  const TakeIndex back = parse_take_index(encode_take_index(index), "d/takes.json");
  ASSERT_TRUE(back.shape.has_value());
  EXPECT_EQ(back.shape->names, shape.names);
  ASSERT_EQ(back.takes.size(), 2u);
  ASSERT_NE(back.find("take_001.npy"), nullptr);
  EXPECT_EQ(back.find("take_001.npy")->seed, 1u);
  EXPECT_EQ(back.find("take_002.npy"), nullptr);
  EXPECT_EQ(encode_take_index(back), encode_take_index(index));

  EXPECT_EQ(test::error_of([] { parse_take_index(R"({"takes": {}})", "d/takes.json"); }),
            "d/takes.json: \"takes\": expected an array of take records");
  EXPECT_EQ(test::error_of([] {
              parse_take_index(R"({"takes": [{"kind": "vary", "start": 1.5}]})", "d/takes.json");
            }),
            "d/takes.json: takes[0]: \"start\": expected a whole number, got 1.5");
  EXPECT_EQ(take_index_path("out/take_000.npy"), "out/takes.json");
  EXPECT_EQ(take_index_path("take_000.npy"), "./takes.json");
}

}  // namespace
}  // namespace choreo
