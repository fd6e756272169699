#include "dem/snapshot_io.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace cvd::dem {
namespace {

constexpr char magic[8] = {'C', 'V', 'D', 'S', 'N', 'A', 'P', '\0'};
constexpr std::uint32_t version = 1;
constexpr std::uint32_t endian_marker = 0x01020304;

// FNV-1a over the payload: cheap, and enough to catch truncation and bit rot.
std::uint64_t fnv1a(const std::vector<char>& bytes, std::size_t begin, std::size_t end) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t k = begin; k < end; ++k) {
    h ^= static_cast<unsigned char>(bytes[k]);
    h *= 1099511628211ULL;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), p, p + sizeof(T));
  }
  template <typename T>
  void put_array(const std::vector<T>& v) {
    const char* p = reinterpret_cast<const char*>(v.data());
    buf.insert(buf.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<char> buf;
};

class Reader {
 public:
  Reader(const std::vector<char>& b, std::string path) : buf(b), path_(std::move(path)) {}
  template <typename T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <typename T>
  void get_array(std::vector<T>& v, std::uint64_t n) {
    need(n * sizeof(T));
    v.resize(n);
    std::memcpy(v.data(), buf.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
  void need(std::uint64_t bytes) const {
    if (bytes > buf.size() - pos) throw SnapshotReadError(path_ + ": truncated snapshot file");
  }
  const std::vector<char>& buf;
  std::size_t pos = 0;

 private:
  std::string path_;
};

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

void write_snapshot(const std::string& path, const Snapshot& s) {
  const std::uint64_t n = s.size();
  for (const auto* v : {&s.velocity, &s.omega, &s.force, &s.torque})
    if (v->size() != n) throw std::invalid_argument("write_snapshot: per-particle arrays differ in length");
  if (s.radius.size() != n || s.mass.size() != n)
    throw std::invalid_argument("write_snapshot: per-particle arrays differ in length");

  Writer w;
  w.buf.insert(w.buf.end(), magic, magic + sizeof magic);
  w.put(version);
  w.put(endian_marker);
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
  w.put(fnv1a(w.buf, 0, w.buf.size()));

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(w.buf.data(), static_cast<std::streamsize>(w.buf.size()));
    if (!out) throw std::runtime_error(tmp + ": cannot write snapshot");
  }
  std::filesystem::rename(tmp, path);
}

Snapshot read_snapshot(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SnapshotReadError(path + ": cannot open snapshot file");
  std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < sizeof magic + 8 || std::memcmp(buf.data(), magic, sizeof magic) != 0)
    throw SnapshotReadError(path + ": not a cvd snapshot file");
  if (fnv1a(buf, 0, buf.size() - 8) != [&] {
        std::uint64_t c;
        std::memcpy(&c, buf.data() + buf.size() - 8, 8);
        return c;
      }())
    throw SnapshotReadError(path + ": snapshot checksum mismatch (truncated or corrupt file)");

  Reader r(buf, path);
  r.pos = sizeof magic;
  if (r.get<std::uint32_t>() != version) throw SnapshotReadError(path + ": unsupported snapshot version");
  if (r.get<std::uint32_t>() != endian_marker) throw SnapshotReadError(path + ": snapshot of another byte order");
  Snapshot s;
  s.time = r.get<double>();
  s.step = r.get<std::int64_t>();
  const auto n = r.get<std::uint64_t>();
  const auto nc = r.get<std::uint64_t>();
  const auto nw = r.get<std::uint64_t>();
  // Refuse counts the payload cannot hold before allocating anything.
  r.need(n * (15 * sizeof(double) + 2 * sizeof(double)));
  for (auto* v : {&s.position, &s.velocity, &s.omega, &s.force, &s.torque}) r.get_array(*v, n);
  r.get_array(s.radius, n);
  r.get_array(s.mass, n);
  r.need(nc * (2 * sizeof(std::int32_t) + 9 * sizeof(double) + 1));
  s.contacts.resize(nc);
  std::vector<std::int32_t> idx;
  r.get_array(idx, nc); fill(s.contacts, &PairContact::i, idx);
  r.get_array(idx, nc); fill(s.contacts, &PairContact::j, idx);
  get_contacts(r, s.contacts);
  r.need(nw * (2 * sizeof(std::int32_t) + 9 * sizeof(double) + 1));
  s.wall_contacts.resize(nw);
  r.get_array(idx, nw); fill(s.wall_contacts, &WallContact::i, idx);
  r.get_array(idx, nw); fill(s.wall_contacts, &WallContact::wall, idx);
  get_contacts(r, s.wall_contacts);
  if (r.pos != buf.size() - 8) throw SnapshotReadError(path + ": trailing bytes in snapshot file");
  for (const auto& c : s.contacts)
    if (c.i < 0 || c.j < 0 || std::uint64_t(c.i) >= n || std::uint64_t(c.j) >= n)
      throw SnapshotReadError(path + ": contact refers to a particle that does not exist");
  for (const auto& c : s.wall_contacts)
    if (c.i < 0 || std::uint64_t(c.i) >= n || c.wall < 0 || c.wall >= wall_count)
      throw SnapshotReadError(path + ": wall contact refers to a particle or wall that does not exist");
  return s;
}

}  // namespace cvd::dem
