#pragma once
// SIGINT and SIGTERM as a stop request: every command that runs for long polls the flag at its
// safe points (a coupling step, an iteration, a measurement, a model file) and exits 130.

#include <atomic>

namespace hemoloop::cli {

/// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>& installStopSignals();

/// The exit code of a command stopped by SIGINT/SIGTERM.
constexpr int kInterruptedExit = 130;

}  // namespace hemoloop::cli
