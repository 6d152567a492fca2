// choreo::Error: what every library function throws for bad input. The message always names the
// file (or the request), the place in it (line, byte offset, key) and what was expected, so that
// `main` (and the studio) can show it verbatim. Only `main` turns it into an exit code.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace choreo {

enum class ErrorKind {
  BadInput,     // malformed file, wrong shape, inconsistent values
  BadArgument,  // a flag or request parameter out of range
  Io,           // cannot open / write / rename
  Unsupported,  // valid but not handled (e.g. an unknown C3D processor type)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string message)
      : std::runtime_error(std::move(message)), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// "file:line: message"
[[noreturn]] void throw_at_line(const std::string& file, size_t line, const std::string& message);
// "file: byte N: message"
[[noreturn]] void throw_at_byte(const std::string& file, uint64_t offset,
                                const std::string& message);
// "file: message"
[[noreturn]] void throw_bad_input(const std::string& file, const std::string& message);
[[noreturn]] void throw_bad_argument(const std::string& message);
[[noreturn]] void throw_io(const std::string& file, const std::string& message);

// `text` for a message: control bytes (NUL, newline ...) and bytes that are not UTF-8 become
// "\xNN", so a name read from a file can neither cut a message short nor garble it.
std::string printable(std::string_view text);

}  // namespace choreo
