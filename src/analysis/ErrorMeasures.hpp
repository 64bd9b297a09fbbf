#pragma once
// Error measures of Xiao et al. 2014 as used by Boileau et al. 2015 (benchmark README):
// over the n reference samples of one cycle,
//   pressure (relative point by point):  ε_RMS = √mean(((s − r)/r)²), ε_MAX = max|s − r|/r,
//                                        ε_SYS = |max s − max r|/max r, ε_DIAS = |min s − min r|/min r
//   flow, radius change (relative to max|r|): the same four with every difference / max|r|.

#include <string>
#include <vector>

namespace hemoloop::analysis {

struct ErrorMeasures {
  double rms = 0, max = 0, sys = 0, dias = 0;
};

enum class Normalisation { PointByPoint, ByMaxAbs };

/// Compares sim (ts, ys) with reference (tr, yr): sim is interpolated linearly at tr.
ErrorMeasures compareSignals(const std::vector<double>& ts, const std::vector<double>& ys,
                             const std::vector<double>& tr, const std::vector<double>& yr, Normalisation n);

/// Linear interpolation in an increasing t at tq (clamped at the ends).
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double tq);

}  // namespace hemoloop::analysis
