#pragma once
//! \file errors.h
//! \brief The two exception types of featurelines. The library never prints; the CLI catches
//! these in one place and turns them into a one-line error and an exit code.
#include <stdexcept>
#include <string>

namespace fl {

//! The input is not something we can work with: a malformed or truncated mesh file, an index out
//! of range, NaN coordinates, an empty mesh, a parameter out of its range. Maps to exit code 1.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

//! The operating system refused: a file that cannot be opened, read, written or renamed.
//! Maps to exit code 1.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! The run was cancelled (Ctrl-C) between stages or inside a parallel loop. Maps to exit 130.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("interrupted") {}
};

}  // namespace fl
