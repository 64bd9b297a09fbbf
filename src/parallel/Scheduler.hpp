#pragma once
// Schedulers for one cycle iteration: who runs which independent task (Liu & Suito, §5).
//
// All static schedulers here are *list schedulers* (Graham 1966/1969): the tasks are sorted by a
// priority, then each next task in that order goes to the worker that becomes free earliest,
// judged by the expected times. Ties are broken deterministically: among equally free workers the
// lowest index wins, and tasks of equal priority keep their submission order (stable sort). So a
// plan depends only on the expected times, never on the machine, and the ScheduleSimulator can
// replay it exactly.
//
//   sjf   — shortest expected job first (the paper's M1). As any list schedule:
//           makespan ≤ (2 − 1/p)·OPT. Its weakness: a long task sorted last (typically an R task)
//           starts when everything else is done and runs alone.
//   lpt   — longest expected job first (Graham's LPT): makespan ≤ (4/3 − 1/(3p))·OPT.
//           Tight, e.g. {3,3,2,2,2} on p = 2 gives 7 against OPT = 6.
//   steal — dynamic work stealing with oneTBB: no static plan; the Executor spawns the tasks in
//           submission order into a tbb::task_group inside a tbb::task_arena of p slots and
//           records which slot ran each one. Being work-conserving it obeys the same
//           (2 − 1/p)·OPT bound. Its "plan" (used only by the ScheduleSimulator) is the model of
//           greedy list scheduling in submission order.
//
// The paper's Mk = sjf applied to the tasks after splitTasks(tasks, k) (k = 2, 4, 8, 16), which
// cuts each R task into k sub-interval tasks of expected time / k; lpt + split works the same way.

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "parallel/Task.hpp"

namespace hemoloop::parallel {

/// A static assignment of tasks to p workers.
struct Plan {
  std::vector<std::vector<std::size_t>> lists;  ///< lists[w]: task indices, in run order on w
  std::vector<double> expectedBusySeconds;      ///< per worker: sum of its tasks' expected times
  double expectedMakespanSeconds = 0.0;         ///< max of expectedBusySeconds

  int workers() const { return static_cast<int>(lists.size()); }
};

/// Greedy list scheduling: tasks in `order` (a permutation of 0…n−1), each to the worker with the
/// smallest expected finish time so far (lowest index on ties). Throws std::invalid_argument for
/// p < 1, negative or non-finite times, or an `order` that is not a permutation.
Plan listSchedule(std::span<const double> seconds, std::span<const std::size_t> order, int p);

/// A scheduling policy. A static one (sjf, lpt) is fully described by its priority order; a
/// dynamic one (steal) is run by the Executor without a plan and modelled by its order.
class Scheduler {
 public:
  virtual ~Scheduler() = default;
  virtual std::string name() const = 0;
  /// true: the Executor follows plan(); false: dynamic, plan() is only the simulator's model.
  virtual bool isStatic() const = 0;
  /// The list-scheduling priority: a permutation of task indices, highest priority first.
  virtual std::vector<std::size_t> order(std::span<const double> seconds) const = 0;

  Plan plan(std::span<const double> seconds, int p) const;
  Plan plan(const std::vector<Task>& tasks, int p) const;
};

/// Shortest expected job first (paper's M1).
class SjfScheduler final : public Scheduler {
 public:
  std::string name() const override { return "sjf"; }
  bool isStatic() const override { return true; }
  std::vector<std::size_t> order(std::span<const double> seconds) const override;
};

/// Longest expected job first (Graham's LPT).
class LptScheduler final : public Scheduler {
 public:
  std::string name() const override { return "lpt"; }
  bool isStatic() const override { return true; }
  std::vector<std::size_t> order(std::span<const double> seconds) const override;
};

/// oneTBB work stealing; order() = submission order (the greedy model of it).
class StealScheduler final : public Scheduler {
 public:
  std::string name() const override { return "steal"; }
  bool isStatic() const override { return false; }
  std::vector<std::size_t> order(std::span<const double> seconds) const override;
};

/// The registry: "sjf", "lpt", "steal". Throws std::invalid_argument for an unknown name.
std::shared_ptr<const Scheduler> makeScheduler(std::string_view name);
std::vector<std::string> schedulerNames();

/// The expected times of a task set, in task order.
std::vector<double> expectedSeconds(const std::vector<Task>& tasks);

/// Builds the work of sub-interval `part` of `parts` of an R task (e.g. a closure over the time
/// samples [part·N/parts, (part+1)·N/parts) of that junction).
using PartMaker = std::function<std::function<void()>(const Task& whole, int part, int parts)>;

/// Cuts every R task into k tasks of expectedSeconds / k, in place of the original (so the
/// submission order is kept); ids become "id[i/k]", part/parts are set. Other kinds are copied.
/// Each part's work comes from makePart; without one, an R task must have empty work (a
/// timing-only set for the simulator), else std::invalid_argument. k = 1 copies the set.
std::vector<Task> splitTasks(const std::vector<Task>& tasks, int k, const PartMaker& makePart = {});

}  // namespace hemoloop::parallel
