// Snapshot files: exact round trip, and refusal of truncated or corrupt files.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <unistd.h>

#include "dem/snapshot_io.hpp"

using cvd::Vec3;

using namespace cvd::dem;
namespace fs = std::filesystem;

static Snapshot random_snapshot(int n, int nc, int nw) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v3 = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  Snapshot s;
  s.time = 12.5;
  s.step = 123456789;
  for (int k = 0; k < n; ++k) {
    s.position.push_back(v3()); s.velocity.push_back(v3()); s.omega.push_back(v3());
    s.force.push_back(v3()); s.torque.push_back(v3());
    s.radius.push_back(0.5); s.mass.push_back(1.0 + u(rng));
  }
  for (int k = 0; k < nc; ++k)
    s.contacts.push_back({k % n, (k + 1) % n, v3(), v3(), v3(), k % 3 == 0});
  for (int k = 0; k < nw; ++k) s.wall_contacts.push_back({k % n, k % wall_count, v3(), v3(), v3(), k % 2 == 0});
  return s;
}

// Unique to this process, so that two suites can run at once.
static fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
}

TEST(SnapshotIo, RoundTripIsExact) {
  Snapshot s = random_snapshot(50, 120, 17);
  s.scene_hash = 0x0123456789abcdefULL;
  const auto path = temp_file("cvd_snap_roundtrip.snap");
  write_snapshot(path.string(), s);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  const Snapshot r = read_snapshot(path.string());
  EXPECT_EQ(r.scene_hash, s.scene_hash);
  EXPECT_EQ(r.time, s.time);
  EXPECT_EQ(r.step, s.step);
  ASSERT_EQ(r.size(), s.size());
  EXPECT_EQ(r.position, s.position);
  EXPECT_EQ(r.torque, s.torque);
  EXPECT_EQ(r.mass, s.mass);
  ASSERT_EQ(r.contacts.size(), s.contacts.size());
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    EXPECT_EQ(r.contacts[k].i, s.contacts[k].i);
    EXPECT_EQ(r.contacts[k].j, s.contacts[k].j);
    EXPECT_EQ(r.contacts[k].force, s.contacts[k].force);
    EXPECT_EQ(r.contacts[k].point, s.contacts[k].point);
    EXPECT_EQ(r.contacts[k].sliding, s.contacts[k].sliding);
  }
  ASSERT_EQ(r.wall_contacts.size(), s.wall_contacts.size());
  EXPECT_EQ(r.wall_contacts[5].wall, s.wall_contacts[5].wall);
  EXPECT_EQ(r.wall_contacts[5].branch, s.wall_contacts[5].branch);
  fs::remove(path);
}

// A version 1 file (docs/output.md: no scene hash after the byte-order
// marker), made from a version 2 file by the documented layout, is still
// read: the same state, its scene hash "not recorded".
TEST(SnapshotIo, VersionOneFilesAreStillRead) {
  Snapshot s = random_snapshot(20, 40, 5);
  s.scene_hash = 42;
  const auto path = temp_file("cvd_snap_v1.snap");
  write_snapshot(path.string(), s);
  std::ifstream in(path, std::ios::binary);
  std::vector<char> b((std::istreambuf_iterator<char>(in)), {});
  in.close();
  b.erase(b.begin() + 16, b.begin() + 24);  // magic 8, version 4, marker 4, then the hash
  b.resize(b.size() - 8);                   // the old checksum
  const std::uint32_t v1 = 1;
  std::memcpy(b.data() + 8, &v1, 4);
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64, as documented
  for (const char c : b) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  const char* hp = reinterpret_cast<const char*>(&h);
  b.insert(b.end(), hp, hp + 8);
  std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
  const Snapshot r = read_snapshot(path.string());
  EXPECT_EQ(r.scene_hash, 0u);
  EXPECT_EQ(r.position, s.position);
  EXPECT_EQ(r.contacts.size(), s.contacts.size());
  fs::remove(path);
}

// A full disk (/dev/full answers every write with ENOSPC) is named: the
// file and the cause; nothing is left under the final or the temporary name.
TEST(SnapshotIo, AFullDiskIsNamedAndLeavesNothing) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  const auto path = temp_file("cvd_snap_full.snap");
  const fs::path tmp = path.string() + ".tmp";
  fs::remove(tmp);
  fs::create_symlink("/dev/full", tmp);  // the writer opens PATH.tmp
  try {
    write_snapshot(path.string(), random_snapshot(20, 40, 5));
    ADD_FAILURE() << "the write to a full disk succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.string() + ": cannot write: the disk is full (ENOSPC)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::is_symlink(tmp));
  fs::remove(tmp);
}

TEST(SnapshotIo, TruncatedAndCorruptFilesAreRefused) {
  const auto path = temp_file("cvd_snap_corrupt.snap");
  write_snapshot(path.string(), random_snapshot(10, 20, 5));
  std::vector<char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto rewrite = [&](const std::vector<char>& b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  rewrite(std::vector<char>(bytes.begin(), bytes.begin() + bytes.size() / 2));
  EXPECT_THROW(read_snapshot(path.string()), SnapshotReadError);
  auto flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  rewrite(flipped);
  EXPECT_THROW(read_snapshot(path.string()), SnapshotReadError);
  auto wrong_magic = bytes;
  wrong_magic[0] = 'X';
  rewrite(wrong_magic);
  EXPECT_THROW(read_snapshot(path.string()), SnapshotReadError);
  fs::remove(path);
  EXPECT_THROW(read_snapshot(path.string()), SnapshotReadError);
}
