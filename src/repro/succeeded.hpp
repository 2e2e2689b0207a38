#pragma once
// The reproduction's experiments must succeed: a solver status other than success is an error.

#include <stdexcept>
#include <string>

#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::repro {

/// `s` if its status is optimal or converged; otherwise throws std::runtime_error naming `what`,
/// the status and the solver's message.
inline ocp::Solution succeeded(ocp::Solution s, const std::string& what) {
  if (s.status != ocp::Status::optimal && s.status != ocp::Status::converged)
    throw std::runtime_error(what + ": " + std::string(ocp::to_string(s.status)) + " — " +
                             s.message);
  return s;
}

}  // namespace vsaopt::repro
