#pragma once
// Error kinds that map onto the CLI's exit codes: bad input (2) and a failed run (1).
#include <stdexcept>
#include <string>

namespace loosepack {

// Input that is malformed, inconsistent or out of range; the message names the bad value.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A run that could not produce its result (for example a minimisation that did not converge).
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace loosepack
