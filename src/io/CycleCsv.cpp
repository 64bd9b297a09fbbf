#include "io/CycleCsv.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace hemoloop::io {

namespace {
/// The file's text, built in memory and written in one atomic step.
class CsvFile {
 public:
  CsvFile(const OutputDir& dir, std::string name) : dir_(dir), name_(std::move(name)) {}
  void put(const std::string& s) { text_ += s; }
  void close() { dir_.write(name_, text_); }

 private:
  const OutputDir& dir_;
  std::string name_, text_;
};
}  // namespace

void writeBedsCsv(const OutputDir& dir, const std::string& name, const coupling::CycleRecord& r,
                  const std::vector<std::string>& ids, std::size_t every) {
  every = std::max<std::size_t>(every, 1);
  CsvFile f(dir, name);
  f.put("bed,t_s,P_al_Pa,P_cp_Pa,P_vn_Pa,Q_al_m3_s,Q_cp_m3_s,Q_vn_m3_s\n");
  for (std::size_t b = 0; b < r.bedP.size(); ++b)
    for (std::size_t k = 0; k < r.samples(); k += every)
      f.put(fmt::format("{},{:.10g},{},{},{},{},{},{}\n", ids[b], r.t[k], r.bedP[b][0][k], r.bedP[b][1][k],
                        r.bedP[b][2][k], r.bedQ[b][0][k], r.bedQ[b][1][k], r.bedQ[b][2][k]));
  f.close();
}

void writeHeartCsv(const OutputDir& dir, const std::string& name, const coupling::CycleRecord& r,
                   const std::vector<std::string>& pulm, std::size_t every) {
  every = std::max<std::size_t>(every, 1);
  CsvFile f(dir, name);
  std::string h = "t_s";
  for (const char* c : {"ra", "rv", "la", "lv"}) h += fmt::format(",P_{}_Pa", c);
  for (const char* c : {"ra", "rv", "la", "lv"}) h += fmt::format(",V_{}_m3", c);
  for (const char* v : {"tricuspid", "pulmonary", "mitral", "aortic"}) h += fmt::format(",Q_{}_m3_s", v);
  for (const auto& p : pulm) h += fmt::format(",P_pulm_{}_Pa", p);
  f.put(h + "\n");
  for (std::size_t k = 0; k < r.samples(); k += every) {
    std::string row = fmt::format("{:.10g}", r.t[k]);
    for (int c = 0; c < 4; ++c) row += fmt::format(",{}", r.chamberP[c][k]);
    for (int c = 0; c < 4; ++c) row += fmt::format(",{}", r.chamberV[c][k]);
    for (int c = 0; c < 4; ++c) row += fmt::format(",{}", r.valveQ[c][k]);
    for (const auto& p : r.pulmonaryP) row += fmt::format(",{}", p[k]);
    f.put(row + "\n");
  }
  f.close();
}

}  // namespace hemoloop::io
