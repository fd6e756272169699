#include "dem/cg/sources.hpp"

namespace cvd::cg {
namespace {

Segment make_segment(const Vec3& start, const Vec3& branch, const Vec3& force) {
  Segment g;
  g.start = start;
  g.branch = make_branch(branch);
  g.end = {start[0] - branch[0], start[1] - branch[1], start[2] - branch[2]};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) g.values[3 * a + b] = force[a] * branch[b];
  return g;
}

}  // namespace

std::vector<Segment> contact_segments(const dem::Snapshot& s, bool include_walls) {
  std::vector<Segment> out;
  out.reserve(s.contacts.size() + (include_walls ? s.wall_contacts.size() : 0));
  for (const auto& c : s.contacts) out.push_back(make_segment(s.position.at(c.i), c.branch, c.force));
  if (include_walls)
    for (const auto& c : s.wall_contacts)
      out.push_back(make_segment(s.position.at(c.i), c.branch, c.force));
  return out;
}

std::vector<ParticleSource> particle_sources(const dem::Snapshot& s) {
  std::vector<ParticleSource> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double m = s.mass.at(i);
    const Vec3 v = s.velocity.empty() ? Vec3{} : s.velocity[i];
    auto& q = out[i].values;
    out[i].start = out[i].end = s.position[i];
    q = {m, m * v[0], m * v[1], m * v[2], m * v[0] * v[0], m * v[1] * v[1],
         m * v[2] * v[2], m * v[0] * v[1], m * v[0] * v[2], m * v[1] * v[2]};
  }
  return out;
}

}  // namespace cvd::cg
