#include "io/Checkpoint.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "io/JsonFile.hpp"
#include "io/ProbeCsvWriter.hpp"

namespace hemoloop::io {

namespace {

// Format 02 adds the node-update count (local time stepping) after the step range.
constexpr char kMagic[8] = {'H', 'L', 'C', 'K', 'P', 'T', '0', '2'};

/// The checkpoint's bytes, built in memory and written in one atomic step.
class Out {
 public:
  // n = 0 comes with p = nullptr (an empty vector's data()): passing that to append is undefined.
  void raw(const void* p, std::size_t n) {
    if (n) bytes_.append(static_cast<const char*>(p), n);
  }
  void u64(std::uint64_t x) { raw(&x, sizeof x); }
  void f64(double x) { raw(&x, sizeof x); }
  void vec(const std::vector<double>& v) {
    u64(v.size());
    raw(v.data(), v.size() * sizeof(double));
  }
  void vecs(const std::vector<std::vector<double>>& v) {
    u64(v.size());
    for (const auto& x : v) vec(x);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class In {
 public:
  In(std::FILE* f, std::string path) : f_(f), path_(std::move(path)) {}
  void raw(void* p, std::size_t n) {
    if (n != 0 && std::fread(p, 1, n, f_) != n) throw OutputError(fmt::format("{}: truncated or corrupt checkpoint", path_));
  }
  std::uint64_t u64() {
    std::uint64_t x;
    raw(&x, sizeof x);
    if (x > (1ull << 32)) throw OutputError(fmt::format("{}: corrupt checkpoint (size {})", path_, x));
    return x;
  }
  double f64() {
    double x;
    raw(&x, sizeof x);
    return x;
  }
  std::vector<double> vec() {
    std::vector<double> v(u64());
    raw(v.data(), v.size() * sizeof(double));
    return v;
  }
  std::vector<std::vector<double>> vecs() {
    std::vector<std::vector<double>> v(u64());
    for (auto& x : v) x = vec();
    return v;
  }

 private:
  std::FILE* f_;
  std::string path_;
};

}  // namespace

void writeCheckpoint(const std::string& dir, const coupling::Simulation::PeriodicState& s, const nlohmann::json& info) {
  const std::string path = (std::filesystem::path(dir) / "checkpoint.bin").string();
  Out o;
  o.raw(kMagic, sizeof kMagic);
  o.f64(s.time);
  o.u64(static_cast<std::uint64_t>(s.cyclesDone));
  o.vec(s.J);
  o.vec(s.cycleWallSeconds);
  o.vecs(s.previous.P);
  o.vecs(s.previous.Q);
  o.vecs(s.A);
  o.vecs(s.Q);
  o.vecs(s.coupler);
  o.f64(s.volumeStart);
  o.u64(static_cast<std::uint64_t>(s.steps));
  o.f64(s.wallSeconds);
  o.f64(s.minStep);
  o.f64(s.maxStep);
  o.u64(static_cast<std::uint64_t>(s.nodeUpdates));
  // The state first, then its description: checkpoint.json always describes a complete .bin.
  writeFileAtomically(path, o.bytes());
  nlohmann::json j = info;
  j["cycles_done"] = s.cyclesDone;
  j["time_s"] = s.time;
  writeJsonAtomically((std::filesystem::path(dir) / "checkpoint.json").string(), j);
}

coupling::Simulation::PeriodicState readCheckpoint(const std::string& dir, nlohmann::json& info) {
  const auto jpath = std::filesystem::path(dir) / "checkpoint.json";
  std::ifstream js(jpath);
  if (!js) throw OutputError(fmt::format("no checkpoint in {} (checkpoint.json missing)", dir));
  try {
    info = nlohmann::json::parse(js);
  } catch (const std::exception& e) {
    throw OutputError(fmt::format("{}: unreadable: {}", jpath.string(), e.what()));
  }
  const std::string path = (std::filesystem::path(dir) / "checkpoint.bin").string();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw OutputError(fmt::format("cannot read {}: {}", path, std::strerror(errno)));
  coupling::Simulation::PeriodicState s;
  try {
    In in(f, path);
    char magic[8];
    in.raw(magic, sizeof magic);
    if (std::memcmp(magic, kMagic, 6) == 0 && std::memcmp(magic, kMagic, sizeof magic) != 0)
      throw OutputError(fmt::format("{}: checkpoint format {}{} is not this hemoloop's ({}{}); rerun from the start",
                                    path, magic[6], magic[7], kMagic[6], kMagic[7]));
    if (std::memcmp(magic, kMagic, sizeof magic) != 0) throw OutputError(path + ": not a hemoloop checkpoint");
    s.time = in.f64();
    s.cyclesDone = static_cast<int>(in.u64());
    s.J = in.vec();
    s.cycleWallSeconds = in.vec();
    s.previous.P = in.vecs();
    s.previous.Q = in.vecs();
    s.A = in.vecs();
    s.Q = in.vecs();
    s.coupler = in.vecs();
    s.volumeStart = in.f64();
    s.steps = static_cast<long long>(in.u64());
    s.wallSeconds = in.f64();
    s.minStep = in.f64();
    s.maxStep = in.f64();
    s.nodeUpdates = static_cast<long long>(in.u64());
  } catch (...) {
    std::fclose(f);
    throw;
  }
  std::fclose(f);
  return s;
}

}  // namespace hemoloop::io
