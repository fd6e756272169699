#include "dem/checkpoint.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace cvd::dem {

namespace {

constexpr char magic[8] = {'C', 'V', 'D', 'C', 'K', 'P', 'T', '1'};
constexpr std::uint64_t end_marker = 0x444e454b50434456ULL;

class Out {
 public:
  explicit Out(std::ofstream& f) : f_(f) {}
  template <class T>
  void pod(const T& v) { f_.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    f_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) { vec(std::vector<char>(s.begin(), s.end())); }

 private:
  std::ofstream& f_;
};

class In {
 public:
  In(std::ifstream& f, const std::string& path) : f_(f), path_(path) {}
  template <class T>
  T pod() {
    T v{};
    f_.read(reinterpret_cast<char*>(&v), sizeof(T));
    check();
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (n > (1ULL << 34)) throw std::runtime_error(path_ + ": corrupt checkpoint");
    std::vector<T> v(static_cast<std::size_t>(n));
    f_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    check();
    return v;
  }
  std::string str() {
    const auto v = vec<char>();
    return std::string(v.begin(), v.end());
  }

 private:
  void check() {
    if (!f_) throw std::runtime_error(path_ + ": truncated checkpoint");
  }
  std::ifstream& f_;
  std::string path_;
};

template <class F>
void particle_fields(Particles& p, F&& f) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.fext_z})
    f(*v);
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
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    Out o(f);
    f.write(magic, sizeof magic);
    o.str(c.scene);
    o.pod(static_cast<std::int32_t>(c.stage));
    o.pod(c.settle);
    o.pod(c.step);
    Particles p = c.particles;
    particle_fields(p, [&](std::vector<double>& v) { o.vec(v); });
    o.vec(c.lists.pairs.offset);
    o.vec(c.lists.pairs.j);
    o.vec(c.lists.pairs.shear);
    for (const auto& w : c.lists.walls) {
      o.vec(w.near);
      o.vec(w.shear);
    }
    o.vec(c.lists.x0);
    o.vec(c.lists.y0);
    o.vec(c.lists.z0);
    o.pod(static_cast<std::int64_t>(c.lists.builds));
    o.pod(end_marker);
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path);
  char m[8];
  f.read(m, sizeof m);
  if (!f || std::memcmp(m, magic, sizeof m) != 0)
    throw std::runtime_error(path + ": not a cvd checkpoint");
  In in(f, path);
  Checkpoint c;
  c.scene = in.str();
  c.stage = static_cast<Stage>(in.pod<std::int32_t>());
  c.settle = in.pod<StageSummary>();
  c.step = in.pod<std::int64_t>();
  particle_fields(c.particles, [&](std::vector<double>& v) { v = in.vec<double>(); });
  c.lists.pairs.offset = in.vec<int>();
  c.lists.pairs.j = in.vec<int>();
  c.lists.pairs.shear = in.vec<double>();
  for (auto& w : c.lists.walls) {
    w.near = in.vec<int>();
    w.shear = in.vec<double>();
  }
  c.lists.x0 = in.vec<double>();
  c.lists.y0 = in.vec<double>();
  c.lists.z0 = in.vec<double>();
  c.lists.builds = static_cast<long>(in.pod<std::int64_t>());
  if (in.pod<std::uint64_t>() != end_marker) throw std::runtime_error(path + ": corrupt checkpoint");
  return c;
}

}  // namespace cvd::dem
