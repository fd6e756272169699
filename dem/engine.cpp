#include "dem/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <omp.h>

#include "dem/integrator.hpp"

namespace cvd::dem {

int effective_threads(int requested, std::size_t particles) {
  const int wanted = requested > 0 ? requested : omp_get_max_threads();
  const int useful = static_cast<int>(std::max<std::size_t>(1, particles / 2000));
  return std::max(1, std::min(wanted, useful));
}

namespace {

// The threads the engine's loops run on for a request of `requested`
// (0: all cores), one for a box too small to split.
int loop_threads(int requested, std::size_t particles) {
  if (requested > 0) return requested;
  return static_cast<std::int64_t>(particles) < ThreadPicker::fewest_to_split ? 1 : omp_get_max_threads();
}

// The picker for that request: a given count leaves it nothing to choose;
// for 0 it chooses between 1 and `threads` by measured speed, trying first
// the count effective_threads expects faster.
ThreadPicker thread_picker(int requested, int threads, std::size_t particles) {
  return ThreadPicker(requested > 0 ? 1 : threads, static_cast<std::int64_t>(particles),
                      effective_threads(requested, particles));
}

}  // namespace

Engine::Engine(const DemConfig& c, Particles initial, int threads)
    : config_(c),
      dt_(c.protocol.dt),
      requested_threads_(threads),
      threads_(loop_threads(threads, initial.size())),
      picker_(thread_picker(threads, threads_, initial.size())),
      p_(std::move(initial)),
      ff_(make_force_field(c, c.protocol.dt)),
      nl_(c.protocol.skin, threads_) {
  scratch_.threads = threads_;
  nl_.build(p_, ff_.planes);
}

void Engine::setup() {
  // The half-list path; its Coulomb cap may rescale histories, so the full
  // list takes them again at the next run.
  sync_out();
  stats_ = compute_forces(p_, nl_, ff_, false, scratch_);
  history_loaded_ = false;
}

void Engine::set_threads(int threads) {
  requested_threads_ = threads;
  threads_ = loop_threads(threads, p_.size());
  picker_ = thread_picker(threads, threads_, p_.size());
}

void Engine::run(std::int64_t steps) {
  if (steps <= 0) return;
  if (requested_threads_ > 0) {
    run_threaded(steps, threads_);
    picker_.record(threads_, steps, 0.0);  // counted, not timed (nothing to choose)
    return;
  }
  // Slices on the thread count the picker measures or prefers.
  while (steps > 0) {
    const ThreadPicker::Slice slice = picker_.next(steps);
    const auto t0 = std::chrono::steady_clock::now();
    run_threaded(slice.steps, slice.threads);
    picker_.record(slice.threads, slice.steps,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    steps -= slice.steps;
  }
}

namespace {

// Thread ranges of whole kernel blocks with about equal work: a block costs
// its slots (one contact per lane), one per particle for its own update and
// one per share of a neighbour's pair, and three per wall listing (a scalar
// wall contact). A function of the
// lists alone, so a run restarted from a checkpoint splits the same way.
void balance_blocks(const PairBlocks& fl, const NeighbourList& nl, std::vector<int>& first) {
  const int nt = static_cast<int>(first.size()) - 1;
  const int nb = fl.blocks(), np = fl.particles, lanes = PairBlocks::lanes;
  const std::vector<unsigned char>& mask = nl.wall_mask();
  std::vector<long> work(static_cast<std::size_t>(nb) + 1, 0);
  for (int b = 0; b < nb; ++b) {
    long w = static_cast<long>(lanes) * (fl.slot_begin[b + 1] - fl.slot_begin[b]) + lanes;
    for (int i = lanes * b; i < std::min(np, lanes * b + lanes); ++i)
      w += (fl.rev_offset[i + 1] - fl.rev_offset[i]) + 3 * __builtin_popcount(mask[i]);
    work[b + 1] = work[b] + w;
  }
  first[0] = 0;
  for (int t = 1; t < nt; ++t) {
    const long target = work[nb] * t / nt;
    first[t] = static_cast<int>(std::lower_bound(work.begin(), work.end(), target) - work.begin());
    first[t] = std::max(first[t], first[t - 1]);
  }
  first[nt] = nb;
}

}  // namespace

// Long: the time-step loop inside one OpenMP parallel region; its phases share the region's barriers and thread-local ranges, so they stay in one body.
void Engine::run_threaded(std::int64_t steps, int nt) {
  const int np = static_cast<int>(p_.size());
  const int lanes = PairBlocks::lanes;
  // The kernel's blocks from the canonical half list, if that may have changed.
  if (!layout_valid_ || blocks_.particles != np) {
    blocks_.build(nl_.pairs(), np);
    layout_valid_ = true;
    history_loaded_ = false;
    ranges_valid_ = false;
  }
  if (!history_loaded_) {
    blocks_.load_history(nl_.pairs());
    history_loaded_ = true;
  }
  const bool uniform = uniform_spheres(p_);
  records_.resize(static_cast<std::size_t>(np));
  for (int i = 0; i < np; ++i) records_.pack(p_, i);
  // Thread t owns the particles of kernel blocks [first[t], first[t+1]): it
  // evaluates their half-list pairs, and after barrier two sums their
  // shares of the other threads' pairs, so no thread writes another's
  // particles.
  std::vector<int>& first = block_ranges_;
  // Per-thread flags and maxima, one cache line each (no false sharing).
  struct alignas(64) PerThread {
    int moved = 0;
    double overlap = 0;
  };
  std::vector<PerThread> shared(static_cast<std::size_t>(nt));
  const double trigger = 0.25 * nl_.skin() * nl_.skin();
  Particles& p = p_;
  const ForceArrays f{p.fx.data(), p.fy.data(), p.fz.data(),
                      p.tx.data(), p.ty.data(), p.tz.data()};

  std::exception_ptr failure;  // set inside the region by a failed list rebuild

#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    // Ranges for the team OpenMP actually gave (at most nt threads).
    const int team = omp_get_num_threads();
#pragma omp single
    {
      if (!ranges_valid_ || first.size() != static_cast<std::size_t>(team) + 1) {
        first.assign(static_cast<std::size_t>(team) + 1, 0);
        balance_blocks(blocks_, nl_, first);
        ranges_valid_ = true;
      }
    }
    int b0 = first[t], b1 = first[t + 1];
    int begin = std::min(np, lanes * b0), end = std::min(np, lanes * b1);
    double my_overlap = 0;
    for (std::int64_t s = 0; s < steps; ++s) {
      // Initial integrate (fix nve/sphere) of my particles and the displacement check.
      const int my_moved = initial_integrate_blocks(route_, p, records_, nl_, trigger, dt_, begin, end);
      shared[t].moved = my_moved;
#pragma omp barrier
      bool rebuild = false;
      for (int u = 0; u < team; ++u) rebuild = rebuild || shared[u].moved != 0;
      if (rebuild) {
#pragma omp barrier
#pragma omp single
        {
          // An exception may not leave the parallel region (it would
          // terminate the program): it is kept and rethrown after it.
          try {
            // The histories go back to the half list, which carries them over.
            blocks_.store_history(nl_.pairs());
            nl_.build(p, ff_.planes);
            blocks_.build(nl_.pairs(), np);
            blocks_.load_history(nl_.pairs());
            balance_blocks(blocks_, nl_, first);
          } catch (...) {
            failure = std::current_exception();
          }
        }
        // The single's closing barrier made `failure` visible to every thread.
        if (failure) break;
        b0 = first[t];
        b1 = first[t + 1];
        begin = std::min(np, lanes * b0);
        end = std::min(np, lanes * b1);
      }
      // My particles' pairs: their own forces, their neighbours' shares, and
      // the shares of my particles whose pairs all lie in my range.
      my_overlap = std::max(my_overlap, pair_blocks_forces(route_, p, records_, blocks_, ff_.pair,
                                                           true, uniform, b0, b1, f));
#pragma omp barrier
      // Every pair is done: add my particles' shares from earlier ranges, then
      // walls, gravity and load, and finish my step (no one reads my
      // velocities until barrier one).
      remaining_j_side_forces(blocks_, b0, b1, f);
      my_overlap = std::max(my_overlap, body_blocks_forces(route_, p, nl_, ff_, true, begin, end));
      final_integrate_blocks(route_, p, dt_, begin, end);
    }
    shared[t].overlap = my_overlap;
  }
  if (failure) {
    ranges_valid_ = false;
    std::rethrow_exception(failure);
  }
  blocks_ahead_ = true;
  step_ += steps;
  stats_.max_overlap = 0;
  for (const PerThread& u : shared) stats_.max_overlap = std::max(stats_.max_overlap, u.overlap);
}

Energies Engine::kinetic_energy() const {
  // Summed serially in index order: the same number for any thread count.
  Energies e;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    e.translational +=
        p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
    e.rotational += (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]) *
                    p_.radius[i] * p_.radius[i] * p_.mass[i];
  }
  e.translational *= 0.5;
  e.rotational *= 0.5 * sphere_inertia_factor;
  return e;
}

double Engine::max_force() const {
  double m2 = 0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    m2 = std::max(m2, p_.fx[i] * p_.fx[i] + p_.fy[i] * p_.fy[i] + p_.fz[i] * p_.fz[i]);
  return std::sqrt(m2);
}

Snapshot Engine::snapshot() const {
  sync_out();
  Snapshot s;
  s.step = step_;
  s.time = static_cast<double>(step_) * dt_;
  const std::size_t n = p_.size();
  s.position.resize(n);
  s.velocity.resize(n);
  s.omega.resize(n);
  s.force.resize(n);
  s.torque.resize(n);
  s.radius = p_.radius;
  s.mass = p_.mass;
  for (std::size_t i = 0; i < n; ++i) {
    s.position[i] = {p_.x[i], p_.y[i], p_.z[i]};
    s.velocity[i] = {p_.vx[i], p_.vy[i], p_.vz[i]};
    s.omega[i] = {p_.wx[i], p_.wy[i], p_.wz[i]};
    s.force[i] = {p_.fx[i], p_.fy[i], p_.fz[i]};
    s.torque[i] = {p_.tx[i], p_.ty[i], p_.tz[i]};
  }
  const PairList& pl = nl_.pairs();
  for (std::size_t i = 0; i < n; ++i) {
    for (int e = pl.offset[i]; e < pl.offset[i + 1]; ++e) {
      const std::size_t j = static_cast<std::size_t>(pl.j[e]);
      const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], dz = p_.z[i] - p_.z[j];
      law::Vec sh{pl.shear[3 * e], pl.shear[3 * e + 1], pl.shear[3 * e + 2]};
      const law::Result r = law::pair_contact<law::Scalar, false>(
          ff_.pair, dx, dy, dz, p_.radius[i], p_.radius[j],
          law::effective_mass(p_.mass[i], p_.mass[j]),
          {p_.vx[i] - p_.vx[j], p_.vy[i] - p_.vy[j], p_.vz[i] - p_.vz[j]},
          {p_.wx[i], p_.wy[i], p_.wz[i]}, {p_.wx[j], p_.wy[j], p_.wz[j]}, sh);
      if (!r.touching) continue;
      PairContact c;
      c.i = static_cast<std::int32_t>(i);
      c.j = static_cast<std::int32_t>(j);
      c.force = {r.fx, r.fy, r.fz};
      c.branch = {dx, dy, dz};
      // Middle of the overlap, on the line of centres.
      const double from_i = p_.radius[i] - 0.5 * r.overlap;
      const double rinv = law::make_geometry(dx, dy, dz).rinv;
      c.point = {p_.x[i] - dx * rinv * from_i, p_.y[i] - dy * rinv * from_i,
                 p_.z[i] - dz * rinv * from_i};
      c.sliding = r.sliding;
      s.contacts.push_back(c);
    }
  }
  for (int w = 0; w < wall_count; ++w) {
    const WallList& wl = nl_.walls()[w];
    for (int i : wl.near) {
      const auto d = wall_offset(ff_.planes[w], p_.x[i], p_.y[i], p_.z[i]);
      law::Vec sh{wl.shear[3 * i], wl.shear[3 * i + 1], wl.shear[3 * i + 2]};
      const law::Result r = law::wall_contact<law::Scalar, false>(
          ff_.wall[w], d[0], d[1], d[2], p_.radius[i], p_.mass[i], {p_.vx[i], p_.vy[i], p_.vz[i]},
          {p_.wx[i], p_.wy[i], p_.wz[i]}, sh);
      if (!r.touching) continue;
      WallContact c;
      c.i = i;
      c.wall = w;
      c.force = {r.fx, r.fy, r.fz};
      c.branch = {d[0], d[1], d[2]};
      c.point = {p_.x[i] - d[0], p_.y[i] - d[1], p_.z[i] - d[2]};
      c.sliding = r.sliding;
      s.wall_contacts.push_back(c);
    }
  }
  return s;
}

}  // namespace cvd::dem
