// OSC on the wire, through liblo: a frame's messages as one bundle, and any datagram (a message
// or a bundle, nested or not) back into messages. Keeps liblo's types out of every other header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "live/osc_message.h"

namespace choreo {

// One bundle with the timetag "immediately": receivers show a frame when it arrives, so a
// receiver whose clock differs from ours never holds frames back.
std::vector<uint8_t> encode_bundle(const std::vector<OscMessage>& messages);
std::vector<uint8_t> encode_message(const OscMessage& message);

// The messages of one datagram, in order. Arguments of type d (double) become f, h (int64) and
// T/F become i, so that controllers sending those still work. Returns false with `error` set
// (naming the byte count and what was wrong) for a malformed datagram or an unsupported type;
// `out` then holds the messages read before the bad one.
bool decode_packet(const uint8_t* data, size_t size, std::vector<OscMessage>& out,
                   std::string& error);

}  // namespace choreo
