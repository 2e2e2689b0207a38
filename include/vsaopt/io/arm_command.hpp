#pragma once
/// @file
/// An arm's bang-bang command as a user writes it (issue 16): one switch sequence and first
/// level per joint, from the command line's text or from an earlier answer's summary.json —
/// what `vsaopt simulate ARM.yaml` and the Python bindings read.

#include <string>

#include "vsaopt/ocp/arm_evaluate.hpp"

namespace vsaopt::io {

/// What messages call the two parts of the command: the CLI's flags, or Python's arguments.
struct ArmCommandNames {
  std::string switch_times = "--switch-times";
  std::string first_level = "--first-level";
};

/// `switch_times` "NAME=T1,T2;NAME=T3" (times, units allowed; a joint left out does not switch)
/// and `first_level` "upper", "lower" (every joint) or "NAME=upper;NAME=lower" (default upper),
/// every NAME a joint of the arm and every joint's times increasing inside (0, t_f). Throws
/// InputError naming the part.
ocp::ArmCommand arm_command_from_text(const ocp::ArmProblem& problem,
                                      const std::string& switch_times,
                                      const std::string& first_level,
                                      const ArmCommandNames& names = {});

/// The command of a summary.json of an earlier solve or simulate of this arm (or a file of the
/// same form): `joints`, each with `name` and its `switch_times` [s] and `first_level` (either
/// may be left out: no switches, upper; a joint the file leaves out likewise). Refused
/// (InputError naming the file and the entry): a failed answer (no command), a sampled
/// (collocation) command, whose switch times are only a reading, and a command for another
/// horizon.
ocp::ArmCommand arm_command_from_file(const ocp::ArmProblem& problem, const std::string& path);

}  // namespace vsaopt::io
