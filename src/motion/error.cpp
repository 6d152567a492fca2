#include "motion/error.h"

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

}  // namespace choreo
