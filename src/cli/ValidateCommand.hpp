#pragma once
// `hemoloop validate MODEL...`: every check a run makes before it starts, without running.
#include <string>
#include <vector>

namespace hemoloop::cli {

/// Prints each file's verdict (all errors at once); exit code 0 if every file is valid, else 1.
int validateCommand(const std::vector<std::string>& files);

}  // namespace hemoloop::cli
