#include "solvers/Vessel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hemoloop::solvers {

Vessel::Vessel(const model::VesselSpec& spec, const model::Blood& blood, const model::Numerics& num)
    : id_(spec.id),
      name_(spec.name),
      law_(spec.law),
      mode_(num.invariant),
      friction_(physics::Friction::poiseuilleLike(spec.zeta, blood.viscosity, blood.density, spec.frictionSqrtArea)),
      rho_(blood.density),
      length_(spec.length) {
  // Uniform grid with Δx ≤ requested and at least minCells cells.
  n_ = std::max(num.minCells, static_cast<int>(std::ceil(spec.length / num.dx - 1e-9)));
  dx_ = spec.length / n_;
  tapered_ = spec.radiusIn != spec.radiusOut;

  const double drdx = (spec.radiusOut - spec.radiusIn) / spec.length;
  auto fill = [&](double x, Wall& w, double& dA0, double& dK) {
    const double r = spec.radiusIn + drdx * x;
    w.A0 = M_PI * r * r;
    w.P0 = spec.P0;
    dA0 = 2.0 * M_PI * r * drdx;
    if (spec.waveSpeed) {
      w.K = law_.stiffnessFromWaveSpeed(*spec.waveSpeed, rho_);
      dK = 0.0;
    } else {
      w.K = law_.stiffnessFromWall(*spec.youngModulus, *spec.wallThickness, w.A0);
      dK = law_.stiffnessAreaExponent() * w.K * dA0 / w.A0;  // K ∝ A0^m
    }
  };
  const auto nn = static_cast<std::size_t>(n_ + 1);
  wall_.resize(nn);
  dA0_.resize(nn);
  dK_.resize(nn);
  wallH_.resize(nn - 1);
  dA0H_.resize(nn - 1);
  dKH_.resize(nn - 1);
  for (std::size_t i = 0; i < nn; ++i) fill(double(i) * dx_, wall_[i], dA0_[i], dK_[i]);
  for (std::size_t i = 0; i + 1 < nn; ++i) fill((double(i) + 0.5) * dx_, wallH_[i], dA0H_[i], dKH_[i]);

  cN_.resize(nn);
  cH_.resize(nn - 1);
  auto coeff = [&](Coefficients& c, std::size_t i, const Wall& w, double dA0, double dK) {
    c.A0[i] = w.A0;
    c.invA0[i] = 1.0 / w.A0;
    c.KA0r[i] = w.K * w.A0 / rho_;
    c.Tk[i] = dK * w.A0 / rho_;
    c.Ta[i] = w.K * dA0 / rho_;
  };
  for (std::size_t i = 0; i < nn; ++i) coeff(cN_, i, wall_[i], dA0_[i], dK_[i]);
  for (std::size_t i = 0; i + 1 < nn; ++i) coeff(cH_, i, wallH_[i], dA0H_[i], dKH_[i]);
  const bool vein = law_.kind() == physics::LawKind::Vein, sq = spec.frictionSqrtArea;
  static constexpr Kernel kernels[8] = {
      &Vessel::stepInteriorKernel<false, false, false>, &Vessel::stepInteriorKernel<false, false, true>,
      &Vessel::stepInteriorKernel<false, true, false>,  &Vessel::stepInteriorKernel<false, true, true>,
      &Vessel::stepInteriorKernel<true, false, false>,  &Vessel::stepInteriorKernel<true, false, true>,
      &Vessel::stepInteriorKernel<true, true, false>,   &Vessel::stepInteriorKernel<true, true, true>};
  static constexpr RateKernel rateKernels[8] = {
      &Vessel::rateAndFluxesKernel<false, false, false>, &Vessel::rateAndFluxesKernel<false, false, true>,
      &Vessel::rateAndFluxesKernel<false, true, false>,  &Vessel::rateAndFluxesKernel<false, true, true>,
      &Vessel::rateAndFluxesKernel<true, false, false>,  &Vessel::rateAndFluxesKernel<true, false, true>,
      &Vessel::rateAndFluxesKernel<true, true, false>,   &Vessel::rateAndFluxesKernel<true, true, true>};
  kernel_ = kernels[(vein ? 4 : 0) + (tapered_ ? 2 : 0) + (sq ? 1 : 0)];
  rateKernel_ = rateKernels[(vein ? 4 : 0) + (tapered_ ? 2 : 0) + (sq ? 1 : 0)];

  A.resize(nn);
  Q.assign(nn, spec.initialFlow);
  for (std::size_t i = 0; i < nn; ++i) A[i] = wall_[i].A0;
  G_.resize(nn);
  S_.resize(nn);
  Ah_.resize(nn - 1);
  Qh_.resize(nn - 1);
  Gh_.resize(nn - 1);
  Sh_.resize(nn - 1);
  rate_.resize(nn);
}

Vessel::Sample Vessel::sampleAt(double x) const {
  const double s = std::clamp(x / dx_, 0.0, double(n_));
  int i = std::min(static_cast<int>(s), n_ - 1);
  const double th = s - i;
  const double Ai = (1 - th) * A[i] + th * A[i + 1];
  const double Qi = (1 - th) * Q[i] + th * Q[i + 1];
  const double Pi = (1 - th) * pressure(i) + th * pressure(i + 1);
  return {Ai, Qi, Pi};
}

namespace {

/// (|u| + c) at one point, with c² = (K/ρ) a ψ'(a) written out per law (as TubeLaw::waveSpeed:
/// ½√a for the artery, 10 a¹⁰ + 1.5 a^{−3/2} for the vein) so the loops vectorise.
template <bool Vein>
inline double characteristicSpeed(double A, double Q, double invA0, double KA0r) {
  const double a = A * invA0;
  const double s = std::sqrt(a);
  double apsiPrime;
  if constexpr (Vein) {
    const double a2 = a * a, a4 = a2 * a2, a10 = a4 * a4 * a2;
    apsiPrime = 10.0 * a10 + 1.5 / (a * s);
  } else {
    apsiPrime = 0.5 * s;
  }
  return std::abs(Q / A) + std::sqrt(KA0r * invA0 * apsiPrime);
}

/// (|u| + c) at n points into r; the maximum is taken afterwards.
template <bool Vein>
void characteristicSpeeds(int n, const double* __restrict A, const double* __restrict Q, const double* __restrict invA0,
                          const double* __restrict KA0r, double* __restrict r) {
  for (int i = 0; i < n; ++i) r[i] = characteristicSpeed<Vein>(A[i], Q[i], invA0[i], KA0r[i]);
}

/// The largest of r[0 … n−1], NaN if any is NaN (the caller's step check then fails loudly).
double maxOrNaN(int n, const double* r) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = r[i] > m || r[i] != r[i] ? r[i] : m;
  return m;
}

}  // namespace

double Vessel::maxCharacteristicRate() const { return maxCharacteristicRate(0, n_); }

double Vessel::maxCharacteristicRate(int first, int last) const {
  const int n = last - first + 1;
  double* r = rate_.data();
  const auto i = static_cast<std::size_t>(first);
  if (law_.kind() == physics::LawKind::Vein)
    characteristicSpeeds<true>(n, &A[i], &Q[i], &cN_.invA0[i], &cN_.KA0r[i], r);
  else
    characteristicSpeeds<false>(n, &A[i], &Q[i], &cN_.invA0[i], &cN_.KA0r[i], r);
  return maxOrNaN(n, r) / dx_;
}

int Vessel::fastestNode() const {
  int best = 0;
  double m = -1.0;
  for (int i = 0; i <= n_; ++i) {
    const double r = std::abs(Q[i] / A[i]) + waveSpeed(i);
    if (r > m) m = r, best = i;
  }
  return best;
}

double Vessel::invariantSource(int i, double sign, double c, double g) const {
  const Wall& w = wall_[i];
  const double Ai = A[i], u = Q[i] / Ai;
  double s = -friction_(Ai, Q[i], w.A0) / Ai;
  if (!tapered_) return s;
  // ∂P/∂x|_A = K' ψ(a) − K a ψ'(a) A0'/A0;  ∂Γ/∂x|_A = (K'/2K) Γ − A Γ'(A) A0'/A0 (Γ ∝ √K·G(a)).
  const double a = Ai / w.A0;
  const double dPdx = dK_[i] * law_.psi(a) - w.K * law_.apsiPrime(a) * dA0_[i] / w.A0;
  // Γ'(A) is c/A but for the paper's venous Γ (TubeLaw::dGammadA).
  const double dG = law_.kind() == physics::LawKind::Artery || mode_ == physics::InvariantMode::Exact
                        ? c / Ai
                        : law_.dGammadA(Ai, w, rho_, mode_);
  const double dGdx = 0.5 * dK_[i] / w.K * g - Ai * dG * dA0_[i] / w.A0;
  const double lambda = u + sign * c;
  return s - dPdx / rho_ + sign * lambda * dGdx;
}

void Vessel::computeOutgoingInvariants(double dt) {
  // c and Γ of the two nodes at each end, each evaluated once (the foot, the invariants and their
  // sources all use them; c of the inner nodes only a taper's source).
  const int N = n_;
  const double c0 = waveSpeed(0), cN = waveSpeed(N);
  const double c1 = tapered_ ? waveSpeed(1) : 0.0, cM = tapered_ ? waveSpeed(N - 1) : 0.0;
  const double g0 = gamma(0, A[0]), g1 = gamma(1, A[1]), gM = gamma(N - 1, A[N - 1]), gN = gamma(N, A[N]);
  // Inlet: backward characteristic λ_b = u − c < 0 reaches x = 0 from x = −λ_b Δt.
  {
    const double u0 = Q[0] / A[0];
    const double th = std::clamp(-(u0 - c0) * dt / dx_, 0.0, 1.0);
    const double w0 = u0 - g0;
    const double w1 = Q[1] / A[1] - g1;
    const double s0 = invariantSource(0, -1.0, c0, g0), s1 = invariantSource(1, -1.0, c1, g1);
    const double sFoot = (1 - th) * s0 + th * s1;
    wIn_ = (1 - th) * w0 + th * w1 + 0.5 * dt * (sFoot + s0);
  }
  // Outlet: forward characteristic λ_f = u + c > 0 reaches x = L from x = L − λ_f Δt.
  {
    const double uN = Q[N] / A[N];
    const double th = std::clamp((uN + cN) * dt / dx_, 0.0, 1.0);
    const double wN = uN + gN;
    const double wM = Q[N - 1] / A[N - 1] + gM;
    const double sN = invariantSource(N, 1.0, cN, gN), sM = invariantSource(N - 1, 1.0, cM, gM);
    const double sFoot = (1 - th) * sN + th * sM;
    wOut_ = (1 - th) * wN + th * wM + 0.5 * dt * (sFoot + sN);
  }
}

namespace {

/// Momentum flux G = Q²/A + B̃ and source S = −f + s_taper at one point, for one law, with the
/// per-point coefficients of Vessel::Coefficients. The same expressions as TubeLaw::phi, psi,
/// taperSource and Friction, with the exponents written out (no pow, one sqrt, two divisions)
/// so the loops vectorise.
template <bool Vein, bool Tapered, bool SqrtFriction>
inline void fluxAndSource(double A, double Q, double invA0, double KA0r, double Tk, double Ta, double fc, double& G,
                          double& S) {
  const double a = A * invA0;
  const double s = std::sqrt(a);
  const double invS = 1.0 / s;
  const double invA = invS * invS * invA0;  // 1/A = 1/(a A0): one division for both
  double dphi, apsi;                        // φ(1) − φ(a), a ψ(a)
  if constexpr (Vein) {
    const double a2 = a * a, a4 = a2 * a2, a10 = a4 * a4 * a2;
    dphi = (10.0 / 11.0 - 3.0) - ((10.0 / 11.0) * a10 * a - 3.0 * invS);
    apsi = a10 * a - invS;  // a^11 − a^{-1/2}
  } else {
    dphi = 1.0 / 3.0 - a * s * (1.0 / 3.0);
    apsi = a * s - a;
  }
  G = Q * Q * invA - KA0r * dphi;
  double f = fc * Q * invA;
  if constexpr (SqrtFriction) f *= s;
  if constexpr (Tapered)
    S = -f - (Tk * (apsi + dphi) + Ta * dphi);
  else {
    (void)apsi, (void)Tk, (void)Ta;
    S = -f;
  }
}

/// Fluxes and sources at n points. restrict on parameters (GCC honours it there, not on local
/// pointers) lets the loop vectorise without run-time alias checks.
template <bool Vein, bool Tapered, bool SqrtFriction>
void fluxesAndSources(int n, const double* __restrict A, const double* __restrict Q, const double* __restrict invA0,
                      const double* __restrict KA0r, const double* __restrict Tk, const double* __restrict Ta,
                      double fc, double* __restrict G, double* __restrict S) {
  for (int i = 0; i < n; ++i)
    fluxAndSource<Vein, Tapered, SqrtFriction>(A[i], Q[i], invA0[i], KA0r[i], Tk[i], Ta[i], fc, G[i], S[i]);
}

/// fluxesAndSources and characteristicSpeeds in one pass (they share a = A/A0 and √a).
template <bool Vein, bool Tapered, bool SqrtFriction>
void fluxesSourcesAndSpeeds(int n, const double* __restrict A, const double* __restrict Q,
                            const double* __restrict invA0, const double* __restrict KA0r, const double* __restrict Tk,
                            const double* __restrict Ta, double fc, double* __restrict G, double* __restrict S,
                            double* __restrict r) {
  for (int i = 0; i < n; ++i) {
    // Through locals: with the outputs written in place GCC 12 does not vectorise this loop.
    const double a = A[i], q = Q[i], ia = invA0[i], k = KA0r[i];
    double g, src;
    fluxAndSource<Vein, Tapered, SqrtFriction>(a, q, ia, k, Tk[i], Ta[i], fc, g, src);
    G[i] = g, S[i] = src;
    r[i] = characteristicSpeed<Vein>(a, q, ia, k);
  }
}

/// Half step of eq. 18 (A as a deviation from rest).
void halfStep(int n, double r, double dt, const double* __restrict A, const double* __restrict Q,
              const double* __restrict G, const double* __restrict S, const double* __restrict nA0,
              const double* __restrict hA0, double* __restrict Ah, double* __restrict Qh) {
  for (int i = 0; i < n; ++i) {
    Ah[i] = hA0[i] + 0.5 * ((A[i] - nA0[i]) + (A[i + 1] - nA0[i + 1])) - 0.5 * r * (Q[i + 1] - Q[i]);
    Qh[i] = 0.5 * (Q[i] + Q[i + 1]) - 0.5 * r * (G[i + 1] - G[i]) + 0.25 * dt * (S[i] + S[i + 1]);
  }
}

/// Full step of eq. 20 at nodes 1 … n−1.
void fullStep(int n, double r, double dt, const double* __restrict Qh, const double* __restrict Gh,
              const double* __restrict Sh, double* __restrict A, double* __restrict Q) {
  for (int i = 1; i < n; ++i) {
    A[i] -= r * (Qh[i] - Qh[i - 1]);
    Q[i] += -r * (Gh[i] - Gh[i - 1]) + 0.5 * dt * (Sh[i] + Sh[i - 1]);
  }
}

}  // namespace

template <bool Vein, bool Tapered, bool SqrtFriction>
void Vessel::stepInteriorKernel(double dt) {
  const int N = n_;
  const double r = dt / dx_;
  const double fc = friction_.coefficient;
  if (!fluxesReady_)
    fluxesAndSources<Vein, Tapered, SqrtFriction>(N + 1, A.data(), Q.data(), cN_.invA0.data(), cN_.KA0r.data(),
                                                  cN_.Tk.data(), cN_.Ta.data(), fc, G_.data(), S_.data());
  fluxesReady_ = false;
  // Half step at i + 1/2 (eq. 18), A averaged as a deviation from rest so that A = A0(x) gives A0
  // at the half node exactly (A0 is quadratic in x for a linear radius taper).
  halfStep(N, r, dt, A.data(), Q.data(), G_.data(), S_.data(), cN_.A0.data(), cH_.A0.data(), Ah_.data(), Qh_.data());
  fluxesAndSources<Vein, Tapered, SqrtFriction>(N, Ah_.data(), Qh_.data(), cH_.invA0.data(), cH_.KA0r.data(),
                                                cH_.Tk.data(), cH_.Ta.data(), fc, Gh_.data(), Sh_.data());
  // Full step at nodes 1 … N−1 (eq. 20).
  fullStep(N, r, dt, Qh_.data(), Gh_.data(), Sh_.data(), A.data(), Q.data());
}

template <bool Vein, bool Tapered, bool SqrtFriction>
double Vessel::rateAndFluxesKernel() {
  fluxesSourcesAndSpeeds<Vein, Tapered, SqrtFriction>(n_ + 1, A.data(), Q.data(), cN_.invA0.data(), cN_.KA0r.data(),
                                                      cN_.Tk.data(), cN_.Ta.data(), friction_.coefficient, G_.data(),
                                                      S_.data(), rate_.data());
  const double rate = maxOrNaN(n_ + 1, rate_.data()) / dx_;
  fluxesReady_ = std::isfinite(rate);  // else the caller stops: no step follows
  return rate;
}

void Vessel::stepInterior(double dt) { (this->*kernel_)(dt); }

double Vessel::maxCharacteristicRateAndFluxes() { return (this->*rateKernel_)(); }

bool Vessel::allPhysical(int first, int last) const {
  // Branch-free in doubles, so that it vectorises (GCC 12 does not with a bool): A ≤ 0 or NaN
  // adds 1, a NaN or infinity in A or Q makes x·0 and so the sum NaN.
  const double* a = A.data();
  const double* q = Q.data();
  double bad = 0.0;
  for (int i = first; i <= last; ++i) bad += (a[i] > 0.0 ? 0.0 : 1.0) + a[i] * 0.0 + q[i] * 0.0;
  return bad == 0.0;
}

double Vessel::volume() const {
  double s = 0.5 * (A.front() + A.back());
  for (int i = 1; i < n_; ++i) s += A[i];
  return s * dx_;
}

double Vessel::referenceVolume() const {
  double s = 0.5 * (wall_.front().A0 + wall_.back().A0);
  for (int i = 1; i < n_; ++i) s += wall_[i].A0;
  return s * dx_;
}

int Vessel::firstBadNode() const {
  for (int i = 0; i <= n_; ++i)
    if (!physicalAt(i)) return i;
  return -1;
}

}  // namespace hemoloop::solvers
