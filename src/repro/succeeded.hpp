#pragma once
// The reproduction's experiments must succeed: a solver status other than success is an error.

#include <stdexcept>
#include <string>

#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::repro {

/// `s` if it carries an answer (optimal, converged, or suboptimal: the paper's bang-bang throws
/// are bang-bang by definition, and their certificate says where riding the limit would do
/// better); otherwise throws std::runtime_error naming `what`, the status and the message.
inline ocp::Solution succeeded(ocp::Solution s, const std::string& what) {
  if (!ocp::answered(s.status))
    throw std::runtime_error(what + ": " + std::string(ocp::to_string(s.status)) + " — " +
                             s.message);
  return s;
}

}  // namespace vsaopt::repro
