#pragma once
// A run's output folder, opened once and used by descriptor: every file in it is created under a
// random temporary name with O_EXCL | O_NOFOLLOW and renamed into place (renameat replaces a
// planted link, it never follows one), so a reader never sees half a file and nothing outside
// the folder can be written through it. One run at a time holds the folder's lock.

#include <string>
#include <vector>

namespace hemoloop::io {

class OutputDir {
 public:
  /// Opens `path` (creating it and its parents when `create`); refuses a path whose last
  /// component is a symbolic link. Throws OutputError naming the folder and the reason.
  static OutputDir open(const std::string& path, bool create);
  /// The folder that holds `filePath`, for writing that one file (the report, a JSON document).
  static OutputDir parentOf(const std::string& filePath);

  OutputDir(OutputDir&& o) noexcept;
  OutputDir& operator=(OutputDir&& o) noexcept;
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  ~OutputDir();

  const std::string& path() const { return path_; }
  int fd() const { return fd_; }
  /// path()/name, for messages and for readers that take a path.
  std::string pathOf(const std::string& name) const;

  /// Writes `bytes` as `name` atomically; throws OutputError naming the file, the operation and
  /// the system's reason, with the temporary removed and any previous `name` intact.
  void write(const std::string& name, const std::string& bytes) const;
  /// Whether an entry `name` exists (a link counts, and is not followed).
  bool exists(const std::string& name) const;
  /// The contents of regular file `name` (not through a link); throws OutputError otherwise.
  std::string read(const std::string& name) const;
  /// Removes `name` if present.
  void remove(const std::string& name) const;

 private:
  OutputDir(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

/// A file written in pieces (probes.csv as the run goes): streamed to a temporary name in the
/// folder and renamed by commit(); destroyed uncommitted, the temporary is removed.
class AtomicFile {
 public:
  AtomicFile(const OutputDir& dir, std::string name);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const char* data, std::size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  /// Flushes, closes and renames into place; throws OutputError (temporary removed) on failure.
  void commit();

 private:
  void flush();
  void fail(const char* op, int err);
  const OutputDir& dir_;
  std::string name_, tmp_;
  int fd_ = -1;
  std::string buf_;
};

/// The folder's lock (DIR/.hemoloop.lock, an advisory flock the kernel releases when the process
/// ends, however it ends), holding the owner's pid. Throws OutputError naming the pid of the run
/// that holds it.
class RunLock {
 public:
  explicit RunLock(const OutputDir& dir);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

/// The files a hemoloop run or scaling run writes into its folder.
const std::vector<std::string>& runOutputFiles();

/// Whether process `pid` is alive (for a status "running" left by a run that crashed).
bool processAlive(long pid);

}  // namespace hemoloop::io
