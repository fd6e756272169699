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
#include "compare/run_dir_io.hpp"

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

void replace_directory(const fs::path& from, const fs::path& to) {
  const fs::path old = to.parent_path() / ("." + to.filename().string() + ".old");
  fs::remove_all(old);
  if (fs::exists(to)) fs::rename(to, old);
  fs::rename(from, to);
  fs::remove_all(old);
}

void commit_stage_directory(const fs::path& dir, const std::string& name) {
  replace_directory(partial_stage_directory(dir, name), dir / name);
}

StageDirectory::StageDirectory(const fs::path& dir, const std::string& name)
    : dir_(dir), partial_(partial_stage_directory(dir, name)), name_(name) {
  fs::remove_all(partial_);  // what a killed run of the stage left
  fs::create_directories(partial_);
}

StageDirectory::~StageDirectory() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(partial_, ignored);
}

void StageDirectory::commit() {
  commit_stage_directory(dir_, name_);
  committed_ = true;
}

namespace {
// "the one in DIR/scene.resolved.toml" when FILE belongs to the run's own scene.
std::string owner_of(std::uint64_t recorded, const fs::path& dir) {
  const fs::path own = dir / "scene.resolved.toml";
  if (dir.empty() || !fs::exists(own)) return "";
  try {
    if (scene_hash(parse_scene_file(own.string())) == recorded) return ", the one in " + own.string();
  } catch (const std::exception&) {
  }
  return "";
}

// Everything a FEM variant changes (cmd_run.cpp): the material and its constants.
Scene with_material_of(Scene variant, const Scene& scene) {
  variant.fem.material = scene.fem.material;
  variant.fem.youngs_modulus = scene.fem.youngs_modulus;
  variant.fem.poisson_ratio = scene.fem.poisson_ratio;
  variant.fem.c11 = scene.fem.c11;
  variant.fem.c12 = scene.fem.c12;
  variant.fem.c44 = scene.fem.c44;
  return variant;
}
}  // namespace

void check_scene_of(const fs::path& file, std::uint64_t recorded, const Scene& scene, const fs::path& dir) {
  const std::uint64_t own = scene_hash(scene);
  if (recorded == 0 || recorded == own) return;
  throw UsageError(fmt::format(
      "{}: made for another scene{} (content hash {}), not for {} (content hash {}); give the scene it was "
      "made with, or run its stage again for this scene",
      file.string(), owner_of(recorded, dir), scene_hash_text(recorded), scene.source, scene_hash_text(own)));
}

std::uint64_t recorded_scene_hash(const nlohmann::json& summary, const fs::path& file) {
  if (!summary.is_object() || !summary.contains("scene_hash")) return 0;
  const auto& h = summary["scene_hash"];
  std::uint64_t v = 0;
  const std::string text = h.is_string() ? h.get<std::string>() : "";
  if (text.size() != 16 || text.find_first_not_of("0123456789abcdef") != std::string::npos ||
      (v = std::stoull(text, nullptr, 16)) == 0)
    throw UsageError(fmt::format("{}: 'scene_hash' is not a scene's content hash (16 hex digits)", file.string()));
  return v;
}

void check_stage_files(const fs::path& dir, const Scene& scene, bool with_metrics) {
  const auto summary_hash = [](const fs::path& file) {
    try {
      return recorded_scene_hash(compare::read_json(file.string()), file);
    } catch (const compare::InputFileError& e) {
      throw UsageError(e.what());
    }
  };
  std::vector<fs::path> own = {dir / "dem" / "summary.json", dir / "cg" / "summary.json",
                               dir / "fem" / "summary.json", dir / "fit" / "summary.json"};
  if (with_metrics) own.push_back(dir / "compare" / "metrics.json");
  for (const fs::path& f : own)
    if (fs::exists(f)) check_scene_of(f, summary_hash(f), scene, dir);
  for (const char* variant : {"fem_lattice", "fem_fitted"}) {
    const fs::path summary = dir / variant / "summary.json", variant_scene = dir / variant / "scene.resolved.toml";
    if (!fs::exists(summary)) continue;
    if (!fs::exists(variant_scene)) {
      check_scene_of(summary, summary_hash(summary), scene, dir);
      continue;
    }
    const Scene v = parse_scene_file(variant_scene.string());
    check_scene_of(summary, summary_hash(summary), v, {});
    if (scene_hash(with_material_of(v, scene)) != scene_hash(scene))
      throw UsageError(fmt::format("{}: a FEM variant of another scene (it differs from {} in more than the "
                                   "material); run the FEM stages again for this scene",
                                   variant_scene.string(), scene.source));
  }
}

}  // namespace cvd::app
