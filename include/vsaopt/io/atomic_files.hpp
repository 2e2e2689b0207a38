#pragma once
/// @file
/// Writing a set of output files whole or not at all.

#include <string>
#include <utility>
#include <vector>

namespace vsaopt::io {

/// Writes every (name, content) into `dir` (created if missing): each goes to a temporary file
/// beside its target first, and only when all are written and flushed are they renamed into
/// place. On failure the temporaries are removed and std::runtime_error says which file failed;
/// no target is left half-written.
void write_files_atomically(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files);

/// Throws std::runtime_error (the message write_files_atomically would give) unless `dir` is a
/// writable folder or could be created as one: checked before a long run so that a bad `--out`
/// is found before the work, not after. Creates nothing.
void check_output_folder(const std::string& dir);

}  // namespace vsaopt::io
