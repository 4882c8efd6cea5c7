#pragma once
// Benchmark-only variants of one step's contact pass over a fixed contact list,
// differing only in how the pair forces reach the particles' net forces when
// two threads share the work (the measured cost of each choice of race
// avoidance). Not a kernel: no kick, drift, neighbour search or history
// bookkeeping; every listed pair is in contact and keeps its f from the list.
// Units: physics/units.hpp.
//
// Every variant evaluates each pair with the same arithmetic (the shared
// minimum_image, image_relative_velocity, approach_increment, the pair step
// pair::contact_step of the series model), writes the pair's new f to its own slot, and sums the
// pair force f n into the net forces:
//
//  - owner_deferred: the suite's scheme (aos, soa, simd). Each thread owns a
//    contiguous range of rows and writes only its own particles; a pair whose
//    partner lies in a higher range is deferred as (partner, f n) and added by
//    the owner after a barrier. Walking rows and entries from the last down,
//    every particle's sum has one fixed order for any thread count, the order
//    of `serial_reference`: bitwise identical to it on 1 and 2 threads.
//  - atomics: the same walk, both particles of every pair updated with
//    `#pragma omp atomic`, component by component. The order of the additions
//    depends on timing on 2 threads.
//  - per_thread_buffers: the same walk into a private force array per thread
//    (N entries each, zeroed every pass), summed over the threads afterwards.
//  - no_third_law: a full list (every pair in the rows of both particles);
//    each thread computes the pair forces of its own particles' rows, so every
//    pair is evaluated twice and no particle is written by another thread.
//    Each particle sums over its own row: bitwise identical for any thread
//    count, but in another order than the half-list walk.
//
// Races: only atomics and per_thread_buffers let two threads add to one
// particle, and neither of them does so unprotected.
//
// Rounding: this header is compiled without FMA contraction (the pragma
// below). GCC's default (-ffp-contract=fast) fuses f / r * d into the add that
// follows wherever both are inlined together, which differs between variants
// (an atomic add is never fused), and orders that agree would not agree
// bitwise. check_variants() states what must agree, and how.

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <shearbench/physics/contact_law.hpp>
#include <shearbench/physics/lees_edwards.hpp>
#include <shearbench/physics/pair_geometry.hpp>
#include <shearbench/physics/system_state.hpp>
#include <shearbench/physics/units.hpp>

#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")

namespace shearbench::race_variants {

// Particles in storage order and their contacts as a half list: the pairs of
// row i are (i, partner[e]) for e in [row_start[i], row_start[i + 1]),
// partner > i, with f before the step in history[e]. The full list holds every
// pair in both rows; full_pair[e] is the half-list entry of the pair, and
// full_is_lower[e] says whether the row is the pair's lower particle.
struct ContactScene {
  LeesEdwardsBox box;
  double offset = 0.0;  // Lees-Edwards offset at the scene's time
  double dt = 0.02;
  ContactLaw law;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;  // at t - dt/2
  std::vector<std::uint32_t> row_start, partner;
  std::vector<double> history;
  std::vector<std::uint32_t> full_start, full_partner, full_pair;
  std::vector<std::uint8_t> full_is_lower;

  [[nodiscard]] std::size_t particles() const noexcept { return position.size(); }
  [[nodiscard]] std::size_t contacts() const noexcept { return partner.size(); }

  // Fills the full list from the half list.
  void build_full_list() {
    const std::size_t n = particles();
    full_start.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t e = row_start[i]; e < row_start[i + 1]; ++e) {
        ++full_start[i + 1];
        ++full_start[partner[e] + 1];
      }
    }
    for (std::size_t i = 0; i < n; ++i) full_start[i + 1] += full_start[i];
    std::vector<std::uint32_t> fill(full_start.begin(), full_start.end() - 1);
    full_partner.resize(2 * contacts());
    full_pair.resize(2 * contacts());
    full_is_lower.resize(2 * contacts());
    // Every row lists its partners in ascending order: first those below it
    // (this loop, rows ascending), then those above it (the next loop).
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t e = row_start[i]; e < row_start[i + 1]; ++e) {
        const std::uint32_t j = partner[e];
        const std::uint32_t a = fill[j]++;
        full_partner[a] = static_cast<std::uint32_t>(i);
        full_pair[a] = e;
        full_is_lower[a] = 0;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t e = row_start[i]; e < row_start[i + 1]; ++e) {
        const std::uint32_t a = fill[i]++;
        full_partner[a] = partner[e];
        full_pair[a] = e;
        full_is_lower[a] = 1;
      }
    }
  }
};

// Net forces (x, y, z arrays, so that atomics update plain doubles) and the new
// f of every pair.
struct PassResult {
  std::vector<double> fx, fy, fz;
  std::vector<double> force;  // new f per half-list entry

  void resize(const ContactScene& scene) {
    for (auto* v : {&fx, &fy, &fz}) v->assign(scene.particles(), 0.0);
    force.assign(scene.contacts(), 0.0);
  }
};

// Pair force on j by i (f n, n from i to j) and the pair's new f. Exact under
// exchange of i and j up to the sign of the vector: minimum_image, the relative
// velocity and approach_increment are exact under negation of the separation.
struct PairForce {
  const ContactScene& scene;
  pair::StepLaw<double> law;

  explicit PairForce(const ContactScene& s) : scene(s), law(step_law(s.law, s.dt, ForceUpdate::exponential)) {}

  [[nodiscard]] Vec3 operator()(std::uint32_t i, std::uint32_t j, double before, double& after) const noexcept {
    const Separation sep = minimum_image(scene.box, scene.offset, scene.position[j] - scene.position[i]);
    const double dx = sep.vector.x(), dy = sep.vector.y(), dz = sep.vector.z();
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const Vec3 dv = image_relative_velocity(scene.box, scene.velocity[i], scene.velocity[j], sep.image_z);
    const double approach = approach_increment(sep.vector, r, dv, scene.dt);
    // Every listed pair is a known contact and stays in contact.
    after = pair::contact_step<ContactModel::series, ContactEvents::touch>(before, true, true, approach,
                                                                           law.contact_distance - r, r, law)
                .history;
    const double over_r = after / r;
    return Vec3(over_r * dx, over_r * dy, over_r * dz);
  }
};

// Row ranges of T threads: [bounds[t], bounds[t + 1]), cut where the entries
// of `start` (a CSR row index) reach t / T of the total.
inline std::vector<std::size_t> split_rows(const std::vector<std::uint32_t>& start, int threads) {
  const std::size_t n = start.size() - 1;
  std::vector<std::size_t> bounds(static_cast<std::size_t>(threads) + 1, n);
  bounds[0] = 0;
  for (int t = 1; t < threads; ++t) {
    const double target = static_cast<double>(start[n]) * t / threads;
    bounds[static_cast<std::size_t>(t)] =
        static_cast<std::size_t>(std::lower_bound(start.begin(), start.end(), target) - start.begin());
  }
  return bounds;
}

// The order every other variant is checked against: one thread, rows and
// entries from the last down, -f n to the row, +f n to the partner.
inline void serial_reference(const ContactScene& scene, PassResult& out) {
  const PairForce pair(scene);
  std::fill(out.fx.begin(), out.fx.end(), 0.0);
  std::fill(out.fy.begin(), out.fy.end(), 0.0);
  std::fill(out.fz.begin(), out.fz.end(), 0.0);
  for (std::size_t i = scene.particles(); i-- > 0;) {
    for (std::uint32_t e = scene.row_start[i + 1]; e-- > scene.row_start[i];) {
      const std::uint32_t j = scene.partner[e];
      const Vec3 p = pair(static_cast<std::uint32_t>(i), j, scene.history[e], out.force[e]);
      out.fx[i] -= p.x();
      out.fy[i] -= p.y();
      out.fz[i] -= p.z();
      out.fx[j] += p.x();
      out.fy[j] += p.y();
      out.fz[j] += p.z();
    }
  }
}

struct Deferred {
  std::uint32_t particle;
  Vec3 force;
};

// Scratch a variant keeps between passes (allocated once, outside the timing).
struct Workspace {
  int threads = 1;
  std::vector<std::size_t> half_bounds, full_bounds;
  std::vector<std::vector<Deferred>> deferred;                    // [source * threads + owner]
  std::vector<std::vector<double>> buffer_x, buffer_y, buffer_z;  // per thread, N each

  Workspace(const ContactScene& scene, int t)
      : threads(t),
        half_bounds(split_rows(scene.row_start, t)),
        full_bounds(split_rows(scene.full_start, t)),
        deferred(static_cast<std::size_t>(t * t)),
        buffer_x(static_cast<std::size_t>(t), std::vector<double>(scene.particles())),
        buffer_y(static_cast<std::size_t>(t), std::vector<double>(scene.particles())),
        buffer_z(static_cast<std::size_t>(t), std::vector<double>(scene.particles())) {}
};

// (d) The suite's scheme: owner ranges, cross-range forces deferred.
inline void owner_deferred(const ContactScene& scene, Workspace& w, PassResult& out) {
  const PairForce pair(scene);
  const auto threads = static_cast<std::size_t>(w.threads);
  double* fx = out.fx.data();
  double* fy = out.fy.data();
  double* fz = out.fz.data();
#pragma omp parallel num_threads(w.threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first = w.half_bounds[t], last = w.half_bounds[t + 1];
    for (std::size_t owner = t + 1; owner < threads; ++owner) w.deferred[t * threads + owner].clear();
    // Every partner of a row in the range lies above the row: zeroing the
    // range first is enough, no other thread adds to it before the barrier.
    std::fill(fx + first, fx + last, 0.0);
    std::fill(fy + first, fy + last, 0.0);
    std::fill(fz + first, fz + last, 0.0);
    for (std::size_t i = last; i-- > first;) {
      for (std::uint32_t e = scene.row_start[i + 1]; e-- > scene.row_start[i];) {
        const std::uint32_t j = scene.partner[e];
        const Vec3 p = pair(static_cast<std::uint32_t>(i), j, scene.history[e], out.force[e]);
        fx[i] -= p.x();
        fy[i] -= p.y();
        fz[i] -= p.z();
        if (j < last) {
          fx[j] += p.x();
          fy[j] += p.y();
          fz[j] += p.z();
        } else {
          std::size_t owner = t + 1;
          while (j >= w.half_bounds[owner + 1]) ++owner;
          w.deferred[t * threads + owner].push_back({j, p});
        }
      }
    }
#pragma omp barrier
    // The nearest lower range holds the higher rows: its contributions first.
    for (std::size_t source = t; source-- > 0;) {
      for (const Deferred& d : w.deferred[source * threads + t]) {
        fx[d.particle] += d.force.x();
        fy[d.particle] += d.force.y();
        fz[d.particle] += d.force.z();
      }
    }
  }
}

// (a) Atomic updates of both particles of every pair.
inline void atomics(const ContactScene& scene, Workspace& w, PassResult& out) {
  const PairForce pair(scene);
  double* fx = out.fx.data();
  double* fy = out.fy.data();
  double* fz = out.fz.data();
#pragma omp parallel num_threads(w.threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first = w.half_bounds[t], last = w.half_bounds[t + 1];
    std::fill(fx + first, fx + last, 0.0);
    std::fill(fy + first, fy + last, 0.0);
    std::fill(fz + first, fz + last, 0.0);
#pragma omp barrier
    for (std::size_t i = last; i-- > first;) {
      for (std::uint32_t e = scene.row_start[i + 1]; e-- > scene.row_start[i];) {
        const std::uint32_t j = scene.partner[e];
        const Vec3 p = pair(static_cast<std::uint32_t>(i), j, scene.history[e], out.force[e]);
        const double px = p.x(), py = p.y(), pz = p.z();
#pragma omp atomic
        fx[i] -= px;
#pragma omp atomic
        fy[i] -= py;
#pragma omp atomic
        fz[i] -= pz;
#pragma omp atomic
        fx[j] += px;
#pragma omp atomic
        fy[j] += py;
#pragma omp atomic
        fz[j] += pz;
      }
    }
  }
}

// (b) A private force array per thread, reduced over the threads afterwards.
inline void per_thread_buffers(const ContactScene& scene, Workspace& w, PassResult& out) {
  const PairForce pair(scene);
  const std::size_t n = scene.particles();
#pragma omp parallel num_threads(w.threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    double* bx = w.buffer_x[t].data();
    double* by = w.buffer_y[t].data();
    double* bz = w.buffer_z[t].data();
    std::fill(bx, bx + n, 0.0);
    std::fill(by, by + n, 0.0);
    std::fill(bz, bz + n, 0.0);
    const std::size_t first = w.half_bounds[t], last = w.half_bounds[t + 1];
    for (std::size_t i = last; i-- > first;) {
      for (std::uint32_t e = scene.row_start[i + 1]; e-- > scene.row_start[i];) {
        const std::uint32_t j = scene.partner[e];
        const Vec3 p = pair(static_cast<std::uint32_t>(i), j, scene.history[e], out.force[e]);
        bx[i] -= p.x();
        by[i] -= p.y();
        bz[i] -= p.z();
        bx[j] += p.x();
        by[j] += p.y();
        bz[j] += p.z();
      }
    }
#pragma omp barrier
    // Each thread reduces an equal slice of the particles, threads in order.
    const std::size_t begin = n * t / w.buffer_x.size(), end = n * (t + 1) / w.buffer_x.size();
    for (std::size_t k = begin; k < end; ++k) {
      double sx = w.buffer_x[0][k], sy = w.buffer_y[0][k], sz = w.buffer_z[0][k];
      for (std::size_t s = 1; s < w.buffer_x.size(); ++s) {
        sx += w.buffer_x[s][k];
        sy += w.buffer_y[s][k];
        sz += w.buffer_z[s][k];
      }
      out.fx[k] = sx;
      out.fy[k] = sy;
      out.fz[k] = sz;
    }
  }
}

// (c) No third law: every pair evaluated in the rows of both its particles.
inline void no_third_law(const ContactScene& scene, Workspace& w, PassResult& out) {
  const PairForce pair(scene);
#pragma omp parallel num_threads(w.threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first = w.full_bounds[t], last = w.full_bounds[t + 1];
    for (std::size_t i = first; i < last; ++i) {
      double sx = 0.0, sy = 0.0, sz = 0.0;
      for (std::uint32_t e = scene.full_start[i]; e < scene.full_start[i + 1]; ++e) {
        const std::uint32_t pair_entry = scene.full_pair[e];
        double after = 0.0;
        // Force on the partner by i: -it on i.
        const Vec3 p = pair(static_cast<std::uint32_t>(i), scene.full_partner[e], scene.history[pair_entry], after);
        // The pair's f is written from the row of its lower particle only.
        if (scene.full_is_lower[e]) out.force[pair_entry] = after;
        sx -= p.x();
        sy -= p.y();
        sz -= p.z();
      }
      out.fx[i] = sx;
      out.fy[i] = sy;
      out.fz[i] = sz;
    }
  }
}

struct Variant {
  std::string_view name;
  void (*run)(const ContactScene&, Workspace&, PassResult&);
  bool bitwise_on_two_threads;  // same order as serial_reference on 2 threads too
  bool bitwise_on_one_thread;   // same order as serial_reference on 1 thread
};

inline constexpr Variant kVariants[] = {
    {"owner_deferred", owner_deferred, true, true},
    {"atomics", atomics, false, true},
    {"per_thread_buffers", per_thread_buffers, false, true},
    {"no_third_law", no_third_law, false, false},
};

// A saved state's contacts as a ContactScene: particles sorted by cells of
// width >= cell_width (z slowest, stable), as the list kernels store them, and
// each contact under its lower storage index.
inline ContactScene from_state(const SystemState& state, const LeesEdwardsBox& box, const ContactLaw& law, double dt,
                               double cell_width) {
  ContactScene out;
  out.box = box;
  out.dt = dt;
  out.law = law;
  out.offset = box.offset(state.step, dt);
  const double side = box.side;
  const auto cells = static_cast<std::int64_t>(std::max(1.0, std::floor(side / cell_width)));
  auto column = [&](double v) {
    return std::min<std::int64_t>(cells - 1, static_cast<std::int64_t>(v / side * static_cast<double>(cells)));
  };
  auto cell = [&](const Vec3& x) { return std::make_tuple(column(x.z()), column(x.y()), column(x.x())); };
  const std::size_t n = state.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return cell(state.position[a]) < cell(state.position[b]); });
  std::vector<std::uint32_t> slot(n);
  for (std::size_t k = 0; k < n; ++k) slot[order[k]] = static_cast<std::uint32_t>(k);
  for (const std::uint32_t id : order) {
    out.position.push_back(state.position[id]);
    out.velocity.push_back(state.velocity[id]);
  }
  struct Entry {
    std::uint32_t row, partner;
    double force;
  };
  std::vector<Entry> entries;
  for (const ContactRecord& c : state.contacts) {
    const std::uint32_t a = slot[c.i], b = slot[c.j];
    entries.push_back({std::min(a, b), std::max(a, b), c.force});
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return std::tie(a.row, a.partner) < std::tie(b.row, b.partner); });
  out.row_start.assign(n + 1, 0);
  for (const Entry& e : entries) {
    ++out.row_start[e.row + 1];
    out.partner.push_back(e.partner);
    out.history.push_back(e.force);
  }
  for (std::size_t i = 0; i < n; ++i) out.row_start[i + 1] += out.row_start[i];
  out.build_full_list();
  return out;
}

// Largest component difference of the net forces over their largest magnitude.
inline double normwise_difference(const PassResult& a, const PassResult& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < a.fx.size(); ++k) {
    diff = std::max({diff, std::fabs(a.fx[k] - b.fx[k]), std::fabs(a.fy[k] - b.fy[k]), std::fabs(a.fz[k] - b.fz[k])});
    scale = std::max({scale, std::fabs(a.fx[k]), std::fabs(a.fy[k]), std::fabs(a.fz[k])});
  }
  return scale > 0.0 ? diff / scale : diff;
}

inline bool same_net_forces(const PassResult& a, const PassResult& b) {
  return a.fx == b.fx && a.fy == b.fy && a.fz == b.fz;
}

// One variant on one thread count against serial_reference.
struct Check {
  std::string_view variant;
  int threads = 1;
  double net_force_difference = 0.0;  // normwise
  bool net_forces_bitwise = false;
  bool pair_forces_bitwise = false;
  bool same_as_other_thread_count = false;  // bitwise, the variant's 1- against 2-thread result
  bool passed = false;
};

// Every variant on 1 and 2 threads, each into a result filled with 1e300
// first (a variant must write every net force and every f). Passes when every
// pair's f equals the reference's bitwise (the same arithmetic per pair), the
// net forces lie within `tolerance` (normwise), bitwise where the variant keeps
// the reference's order, and no_third_law, whose order is its own, is bitwise
// the same on 1 and 2 threads.
// `variants` defaults to kVariants; a test passes its own (a negative control).
inline std::vector<Check> check_variants(const ContactScene& scene, std::span<const Variant> variants = kVariants,
                                         double tolerance = 1e-12) {
  PassResult reference;
  reference.resize(scene);
  serial_reference(scene, reference);
  std::vector<Check> checks;
  for (const Variant& v : variants) {
    PassResult results[2];
    for (int threads = 1; threads <= 2; ++threads) {
      Workspace w(scene, threads);
      PassResult& r = results[threads - 1];
      r.resize(scene);
      for (auto* f : {&r.fx, &r.fy, &r.fz, &r.force}) std::fill(f->begin(), f->end(), 1e300);
      v.run(scene, w, r);
      Check c;
      c.variant = v.name;
      c.threads = threads;
      c.net_force_difference = normwise_difference(reference, r);
      c.net_forces_bitwise = same_net_forces(reference, r);
      c.pair_forces_bitwise = r.force == reference.force;
      const bool want_bitwise = threads == 1 ? v.bitwise_on_one_thread : v.bitwise_on_two_threads;
      c.passed =
          c.pair_forces_bitwise && c.net_force_difference <= tolerance && (c.net_forces_bitwise || !want_bitwise);
      checks.push_back(c);
    }
    const bool same = same_net_forces(results[0], results[1]);
    for (std::size_t k = checks.size() - 2; k < checks.size(); ++k) {
      checks[k].same_as_other_thread_count = same;
      if (v.name == "no_third_law" && !same) checks[k].passed = false;
    }
  }
  return checks;
}

}  // namespace shearbench::race_variants

#pragma GCC pop_options
