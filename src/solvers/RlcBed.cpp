#include "solvers/RlcBed.hpp"

namespace hemoloop::solvers {

RlcBed::RlcBed(std::array<RlcCompartment, 3> c, double Rin, State initial) : c_(c), Rin_(Rin), s_(initial) {
  // Algebraic branches start consistent with the pressures.
  for (int k = 0; k < 2; ++k)
    if (c_[k].L == 0.0) s_.Q[k] = flow(s_, k);
}

RlcBed RlcBed::fromSpec(const model::BedSpec& s) {
  std::array<RlcCompartment, 3> c;
  State init;
  for (int k = 0; k < 3; ++k) {
    c[k] = {s.c[k].R, s.c[k].L, s.c[k].C};
    init.P[k] = s.c[k].Pinit;
  }
  for (int k = 0; k < 2; ++k) init.Q[k] = (init.P[k] - init.P[k + 1]) / c[k].R;
  init.Q[2] = init.Q[1];
  return RlcBed(c, s.Rin, init);
}

double RlcBed::flow(const State& s, int k) const {
  if (k == 2 || c_[k].L > 0.0) return s.Q[k];
  return (s.P[k] - s.P[k + 1]) / c_[k].R;
}

RlcBed::State RlcBed::rate(const State& s, double Qin) const {
  State d;
  const double q0 = flow(s, 0), q1 = flow(s, 1), q2 = s.Q[2];
  d.P[0] = (Qin - q0) / c_[0].C;
  d.P[1] = (q0 - q1) / c_[1].C;
  d.P[2] = (q1 - q2) / c_[2].C;
  const double q[2] = {q0, q1};
  for (int k = 0; k < 2; ++k) d.Q[k] = c_[k].L > 0.0 ? (s.P[k] - s.P[k + 1] - c_[k].R * q[k]) / c_[k].L : 0.0;
  d.Q[2] = 0.0;  // the venule branch is advanced with the vein (setVenuleOutflowPressure)
  return d;
}

void RlcBed::advanceCompartments(double dt, double Qin) {
  auto axpy = [](const State& a, double h, const State& d) {
    State r;
    for (int k = 0; k < 3; ++k) r.P[k] = a.P[k] + h * d.P[k], r.Q[k] = a.Q[k] + h * d.Q[k];
    return r;
  };
  const State k1 = rate(s_, Qin);
  const State k2 = rate(axpy(s_, 0.5 * dt, k1), Qin);
  const State k3 = rate(axpy(s_, 0.5 * dt, k2), Qin);
  const State k4 = rate(axpy(s_, dt, k3), Qin);
  for (int k = 0; k < 3; ++k) {
    s_.P[k] += dt / 6.0 * (k1.P[k] + 2 * k2.P[k] + 2 * k3.P[k] + k4.P[k]);
    s_.Q[k] += dt / 6.0 * (k1.Q[k] + 2 * k2.Q[k] + 2 * k3.Q[k] + k4.Q[k]);
  }
  lastOutVolume_ = dt * s_.Q[2];  // held over the step
  for (int k = 0; k < 2; ++k)
    if (c_[k].L == 0.0) s_.Q[k] = flow(s_, k);
}

RlcBed::VenuleCoupling RlcBed::venuleCoupling(double dt) const {
  const auto& v = c_[2];
  if (v.L == 0.0) return {1.0 / v.R, s_.P[2]};
  // Q = (Q^n + Δt/L (P_vn − P)) / (1 + Δt R/L) = G (Ps − P)
  const double den = 1.0 + dt * v.R / v.L;
  const double G = dt / v.L / den;
  return {G, s_.P[2] + s_.Q[2] / den / G};
}

void RlcBed::setVenuleOutflowPressure(double dt, double Pout) {
  const auto vc = venuleCoupling(dt);
  s_.Q[2] = vc.G * (vc.Ps - Pout);
}

void RlcBed::advance(double dt, double Qin, double Pout) {
  advanceCompartments(dt, Qin);
  setVenuleOutflowPressure(dt, Pout);
}

}  // namespace hemoloop::solvers
