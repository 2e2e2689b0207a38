#pragma once
/// @file
/// Problem files (YAML, SI units, units allowed on angles, angular velocities and times).
/// The keys are documented in docs/file-format.md and are a contract: add keys, never rename.

#include <string>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/ocp/problem.hpp"

namespace vsaopt::io {

/// Largest problem file accepted [bytes]; larger files are rejected before parsing.
inline constexpr std::size_t kMaxProblemFileBytes = 1 << 20;

/// Deepest flow nesting ([ and {) accepted; yaml-cpp parses recursively and overflows its stack
/// on deep nesting, so deeper files are rejected before it sees them.
inline constexpr int kMaxNestingDepth = 64;

/// What messages call standard input.
inline constexpr const char* kStdinSource = "<stdin>";

/// Reads and validates a problem file (`-`: standard input). Throws InputError (one line naming
/// the file, the line, the key path and what was expected) for anything that is not a valid
/// problem.
ocp::Problem load_problem(const std::string& path);

/// The text of a problem file (`-`: standard input, read once), at most kMaxProblemFileBytes;
/// throws InputError if it cannot be read or is larger.
std::string read_problem_text(const std::string& path);
/// The name messages use for `path`: the path, or kStdinSource for `-`.
std::string source_name(const std::string& path);

/// The same for text already in memory; `source` names it in messages.
ocp::Problem parse_problem(const std::string& text, const std::string& source);

/// Whether a problem text describes a multi-joint arm (a `robot:` key at the top): then
/// io::parse_arm_problem reads it, and parse_problem refuses it with UnsupportedProblem.
bool describes_arm(const std::string& text);

}  // namespace vsaopt::io
