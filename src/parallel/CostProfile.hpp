#pragma once
// A cycle iteration described by its task costs alone, for the ScheduleSimulator: how many tasks
// of each kind there are, what one costs, how a split R task's cost divides, and a per-task
// overhead. The paper's Table 4 (bench/paper_table4.json) is one such profile. Reading one from
// a file is io::readCostProfile's business; this layer takes the plain struct.
//
// Costs of one task as the simulator replays it (c: the kind's seconds, o: overheadSeconds,
// f: splitRepeatedFraction, k: the split):
//   F, C, H, and R unsplit (k = 1):  c + o
//   each of the k parts of an R task: c·(f + (1 − f)/k) + o
// f = 0 is the paper's interval partitioning: the time samples, and with them the Newton solves,
// divide evenly. f > 0 models work every part repeats (set-up not proportional to its samples);
// o models a cost every task run pays (dispatch, copying its inputs), so splitting pays it k times.
//
// The serial time T(1) is that of the unsplit set, Σ count·(c + o): the paper's "serial
// computation", against which every algorithm's S and E are taken.

#include <vector>

#include "parallel/Task.hpp"

namespace hemoloop::parallel {

struct KindCost {
  TaskKind kind = TaskKind::F;
  int count = 0;         ///< tasks of this kind, ≥ 0
  double seconds = 0.0;  ///< cost of one (unsplit) task, finite and ≥ 0
};

struct CostProfile {
  std::vector<KindCost> kinds;         ///< in submission order (steal replays it; sjf/lpt break ties by it)
  double splitRepeatedFraction = 0.0;  ///< f, in [0, 1]
  double overheadSeconds = 0.0;        ///< o, finite and ≥ 0
};

/// Throws std::invalid_argument unless counts ≥ 0, costs and o finite and ≥ 0, f in [0, 1], and
/// T(1) > 0 (a speed-up needs some work).
void checkProfile(const CostProfile& profile);

/// T(1) = Σ count·(seconds + o) of the unsplit set. Checks the profile.
double serialSeconds(const CostProfile& profile);

/// The timing-only task set with every R task cut into k parts (splitTasks), ids "F1", "R7[2/4]",
/// expectedSeconds as above, no work. k = 1: unsplit. Checks the profile; k < 1 is
/// std::invalid_argument.
std::vector<Task> profileTasks(const CostProfile& profile, int k);

}  // namespace hemoloop::parallel
