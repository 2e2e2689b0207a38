#pragma once
/// \file
/// Problem files of multi-joint arms (issue 16): a `robot:` section (a URDF or a planar chain
/// and each joint's actuation) in place of `joint:` (docs/file-format.md, "Arms"). Bad input is
/// an io::InputError naming the file, the line and the key, as for single joints.

#include <string>

#include "vsaopt/ocp/arm_problem.hpp"

namespace vsaopt::io {

/// Reads an arm's problem from its text; `folder` is where a relative `robot.urdf` path starts
/// (the problem file's folder; the working folder for standard input).
ocp::ArmProblem parse_arm_problem(const std::string& text, const std::string& source,
                                  const std::string& folder);
/// Reads the file (`-` for standard input).
ocp::ArmProblem load_arm_problem(const std::string& path);
/// Where the relative paths of the problem file at `path` start: its folder ("." for standard
/// input and a file in the working folder).
std::string problem_folder(const std::string& path);

}  // namespace vsaopt::io
