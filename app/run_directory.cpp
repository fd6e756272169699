#include "app/run_directory.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "app/errors.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {
std::string canonical_name(const fs::path& dir) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(dir, ec);
  return ec ? fs::absolute(dir).lexically_normal().string() : c.string();
}
}  // namespace

RunDirectoryLock::RunDirectoryLock(const fs::path& dir) : dir_(canonical_name(dir)) {
  const char* held = std::getenv("CVD_LOCKED_RUN_DIR");
  if (held && dir_ == held) return;  // our parent `cvd run` holds it
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UsageError(fmt::format("{}: cannot create the run directory ({})", dir.string(), ec.message()));
  const fs::path lock = dir / ".cvd.lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw UsageError(fmt::format("{}: cannot open the lock file ({})", lock.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw UsageError(fmt::format("{}: another cvd process is writing this run directory (it holds {}); wait for "
                                   "it to finish or give another -o DIR", dir.string(), lock.string()));
    throw UsageError(fmt::format("{}: cannot lock ({})", lock.string(), std::strerror(err)));
  }
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

void RunDirectoryLock::hand_to_children() const { ::setenv("CVD_LOCKED_RUN_DIR", dir_.c_str(), 1); }

fs::path partial_stage_directory(const fs::path& dir, const std::string& name) {
  return dir / ("." + name + ".partial");
}

void commit_stage_directory(const fs::path& dir, const std::string& name) {
  const fs::path partial = partial_stage_directory(dir, name), final_dir = dir / name,
                 old = dir / ("." + name + ".old");
  fs::remove_all(old);
  if (fs::exists(final_dir)) fs::rename(final_dir, old);
  fs::rename(partial, final_dir);
  fs::remove_all(old);
}

std::string scene_content(const std::string& resolved_toml) {
  std::istringstream in(resolved_toml);
  std::string line, out;
  bool header = true;
  while (std::getline(in, line)) {
    if (header && line.rfind('#', 0) == 0) continue;
    header = false;
    out += line + "\n";
  }
  return out;
}

}  // namespace cvd::app
