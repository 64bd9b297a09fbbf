#pragma once
// The last cycle's 0D states as CSV (SI units), beside probes.csv:
//   beds.csv   long form: bed,t_s,P_al_Pa,P_cp_Pa,P_vn_Pa,Q_al_m3_s,Q_cp_m3_s,Q_vn_m3_s
//   heart.csv  one row per sample: t_s, P_<chamber>_Pa, V_<chamber>_m3 (ra rv la lv),
//              Q_<valve>_m3_s (tricuspid pulmonary mitral aortic), P_pulm_<id>_Pa
// Both written atomically into the run's folder (OutputDir::write), every `every`-th sample of
// the record (the model's csv_interval_s over its output_interval_s).
#include <string>
#include <vector>

#include "coupling/CycleRecord.hpp"
#include "io/OutputDir.hpp"

namespace hemoloop::io {

void writeBedsCsv(const OutputDir& dir, const std::string& name, const coupling::CycleRecord& r,
                  const std::vector<std::string>& bedIds, std::size_t every = 1);
void writeHeartCsv(const OutputDir& dir, const std::string& name, const coupling::CycleRecord& r,
                   const std::vector<std::string>& pulmonaryIds, std::size_t every = 1);

}  // namespace hemoloop::io
