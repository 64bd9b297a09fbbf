#include "coupling/CycleRecord.hpp"

namespace hemoloop::coupling {

void CycleRecord::clear() {
  t.clear();
  auto clear3 = [](std::vector<std::array<Series, 3>>& v) {
    for (auto& a : v)
      for (auto& s : a) s.clear();
  };
  clear3(P), clear3(Q), clear3(A), clear3(bedP), clear3(bedQ);
  for (auto* arr : {&chamberP, &chamberV, &valveQ})
    for (auto& s : *arr) s.clear();
  for (auto* v : {&pulmonaryP, &probeP, &probeQ, &probeA})
    for (auto& s : *v) s.clear();
}

analysis::CycleSignals CycleRecord::convergenceSignals() const {
  analysis::CycleSignals c;
  for (std::size_t v = 0; v < P.size(); ++v)
    for (int s = 0; s < 3; ++s) c.P.push_back(P[v][s]), c.Q.push_back(Q[v][s]);
  for (std::size_t b = 0; b < bedP.size(); ++b)
    for (int k = 0; k < 3; ++k) c.P.push_back(bedP[b][k]), c.Q.push_back(bedQ[b][k]);
  if (hasHeart) {
    // Each chamber's P with the flow through its outflow valve (ra→tricuspid, rv→pulmonary,
    // la→mitral, lv→aortic): the enum orders coincide.
    for (int k = 0; k < 4; ++k) c.P.push_back(chamberP[k]), c.Q.push_back(valveQ[k]);
  }
  return c;
}

}  // namespace hemoloop::coupling
