#pragma once
// `hemoloop validate MODEL...`: every check a run makes before it starts, without running.
#include <string>
#include <vector>

namespace hemoloop::cli {

/// Prints each file's verdict (all errors at once, then the plausibility warnings); exit code 0
/// if every file is valid, else 1. `strict`: a warning makes the file invalid.
int validateCommand(const std::vector<std::string>& files, bool strict = false);

}  // namespace hemoloop::cli
