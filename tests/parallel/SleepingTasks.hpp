#pragma once
// Tasks that sleep a known number of milliseconds: their expected and actual times agree up to
// the scheduler's wake-up overshoot, which makes makespans predictable in timing tests.
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "parallel/Task.hpp"

namespace hemoloop::test {

inline std::vector<parallel::Task> sleepingTasks(const std::vector<int>& millis) {
  std::vector<parallel::Task> out;
  for (std::size_t i = 0; i < millis.size(); ++i) {
    parallel::Task t;
    t.id = "sleep" + std::to_string(i);
    t.expectedSeconds = millis[i] / 1000.0;
    const int ms = millis[i];
    t.work = [ms] { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); };
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace hemoloop::test
