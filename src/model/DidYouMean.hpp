#pragma once
// "Did you mean" for unknown names in model files (JSON and openBF YAML alike).
#include <string>
#include <vector>

namespace hemoloop::model {

/// Levenshtein distance.
std::size_t editDistance(const std::string& a, const std::string& b);
/// " (did you mean 'x'?)" for the closest option within a third of the name's length (at least
/// 2 edits), or "".
std::string didYouMean(const std::string& name, const std::vector<std::string>& options);

}  // namespace hemoloop::model
