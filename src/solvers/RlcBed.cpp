#include "solvers/RlcBed.hpp"

namespace hemoloop::solvers {

RlcBed::RlcBed(std::array<RlcCompartment, 3> c, double Rin, State initial)
    : c_(c), Rin_(Rin), s_(initial), lastPout_(initial.P[2]) {
  // Algebraic branches start consistent with the pressures.
  for (int k = 0; k < 3; ++k)
    if (c_[k].L == 0.0) s_.Q[k] = flow(s_, k, lastPout_);
}

double RlcBed::flow(const State& s, int k, double Pout) const {
  if (c_[k].L > 0.0) return s.Q[k];
  const double down = k < 2 ? s.P[k + 1] : Pout;
  return (s.P[k] - down) / c_[k].R;
}

RlcBed::State RlcBed::rate(const State& s, double Qin, double Pout) const {
  State d;
  const double q0 = flow(s, 0, Pout), q1 = flow(s, 1, Pout), q2 = flow(s, 2, Pout);
  d.P[0] = (Qin - q0) / c_[0].C;
  d.P[1] = (q0 - q1) / c_[1].C;
  d.P[2] = (q1 - q2) / c_[2].C;
  const double q[3] = {q0, q1, q2};
  for (int k = 0; k < 3; ++k) {
    const double down = k < 2 ? s.P[k + 1] : Pout;
    d.Q[k] = c_[k].L > 0.0 ? (s.P[k] - down - c_[k].R * q[k]) / c_[k].L : 0.0;
  }
  return d;
}

void RlcBed::advance(double dt, double Qin, double Pout) {
  auto axpy = [](const State& a, double h, const State& d) {
    State r;
    for (int k = 0; k < 3; ++k) r.P[k] = a.P[k] + h * d.P[k], r.Q[k] = a.Q[k] + h * d.Q[k];
    return r;
  };
  const State k1 = rate(s_, Qin, Pout);
  const State s2 = axpy(s_, 0.5 * dt, k1);
  const State k2 = rate(s2, Qin, Pout);
  const State s3 = axpy(s_, 0.5 * dt, k2);
  const State k3 = rate(s3, Qin, Pout);
  const State s4 = axpy(s_, dt, k3);
  const State k4 = rate(s4, Qin, Pout);
  lastOutVolume_ = dt / 6.0 * (flow(s_, 2, Pout) + 2 * flow(s2, 2, Pout) + 2 * flow(s3, 2, Pout) + flow(s4, 2, Pout));
  for (int k = 0; k < 3; ++k) {
    s_.P[k] += dt / 6.0 * (k1.P[k] + 2 * k2.P[k] + 2 * k3.P[k] + k4.P[k]);
    s_.Q[k] += dt / 6.0 * (k1.Q[k] + 2 * k2.Q[k] + 2 * k3.Q[k] + k4.Q[k]);
  }
  lastPout_ = Pout;
  for (int k = 0; k < 3; ++k)
    if (c_[k].L == 0.0) s_.Q[k] = flow(s_, k, Pout);
}

}  // namespace hemoloop::solvers
