#pragma once
// The first pass of an indicator-dilution curve c(t) sampled at one site (docs/transport.md,
// "Indicator dilution"), with the recirculation separated by a gamma-variate fit
// (Thompson, Starmer, Whalen & McIntosh 1964, Circ Res 14:502):
//
//   c(t) = K (t − t₀)^α exp(−(t − t₀)/β)   for t > t₀,  0 before
//
// fitted by least squares on ln c (weighted by c², which makes it the least squares on c to first
// order) over the curve from its appearance to the fall below `fitFraction` of the peak, t₀
// searched. From the fit (Stewart–Hamilton and Meier–Zierler, Zierler 2000, Ann Biomed Eng 28:836):
//
//   area ∫c dt = K β^(α+1) Γ(α+1),   mean transit time from the injection = t₀ + (α+1) β − t_inj,
//   flow = dose / area,   the fitted peak at t₀ + αβ, K (αβ)^α e^(−α)
//
// The fitted peak is the first pass's maximum with the pulsation averaged out: where a curve
// rises and falls with every beat (the aortic root), the largest sample jumps from one beat to
// the next under a small change, the fit does not.
//
// The appearance time is the first sample above `appearanceFraction` of the peak over the baseline.

#include <vector>

namespace hemoloop::analysis {

struct FirstPassOptions {
  double injectionTime = 0.0;        ///< [s] the middle of the injection
  double baseline = 0.0;             ///< concentration before the indicator arrives
  double appearanceFraction = 0.02;  ///< of the peak over the baseline
  double fitFraction = 0.4;          ///< fit down to this fraction of the peak after it
};

struct FirstPass {
  double appearance = 0;                      ///< [s]
  double peakTime = 0;                        ///< [s] of the sampled maximum
  double peak = 0;                            ///< sampled maximum over the baseline
  bool fitted = false;                        ///< false: too few points after the peak, or no valid gamma variate
  double t0 = 0, alpha = 0, beta = 0, K = 0;  ///< the gamma variate
  double area = 0;                            ///< ∫(c − baseline) dt of the first pass
  double meanTransit = 0;                     ///< [s] from the injection
  double fitResidual = 0;                     ///< RMS of (fit − c) over the fitted points, relative to the peak
  double fitPeakTime = 0, fitPeak = 0;        ///< [s] and value over the baseline of the gamma variate's mode
};

/// The first pass of the curve (t increasing; c over the baseline). Throws std::invalid_argument
/// for mismatched or too short series, non-finite values, or a curve that never rises.
FirstPass firstPass(const std::vector<double>& t, const std::vector<double>& c, const FirstPassOptions& o = {});

}  // namespace hemoloop::analysis
