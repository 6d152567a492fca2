// Library errors name the setting ("layout 'bvh': expected aitoolbox, vmc or ram"); on the
// command line the same message should name the flag the user typed ("--layout 'bvh': ...").
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

#include "motion/error.h"

namespace choreo::cli {

struct KeyFlag {
  std::string_view key;   // as the library's message starts: "master"
  std::string_view flag;  // as the user spells it: "--master"
};

// Runs `f`; a choreo::Error whose message starts with one of the keys (followed by a space or a
// colon) is rethrown, of the same kind, with the key replaced by its flag. Other errors pass
// through untouched.
template <typename F>
decltype(auto) naming_flags(std::initializer_list<KeyFlag> names, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const Error& e) {
    const std::string_view message = e.what();
    for (const KeyFlag& n : names) {
      if (message.size() > n.key.size() && message.substr(0, n.key.size()) == n.key &&
          (message[n.key.size()] == ' ' || message[n.key.size()] == ':'))
        throw Error(e.kind(), std::string(n.flag) + std::string(message.substr(n.key.size())));
    }
    throw;
  }
}

}  // namespace choreo::cli
