// Model-file inputs that broke the loader under fuzz/fuzz_model.cpp (ASan + UBSan), each
// embedded as its metadata JSON; the header is built around it. Lives with the ml tests because
// model_file.cpp is part of choreo_ml, but needs no LibTorch. See docs/reliability.md.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "models/model_file.h"
#include "motion/error.h"
#include "motion/motion.h"
#include "test_support.h"

namespace choreo {
namespace {

void put_le(std::string& s, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}

// A model file holding `meta` and no weights, written to a scratch path.
std::string model_with_meta(const std::string& meta, const std::string& name) {
  std::string s = "CHOREOMD";
  put_le(s, 1, 4);  // format version
  put_le(s, 0, 4);
  put_le(s, meta.size(), 8);
  put_le(s, 0, 8);
  put_le(s, 0, 8);
  s += meta;
  const std::string path = test::scratch_dir("model_fuzz") + "/" + name;
  std::ofstream(path, std::ios::binary) << s;
  return path;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT a choreo::Error: ") + e.what();
  }
  return "(no error)";
}

// `choreo info` on metadata whose "pca" is a number: nlohmann's type_error escaped
// describe_model and main reported an internal error.
TEST(ModelFileFuzzRegressions, DescribeMetadataOfTheWrongType) {
  const std::string path = model_with_meta(R"({"family":"rnn","pca":5})", "pca.choreo");
  const ModelInfo info = read_model_info(path);
  EXPECT_EQ(error_of([&] { describe_model(info); }),
            "model metadata: [json.exception.type_error.306] cannot use value() with number");
}

// "points": 1e300 was converted to int with a plain cast (UBSan: float-cast-overflow).
TEST(ModelFileFuzzRegressions, ShapeWithAFloatPointCount) {
  const std::string path = model_with_meta(
      R"({"family":"rnn","shape":{"points":1e300,"fps":30,"names":[],"up":"y","unit":"cm",)"
      R"("edges":[],"skeleton":null}})",
      "points.choreo");
  const ModelFile file = read_model_file(path);
  EXPECT_EQ(error_of([&] { motion_shape_from_json(file.meta["shape"], path); }),
            path + ": metadata 'shape': expected an integer, got 1e+300");
}

// The same cast for an edge's point index and a skeleton parent.
TEST(ModelFileFuzzRegressions, ShapeWithFloatIndices) {
  const std::string edges = model_with_meta(
      R"({"family":"rnn","shape":{"points":1,"fps":30,"names":["a"],"up":"y","unit":"cm",)"
      R"("edges":[[[0],[-3e40]]],"skeleton":null}})",
      "edges.choreo");
  EXPECT_EQ(error_of([&] { motion_shape_from_json(read_model_file(edges).meta["shape"], edges); }),
            edges + ": metadata 'shape': expected an integer, got -3e+40");
  const std::string parents = model_with_meta(
      R"({"family":"rnn","shape":{"points":1,"fps":30,"names":["a"],"up":"y","unit":"cm",)"
      R"("edges":[],"skeleton":{"parents":[0.5],"offsets":[[0,0,0]],"channels":[]}}})",
      "parents.choreo");
  EXPECT_EQ(
      error_of([&] { motion_shape_from_json(read_model_file(parents).meta["shape"], parents); }),
      parents + ": metadata 'shape': expected an integer, got 0.5");
}

// The same out_of_range.406 as fuzz_json's [1e30077], in the metadata.
TEST(ModelFileFuzzRegressions, MetadataNumberOverflow) {
  const std::string path = model_with_meta(R"({"family":"rnn","fps":1e30077})", "big.choreo");
  EXPECT_EQ(error_of([&] { read_model_info(path); }),
            path + ": byte 40: metadata is not valid JSON ([json.exception.out_of_range.406] "
                   "number overflow parsing '1e30077')");
}

// 60,000 nested arrays in "options": describe_model's dump() recursed until ASan reported a
// stack overflow. The depth pre-scan stops at level 65, naming the byte in the file.
TEST(ModelFileFuzzRegressions, DeeplyNestedMetadata) {
  const std::string prefix = R"({"family":"rnn","options":{"rnn":)";
  const std::string meta = prefix + std::string(60000, '[') + std::string(60000, ']') + "}}";
  const std::string path = model_with_meta(meta, "deep.choreo");
  // Levels 1 and 2 are the two objects; the 63rd '[' is level 65.
  const size_t byte = 40 + prefix.size() + 62;
  EXPECT_EQ(error_of([&] { read_model_info(path); }),
            path + ": byte " + std::to_string(byte) + ": JSON nests deeper than 64 levels "
                   "(choreo's limit)");
}

}  // namespace
}  // namespace choreo
