#include "parallel/CostProfile.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <string>

#include "parallel/Scheduler.hpp"

namespace hemoloop::parallel {

namespace {

bool finiteNonNegative(double x) { return std::isfinite(x) && x >= 0; }

double sumOfCosts(const CostProfile& profile) {
  double total = 0;
  for (const auto& k : profile.kinds) total += k.count * (k.seconds + profile.overheadSeconds);
  return total;
}

}  // namespace

void checkProfile(const CostProfile& profile) {
  for (const auto& k : profile.kinds)
    if (k.count < 0 || !finiteNonNegative(k.seconds))
      throw std::invalid_argument("cost profile: task counts must be >= 0 and costs finite and >= 0");
  if (!finiteNonNegative(profile.overheadSeconds))
    throw std::invalid_argument("cost profile: the per-task overhead must be finite and >= 0");
  if (!(profile.splitRepeatedFraction >= 0 && profile.splitRepeatedFraction <= 1))
    throw std::invalid_argument("cost profile: the repeated fraction of a split task must be in [0, 1]");
  const double total = sumOfCosts(profile);
  if (!(total > 0) || !std::isfinite(total))
    throw std::invalid_argument("cost profile: the serial time must be finite and > 0");
}

double serialSeconds(const CostProfile& profile) {
  checkProfile(profile);
  return sumOfCosts(profile);
}

std::vector<Task> profileTasks(const CostProfile& profile, int k) {
  checkProfile(profile);
  std::vector<Task> whole;
  for (const auto& kc : profile.kinds)
    for (int i = 0; i < kc.count; ++i) {
      Task t;
      t.id = fmt::format("{}{}", toString(kc.kind), i + 1);  // not string + string: GCC 12 warns falsely (-Wrestrict)
      t.kind = kc.kind;
      t.expectedSeconds = kc.seconds;
      whole.push_back(std::move(t));
    }
  // splitTasks cuts each R task into k parts of c/k; the repeated share and the overhead are this
  // profile's own model, applied on top.
  std::vector<Task> tasks = splitTasks(whole, k);
  const double f = profile.splitRepeatedFraction;
  for (auto& t : tasks) {
    if (t.parts > 1) t.expectedSeconds = t.expectedSeconds * t.parts * f + t.expectedSeconds * (1 - f);
    t.expectedSeconds += profile.overheadSeconds;
  }
  return tasks;
}

}  // namespace hemoloop::parallel
