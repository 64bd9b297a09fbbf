#include "io/CycleCsv.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>

#include "io/ProbeCsvWriter.hpp"

namespace hemoloop::io {

namespace {
/// A file that reports every failed write, flush and close.
class CsvFile {
 public:
  explicit CsvFile(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw OutputError(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  }
  ~CsvFile() {
    if (f_) std::fclose(f_);
  }
  void put(const std::string& s) {
    if (std::fputs(s.c_str(), f_) < 0) throw OutputError(fmt::format("writing {} failed: {}", path_, std::strerror(errno)));
  }
  void close() {
    const bool bad = std::fflush(f_) != 0 || std::ferror(f_);
    const bool closeBad = std::fclose(f_) != 0;
    f_ = nullptr;
    if (bad || closeBad) throw OutputError(fmt::format("writing {} failed: {}", path_, std::strerror(errno)));
  }

 private:
  std::string path_;
  std::FILE* f_;
};
}  // namespace

void writeBedsCsv(const std::string& path, const coupling::CycleRecord& r, const std::vector<std::string>& ids) {
  CsvFile f(path);
  f.put("bed,t_s,P_al_Pa,P_cp_Pa,P_vn_Pa,Q_al_m3_s,Q_cp_m3_s,Q_vn_m3_s\n");
  for (std::size_t b = 0; b < r.bedP.size(); ++b)
    for (std::size_t k = 0; k < r.samples(); ++k)
      f.put(fmt::format("{},{:.10g},{},{},{},{},{},{}\n", ids[b], r.t[k], r.bedP[b][0][k],
                        r.bedP[b][1][k], r.bedP[b][2][k], r.bedQ[b][0][k], r.bedQ[b][1][k], r.bedQ[b][2][k]));
  f.close();
}

void writeHeartCsv(const std::string& path, const coupling::CycleRecord& r, const std::vector<std::string>& pulm) {
  CsvFile f(path);
  std::string h = "t_s";
  for (const char* c : {"ra", "rv", "la", "lv"}) h += fmt::format(",P_{}_Pa", c);
  for (const char* c : {"ra", "rv", "la", "lv"}) h += fmt::format(",V_{}_m3", c);
  for (const char* v : {"tricuspid", "pulmonary", "mitral", "aortic"}) h += fmt::format(",Q_{}_m3_s", v);
  for (const auto& p : pulm) h += fmt::format(",P_pulm_{}_Pa", p);
  f.put(h + "\n");
  for (std::size_t k = 0; k < r.samples(); ++k) {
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
