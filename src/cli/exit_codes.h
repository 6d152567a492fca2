// Named exit codes: the only place a number leaves the program.
#pragma once

#include "motion/error.h"

namespace choreo::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;      // an unexpected internal error
constexpr int kExitBadInput = 2;     // a file could not be read as what it claims to be
constexpr int kExitBadArgument = 3;  // a flag or value out of range (CLI11 parse errors too)
constexpr int kExitIo = 4;           // cannot open, write or rename
constexpr int kExitUnsupported = 5;
constexpr int kExitInterrupted = 130;

inline int exit_code_for(const Error& e) {
  switch (e.kind()) {
    case ErrorKind::BadInput: return kExitBadInput;
    case ErrorKind::BadArgument: return kExitBadArgument;
    case ErrorKind::Io: return kExitIo;
    case ErrorKind::Unsupported: return kExitUnsupported;
  }
  return kExitFailure;
}

}  // namespace choreo::cli
