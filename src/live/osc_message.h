// One OSC message as choreo builds and reads it, free of liblo: the layouts produce these, the
// wire code (osc_wire.h) turns them into bytes and back, and the tests compare them directly.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace choreo {

// The three OSC types the layouts and the control messages use: i (int32), f (float32), s.
using OscArg = std::variant<int32_t, float, std::string>;

struct OscMessage {
  std::string address;
  std::vector<OscArg> args;

  // The OSC type tags, e.g. "sfffffff" for a VMC bone.
  std::string types() const {
    std::string t;
    for (const auto& a : args) t += a.index() == 0 ? 'i' : a.index() == 1 ? 'f' : 's';
    return t;
  }
};

}  // namespace choreo
