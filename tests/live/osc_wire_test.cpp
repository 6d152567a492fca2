// OSC encoding and decoding through liblo: what goes out as a bundle comes back as the same
// messages, and a malformed datagram is an error naming what was wrong, never a crash.
#include "live/osc_wire.h"

#include <gtest/gtest.h>

namespace choreo {
namespace {

TEST(OscWire, BundleRoundTripKeepsAddressesTypesAndValues) {
  const std::vector<OscMessage> sent = {
      {"/VMC/Ext/Bone/Pos", {std::string("Hips"), 0.5f, -1.25f, 3.0f, 0.0f, 0.0f, 0.0f, 1.0f}},
      {"/VMC/Ext/OK", {int32_t(1)}},
      {"/empty", {}}};
  const std::vector<uint8_t> bytes = encode_bundle(sent);
  ASSERT_GE(bytes.size(), 16u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes.data())), "#bundle");
  std::vector<OscMessage> got;
  std::string error;
  ASSERT_TRUE(decode_packet(bytes.data(), bytes.size(), got, error)) << error;
  ASSERT_EQ(got.size(), sent.size());
  for (size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(got[i].address, sent[i].address);
    EXPECT_EQ(got[i].types(), sent[i].types());
    EXPECT_EQ(got[i].args, sent[i].args);
  }
  EXPECT_EQ(got[0].types(), "sfffffff");
}

TEST(OscWire, SingleMessageRoundTrip) {
  const OscMessage m{"/choreo/sigma", {2.5f}};
  const auto bytes = encode_message(m);
  std::vector<OscMessage> got;
  std::string error;
  ASSERT_TRUE(decode_packet(bytes.data(), bytes.size(), got, error)) << error;
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].address, "/choreo/sigma");
  EXPECT_EQ(std::get<float>(got[0].args[0]), 2.5f);
}

TEST(OscWire, MalformedDatagramsAreErrorsNotCrashes) {
  std::vector<OscMessage> got;
  std::string error;
  const std::string junk = "hello";
  EXPECT_FALSE(decode_packet(reinterpret_cast<const uint8_t*>(junk.data()), junk.size(), got, error));
  EXPECT_NE(error.find("not an OSC packet"), std::string::npos) << error;

  // A message cut inside its type tags.
  auto bytes = encode_message({"/choreo/sigma", {1.0f}});
  bytes.resize(bytes.size() - 6);
  error.clear();
  EXPECT_FALSE(decode_packet(bytes.data(), bytes.size(), got, error));
  EXPECT_NE(error.find("malformed OSC message"), std::string::npos) << error;

  // A bundle whose element claims more bytes than there are.
  auto bundle = encode_bundle({{"/a", {1.0f}}});
  bundle[16 + 3] = 0x7f;
  error.clear();
  EXPECT_FALSE(decode_packet(bundle.data(), bundle.size(), got, error));
  EXPECT_NE(error.find("element of"), std::string::npos) << error;
}

}  // namespace
}  // namespace choreo
