#include "model/DidYouMean.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace hemoloop::model {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

std::string didYouMean(const std::string& k, const std::vector<std::string>& options) {
  std::string best;
  std::size_t bd = 1000;
  for (const auto& o : options) {
    const std::size_t d = editDistance(k, o);
    if (d < bd) bd = d, best = o;
  }
  if (!best.empty() && bd <= std::max<std::size_t>(2, k.size() / 3)) return fmt::format(" (did you mean '{}'?)", best);
  return "";
}

}  // namespace hemoloop::model
