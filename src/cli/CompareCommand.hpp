#pragma once
// `hemoloop compare`: error measures of a probe of probes.csv against a reference CSV.
#include <string>

namespace hemoloop::cli {

struct CompareOptions {
  std::string probes, reference, probe;
  double shift = 0;  ///< reference time shift [s]: compare sim(t) with ref(t + shift)
};

/// Prints ε_RMS, ε_MAX, ε_SYS, ε_DIAS for P, Q and (if the reference has dr_mm) radius change.
/// Exit code 0, or 1 on unreadable/mismatched input.
int compareCommand(const CompareOptions& o);

}  // namespace hemoloop::cli
