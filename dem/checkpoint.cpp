#include "dem/checkpoint.hpp"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <stdexcept>

#include "dem/binary_file.hpp"

namespace cvd::dem {

namespace {

// Version 2 closes the file with a checksum (version 1 had none).
constexpr char magic[8] = {'C', 'V', 'D', 'C', 'K', 'P', 'T', '2'};
constexpr char magic_v1[8] = {'C', 'V', 'D', 'C', 'K', 'P', 'T', '1'};
constexpr std::uint64_t end_marker = 0x444e454b50434456ULL;

using Reader = binary_file::Reader<CheckpointReadError>;

template <class F>
void particle_fields(Particles& p, F&& f) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.fext_z})
    f(*v);
}

// Everything a restored engine indexes with must lie in range: the sizes of
// the per-particle arrays, the CSR half list (neighbour_list.hpp: offsets
// from 0 to the entry count, each particle's neighbours ascending and above
// it), the wall lists and every history's length.
void check_consistent(const Checkpoint& c, const Reader& r) {
  if (c.stage != Stage::settle && c.stage != Stage::relax) r.fail("corrupt checkpoint: unknown stage");
  const std::size_t n = c.particles.x.size();
  if (n == 0) r.fail("corrupt checkpoint: no particles");
  Particles p = c.particles;
  particle_fields(p, [&](std::vector<double>& v) {
    if (v.size() != n) r.fail("corrupt checkpoint: per-particle arrays differ in length");
  });
  const auto& l = c.lists;
  if (l.x0.size() != n || l.y0.size() != n || l.z0.size() != n)
    r.fail("corrupt checkpoint: the positions of the last list build are not one per particle");
  const auto& off = l.pairs.offset;
  if (off.size() != n + 1 || off.front() != 0 || static_cast<std::size_t>(off.back()) != l.pairs.j.size())
    r.fail("corrupt checkpoint: the neighbour list's offsets do not match its entries");
  for (std::size_t i = 0; i < n; ++i)
    if (off[i + 1] < off[i]) r.fail("corrupt checkpoint: the neighbour list's offsets decrease");
  for (std::size_t i = 0; i < n; ++i) {
    int last = static_cast<int>(i);
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = l.pairs.j[static_cast<std::size_t>(e)];
      if (j <= last || static_cast<std::size_t>(j) >= n)
        r.fail(fmt::format("corrupt checkpoint: neighbour entry {} of particle {} is {}, not a particle above "
                           "it in ascending order", e, i, j));
      last = j;
    }
  }
  if (l.pairs.shear.size() != 3 * l.pairs.j.size())
    r.fail("corrupt checkpoint: the pair histories are not three per listed pair");
  for (const auto& w : l.walls) {
    if (w.shear.size() != 3 * n) r.fail("corrupt checkpoint: a wall history is not three per particle");
    int last = -1;
    for (int i : w.near) {
      if (i <= last || static_cast<std::size_t>(i) >= n)
        r.fail(fmt::format("corrupt checkpoint: wall list entry {} is not a particle in ascending order", i));
      last = i;
    }
  }
  if (l.builds < 0) r.fail("corrupt checkpoint: negative list build count");
}

}  // namespace

Checkpoint capture_checkpoint(const Engine& e, const std::string& scene, Stage stage,
                              const StageSummary& settle) {
  return {scene, stage, settle, e.step_count(), e.particles(), e.neighbours().state()};
}

void restore_checkpoint(Engine& e, const Checkpoint& c) {
  e.particles() = c.particles;
  e.neighbours().restore(c.lists);
  e.set_step_count(c.step);
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  binary_file::Writer o;
  o.buf.insert(o.buf.end(), magic, magic + sizeof magic);
  o.put_sized(std::vector<char>(c.scene.begin(), c.scene.end()));
  o.put(static_cast<std::int32_t>(c.stage));
  o.put(c.settle);
  o.put(c.step);
  Particles p = c.particles;
  particle_fields(p, [&](std::vector<double>& v) { o.put_sized(v); });
  o.put_sized(c.lists.pairs.offset);
  o.put_sized(c.lists.pairs.j);
  o.put_sized(c.lists.pairs.shear);
  for (const auto& w : c.lists.walls) {
    o.put_sized(w.near);
    o.put_sized(w.shear);
  }
  o.put_sized(c.lists.x0);
  o.put_sized(c.lists.y0);
  o.put_sized(c.lists.z0);
  o.put(static_cast<std::int64_t>(c.lists.builds));
  o.put(end_marker);
  o.write<std::runtime_error>(path);
}

Checkpoint read_checkpoint(const std::string& path) {
  {
    std::ifstream f(path, std::ios::binary);
    char m[8] = {};
    if (f.read(m, sizeof m) && std::memcmp(m, magic_v1, sizeof m) == 0)
      throw CheckpointReadError(path + ": a checkpoint of an older version of cvd (no checksum)");
  }
  Reader in(path, "checkpoint", magic);
  Checkpoint c;
  const auto scene = in.get_sized<char>();
  c.scene.assign(scene.begin(), scene.end());
  c.stage = static_cast<Stage>(in.get<std::int32_t>());
  c.settle = in.get<StageSummary>();
  c.step = in.get<std::int64_t>();
  particle_fields(c.particles, [&](std::vector<double>& v) { v = in.get_sized<double>(); });
  c.lists.pairs.offset = in.get_sized<int>();
  c.lists.pairs.j = in.get_sized<int>();
  c.lists.pairs.shear = in.get_sized<double>();
  for (auto& w : c.lists.walls) {
    w.near = in.get_sized<int>();
    w.shear = in.get_sized<double>();
  }
  c.lists.x0 = in.get_sized<double>();
  c.lists.y0 = in.get_sized<double>();
  c.lists.z0 = in.get_sized<double>();
  c.lists.builds = static_cast<long>(in.get<std::int64_t>());
  if (in.get<std::uint64_t>() != end_marker) in.fail("corrupt checkpoint");
  in.finish();
  check_consistent(c, in);
  return c;
}

}  // namespace cvd::dem
