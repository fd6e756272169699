#include "dem/snapshot_io.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "dem/binary_file.hpp"

namespace cvd::dem {
namespace {

constexpr char magic[8] = {'C', 'V', 'D', 'S', 'N', 'A', 'P', '\0'};
// Version 2 added the scene's content hash after the byte-order marker;
// version 1 files (no hash) are still read.
constexpr std::uint32_t version = 2;
constexpr std::uint32_t endian_marker = 0x01020304;

using Writer = binary_file::Writer;
using Reader = binary_file::Reader<SnapshotReadError>;

template <typename Record, typename Field>
std::vector<Field> column(const std::vector<Record>& records, Field Record::*member) {
  std::vector<Field> out;
  out.reserve(records.size());
  for (const auto& r : records) out.push_back(r.*member);
  return out;
}

template <typename Record, typename Field>
void fill(std::vector<Record>& records, Field Record::*member, const std::vector<Field>& values) {
  for (std::size_t k = 0; k < records.size(); ++k) records[k].*member = values[k];
}

template <typename Record>
void put_contacts(Writer& w, const std::vector<Record>& c) {
  w.put_array(column(c, &Record::force));
  w.put_array(column(c, &Record::branch));
  w.put_array(column(c, &Record::point));
  std::vector<std::uint8_t> sliding;
  for (const auto& r : c) sliding.push_back(r.sliding ? 1 : 0);
  w.put_array(sliding);
}

template <typename Record>
void get_contacts(Reader& r, std::vector<Record>& c) {
  std::vector<Vec3> v;
  r.get_array(v, c.size()); fill(c, &Record::force, v);
  r.get_array(v, c.size()); fill(c, &Record::branch, v);
  r.get_array(v, c.size()); fill(c, &Record::point, v);
  std::vector<std::uint8_t> sliding;
  r.get_array(sliding, c.size());
  for (std::size_t k = 0; k < c.size(); ++k) c[k].sliding = sliding[k] != 0;
}

}  // namespace

void write_snapshot(const std::string& path, const Snapshot& s) { write_snapshot(path, s, s.scene_hash); }

void write_snapshot(const std::string& path, const Snapshot& s, std::uint64_t scene_hash) {
  const std::uint64_t n = s.size();
  for (const auto* v : {&s.velocity, &s.omega, &s.force, &s.torque})
    if (v->size() != n) throw std::invalid_argument("write_snapshot: per-particle arrays differ in length");
  if (s.radius.size() != n || s.mass.size() != n)
    throw std::invalid_argument("write_snapshot: per-particle arrays differ in length");

  Writer w;
  w.buf.insert(w.buf.end(), magic, magic + sizeof magic);
  w.put(version);
  w.put(endian_marker);
  w.put(scene_hash);
  w.put(s.time);
  w.put(s.step);
  w.put(n);
  w.put(static_cast<std::uint64_t>(s.contacts.size()));
  w.put(static_cast<std::uint64_t>(s.wall_contacts.size()));
  for (const auto* v : {&s.position, &s.velocity, &s.omega, &s.force, &s.torque}) w.put_array(*v);
  w.put_array(s.radius);
  w.put_array(s.mass);
  w.put_array(column(s.contacts, &PairContact::i));
  w.put_array(column(s.contacts, &PairContact::j));
  put_contacts(w, s.contacts);
  w.put_array(column(s.wall_contacts, &WallContact::i));
  w.put_array(column(s.wall_contacts, &WallContact::wall));
  put_contacts(w, s.wall_contacts);
  w.write<std::runtime_error>(path);
}

Snapshot read_snapshot(const std::string& path) {
  Reader r(path, "snapshot", magic);
  const auto file_version = r.get<std::uint32_t>();
  if (file_version != 1 && file_version != version)
    throw SnapshotReadError(path + ": unsupported snapshot version");
  if (r.get<std::uint32_t>() != endian_marker) throw SnapshotReadError(path + ": snapshot of another byte order");
  Snapshot s;
  if (file_version >= 2) s.scene_hash = r.get<std::uint64_t>();
  s.time = r.get<double>();
  s.step = r.get<std::int64_t>();
  const auto n = r.get<std::uint64_t>();
  const auto nc = r.get<std::uint64_t>();
  const auto nw = r.get<std::uint64_t>();
  // Refuse counts the payload cannot hold before allocating anything.
  r.need(n, 15 * sizeof(double) + 2 * sizeof(double));
  for (auto* v : {&s.position, &s.velocity, &s.omega, &s.force, &s.torque}) r.get_array(*v, n);
  r.get_array(s.radius, n);
  r.get_array(s.mass, n);
  r.need(nc, 2 * sizeof(std::int32_t) + 9 * sizeof(double) + 1);
  s.contacts.resize(nc);
  std::vector<std::int32_t> idx;
  r.get_array(idx, nc); fill(s.contacts, &PairContact::i, idx);
  r.get_array(idx, nc); fill(s.contacts, &PairContact::j, idx);
  get_contacts(r, s.contacts);
  r.need(nw, 2 * sizeof(std::int32_t) + 9 * sizeof(double) + 1);
  s.wall_contacts.resize(nw);
  r.get_array(idx, nw); fill(s.wall_contacts, &WallContact::i, idx);
  r.get_array(idx, nw); fill(s.wall_contacts, &WallContact::wall, idx);
  get_contacts(r, s.wall_contacts);
  r.finish();
  for (const auto& c : s.contacts)
    if (c.i < 0 || c.j < 0 || std::uint64_t(c.i) >= n || std::uint64_t(c.j) >= n)
      throw SnapshotReadError(path + ": contact refers to a particle that does not exist");
  for (const auto& c : s.wall_contacts)
    if (c.i < 0 || std::uint64_t(c.i) >= n || c.wall < 0 || c.wall >= wall_count)
      throw SnapshotReadError(path + ": wall contact refers to a particle or wall that does not exist");
  return s;
}

}  // namespace cvd::dem
