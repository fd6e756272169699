// Checkpoints are checked like snapshots: a checksum over the file, and the
// sizes and every index of the lists in range, so that a damaged checkpoint
// is refused (cvd dem exits 2) instead of crashing or resuming silently.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "app/scene.hpp"
#include "dem/checkpoint.hpp"
#include "dem/packing.hpp"
#include "lammps_support.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::dem {
namespace {

namespace fs = std::filesystem;

const char* small = "[box]\nn = 2\nlayers = 2\n";

Checkpoint taken() {
  const DemConfig c = app::parse_scene_string(small, "<test>").dem;
  Engine e(c, fcc_packing(c), 1);
  e.setup();
  e.run(200);
  return capture_checkpoint(e, "scene text", Stage::settle, StageSummary{});
}

using testing_support::read_file;
using testing_support::write_file;

// The message read_checkpoint refuses `path` with ("" when it reads it).
std::string refusal(const std::string& path) {
  try {
    read_checkpoint(path);
  } catch (const CheckpointReadError& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, RoundTripsExactly) {
  const auto dir = testing::fresh_dir("ckpt_roundtrip");
  const Checkpoint c = taken();
  ASSERT_GT(c.lists.pairs.j.size(), 10u);
  write_checkpoint(dir + "/c.bin", c);
  const Checkpoint r = read_checkpoint(dir + "/c.bin");
  EXPECT_EQ(r.scene, c.scene);
  EXPECT_EQ(r.particles.x, c.particles.x);
  EXPECT_EQ(r.lists.pairs.j, c.lists.pairs.j);
  EXPECT_EQ(r.lists.pairs.shear, c.lists.pairs.shear);
  EXPECT_FALSE(fs::exists(dir + "/c.bin.tmp"));
  fs::remove_all(dir);
}

TEST(Checkpoint, EveryBitFlipAndTruncationIsRefused) {
  // Flipping one bit anywhere (a neighbour index, a shear history, a count)
  // or cutting the file anywhere is caught by the checksum.
  const auto dir = testing::fresh_dir("ckpt_flip");
  write_checkpoint(dir + "/c.bin", taken());
  const std::string good = read_file(dir + "/c.bin");
  int accepted = 0, tried = 0;
  for (std::size_t k = 8; k < good.size(); k += 37) {
    std::string bad = good;
    bad[k] = static_cast<char>(bad[k] ^ (1 << (k % 8)));
    write_file(dir + "/bad.bin", bad);
    ++tried;
    if (refusal(dir + "/bad.bin").empty()) ++accepted;
  }
  for (std::size_t len : {std::size_t{0}, std::size_t{7}, good.size() / 2, good.size() - 1}) {
    write_file(dir + "/bad.bin", good.substr(0, len));
    ++tried;
    if (refusal(dir + "/bad.bin").empty()) ++accepted;
  }
  EXPECT_GT(tried, 50);
  EXPECT_EQ(accepted, 0);
  fs::remove_all(dir);
}

TEST(Checkpoint, IndicesOutOfRangeAreRefusedEvenWithAValidChecksum) {
  const auto dir = testing::fresh_dir("ckpt_index");
  const std::string path = dir + "/c.bin";
  auto expect_refused = [&](Checkpoint c, const std::string& text) {
    write_checkpoint(path, c);  // a well-formed file of an inconsistent state
    const std::string msg = refusal(path);
    EXPECT_NE(msg.find(path + ": corrupt checkpoint"), std::string::npos) << text << ": " << msg;
    EXPECT_NE(msg.find(text), std::string::npos) << msg;
  };
  const Checkpoint good = taken();
  Checkpoint c = good;
  c.lists.pairs.j[3] = 1 << 20;
  expect_refused(c, "neighbour entry 3");
  c = good;
  c.lists.pairs.j[5] = -7;
  expect_refused(c, "neighbour entry 5");
  c = good;
  c.lists.pairs.offset[2] = 1000000;
  expect_refused(c, "offsets");
  c = good;
  c.lists.pairs.shear.pop_back();
  expect_refused(c, "pair histories");
  c = good;
  c.lists.walls[0].near.push_back(99999);
  expect_refused(c, "wall list entry 99999");
  c = good;
  c.particles.vz.pop_back();
  expect_refused(c, "per-particle arrays");
  c = good;
  c.stage = static_cast<Stage>(7);
  expect_refused(c, "unknown stage");
  fs::remove_all(dir);
}

TEST(Checkpoint, DemRefusesADamagedCheckpointWithExitTwo) {
  const auto dir = testing::fresh_dir("ckpt_cli");
  std::ofstream(dir + "/scene.toml") << small << "[dem]\nsettle_ke_tol = 1e-6\ncheckpoint_every = 200\n";
  fs::create_directories(dir + "/run/.dem.partial");
  write_checkpoint(dir + "/run/.dem.partial/checkpoint.bin", taken());
  std::string b = read_file(dir + "/run/.dem.partial/checkpoint.bin");
  b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 4);  // one bit in the histories
  write_file(dir + "/run/.dem.partial/checkpoint.bin", b);
  const auto r = testing_support::run_command(std::string(CVD_BINARY) + " dem " + dir + "/scene.toml -o " + dir +
                                              "/run");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(dir + "/run/.dem.partial/checkpoint.bin: checkpoint checksum mismatch"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/run/dem/final.snap"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cvd::dem
