#include "motion/error.h"

#include <cstdio>

namespace choreo {

void throw_at_line(const std::string& file, size_t line, const std::string& message) {
  throw Error(ErrorKind::BadInput, file + ":" + std::to_string(line) + ": " + message);
}

void throw_at_byte(const std::string& file, uint64_t offset, const std::string& message) {
  throw Error(ErrorKind::BadInput, file + ": byte " + std::to_string(offset) + ": " + message);
}

void throw_bad_input(const std::string& file, const std::string& message) {
  throw Error(ErrorKind::BadInput, file + ": " + message);
}

void throw_bad_argument(const std::string& message) {
  throw Error(ErrorKind::BadArgument, message);
}

void throw_io(const std::string& file, const std::string& message) {
  throw Error(ErrorKind::Io, file + ": " + message);
}

namespace {
// Length of the well-formed UTF-8 sequence starting at s[i] (RFC 3629: no overlong forms, no
// surrogates, nothing past U+10FFFF); 0 when there is none.
size_t utf8_length(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return i + k < s.size() ? uint8_t(s[i + k]) : 0; };
  const uint8_t b = byte(0);
  size_t n = 0;
  uint8_t lo = 0x80, hi = 0xbf;  // range of the second byte
  if (b >= 0xc2 && b <= 0xdf) {
    n = 2;
  } else if (b >= 0xe0 && b <= 0xef) {
    n = 3;
    lo = b == 0xe0 ? 0xa0 : 0x80;  // no overlong forms
    hi = b == 0xed ? 0x9f : 0xbf;  // no surrogates
  } else if (b >= 0xf0 && b <= 0xf4) {
    n = 4;
    lo = b == 0xf0 ? 0x90 : 0x80;
    hi = b == 0xf4 ? 0x8f : 0xbf;  // nothing past U+10FFFF
  } else {
    return 0;
  }
  if (byte(1) < lo || byte(1) > hi) return 0;
  for (size_t k = 2; k < n; ++k)
    if (byte(k) < 0x80 || byte(k) > 0xbf) return 0;
  return n;
}
}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const uint8_t b = uint8_t(text[i]);
    if (b >= 0x20 && b < 0x7f) {
      out += char(b);
      ++i;
    } else if (const size_t n = b >= 0x80 ? utf8_length(text, i) : 0; n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", b);
      out += hex;
      ++i;
    }
  }
  return out;
}

}  // namespace choreo
