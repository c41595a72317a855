#pragma once
// The two kinds of failure a user sees, and how `swirl` maps them to exit codes.
//
//   InputError  bad input (case file, command line, data file): nothing was computed or written.
//               Exit code 2. The message names where: "FILE:LINE: key 'a.b': what is wrong".
//   RunError    a failure during a run (non-finite value, divergence, solver failure): what,
//               when and where. Exit code 1.
// Internal invariants (a bug in Swirl, not the user's fault) throw std::logic_error and also
// exit 1, with a request to report it.
#include <stdexcept>
#include <string>

namespace swirl {

class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class RunError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

}  // namespace swirl
