// The `soa` kernel's pair loop. Built with -fno-math-errno (kernels/CMakeLists.txt):
// with errno semantics a sqrt must keep its scalar call for negative arguments
// and the loops below would not vectorise; the vector sqrt is the same
// correctly rounded IEEE operation. std::fmin is written as a select for the
// same reason (the values are never NaN there).

#include "soa/soa_kernel.hpp"

#include "common/list_engine.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include <shearbench/physics/pair_update.hpp>

namespace shearbench {
namespace soa {

template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
std::uint32_t AutoVectorisedPairs::evaluate(const PairConstants& k, const ParticleView& p, const ListView& list,
                                            std::uint32_t begin, std::uint32_t end, SweepScratch& s) {
  const std::uint32_t n = end - begin;
  const std::uint32_t* __restrict row = list.row + begin;
  const std::uint32_t* __restrict partner = list.partner + begin;
  double* __restrict history = list.history + begin;
  const double* __restrict x = p.x;
  const double* __restrict y = p.y;
  const double* __restrict z = p.z;
  double* __restrict dx = s.dx.data();
  double* __restrict dy = s.dy.data();
  double* __restrict dz = s.dz.data();
  double* __restrict r_squared = s.r_squared.data();
  double* __restrict image_z = s.image_z.data();
  const double side = k.side, inverse_side = k.inverse_side, offset = k.offset;

  // 1. Every entry: the minimum image (physics/pair_update.hpp), component by
  // component; without shear plain periodic: no offset, no image index.
  // ivdep: the scratch arrays written here are not the particle arrays gathered
  // from (GCC cannot tell a gather's target apart from the stores).
#pragma GCC ivdep
  for (std::uint32_t q = 0; q < n; ++q) {
    const std::uint32_t i = row[q], j = partner[q];
    double sx = x[j] - x[i], sy = y[j] - y[i], sz = z[j] - z[i];
    const double kz = pair::minimum_image<Sheared>(sx, sy, sz, side, inverse_side, offset);
    dx[q] = sx;
    dy[q] = sy;
    dz[q] = sz;
    r_squared[q] = sx * sx + sy * sy + sz * sz;
    if constexpr (Sheared) image_z[q] = kz;
  }

  // 2. The entries that may be in contact, in order (with corrected events,
  // also those in contact last step: they may have been released). The count
  // advances without a branch: the in/out test is unpredictable.
  const double bound = k.contact_squared_bound;
  std::uint32_t* __restrict kept = s.kept.data();
  std::uint32_t count = 0;
  for (std::uint32_t q = 0; q < n; ++q) {
    kept[count] = q;
    // Bitwise |, not ||: a short-circuit would put the unpredictable test back as a branch.
    const unsigned in_reach = r_squared[q] < bound ? 1u : 0u;
    const unsigned known = Events == ContactEvents::corrected && history[q] == history[q] ? 1u : 0u;  // not NaN
    count += in_reach | known;
  }
  constexpr double kNotInContact = std::numeric_limits<double>::quiet_NaN();
  if constexpr (Events != ContactEvents::corrected) {
    for (std::uint32_t q = 0; q < n; ++q) history[q] = r_squared[q] < bound ? history[q] : kNotInContact;
  }

  // 3. The kept entries: image_relative_velocity (without shear, v_j - v_i),
  // the approach increment and the contact law (physics/pair_update.hpp),
  // component by component.
  const double* __restrict vx = p.vx;
  const double* __restrict vy = p.vy;
  const double* __restrict vz = p.vz;
  double* __restrict fx = s.pair_force_x.data();
  double* __restrict fy = s.pair_force_y.data();
  double* __restrict fz = s.pair_force_z.data();
  double* __restrict separation_x = s.separation_x.data();
  double* __restrict separation_y = s.separation_y.data();
  double* __restrict separation_z = s.separation_z.data();
  std::uint32_t* __restrict kept_row = s.row.data();
  std::uint32_t* __restrict kept_partner = s.partner.data();
  std::uint32_t contacts = 0;
  const double image_velocity = k.image_velocity, dt = k.dt;
  const pair::StepLaw<double> law = k.law;
  const double r0 = law.contact_distance;
#pragma GCC ivdep
  for (std::uint32_t m = 0; m < count; ++m) {
    const std::uint32_t q = kept[m];
    const std::uint32_t i = row[q], j = partner[q];
    kept_row[m] = i;
    kept_partner[m] = j;
    const double sx = dx[q], sy = dy[q], sz = dz[q];
    const double r = std::sqrt(r_squared[q]);
    // Sheared is a constant: the unsheared instantiation has no image term.
    const double wx = Sheared ? (vx[j] - vx[i]) - image_z[q] * image_velocity : vx[j] - vx[i];
    const double wy = vy[j] - vy[i];
    const double wz = vz[j] - vz[i];
    const double approach = pair::approach_increment(sx, sy, sz, wx, wy, wz, dt, r);
    const double overlap = r0 - r;
    const bool in_contact = r < r0;  // else released, or r^2 within rounding of r0^2
    // NaN history: not in contact at the start of the step.
    const double previous = history[q];
    const pair::PairStep<double> step =
        pair::contact_step<Model, Events>(previous, !std::isnan(previous), in_contact, approach, overlap, r, law);
    const double applied = step.applied;
    contacts += in_contact ? 1u : 0u;
    history[q] = in_contact ? step.history : kNotInContact;
    const double force_over_distance = applied / r;
    fx[m] = force_over_distance * sx;
    fy[m] = force_over_distance * sy;
    fz[m] = force_over_distance * sz;
    if constexpr (Sample) {
      separation_x[m] = sx;
      separation_y[m] = sy;
      separation_z[m] = sz;
    }
  }
  s.contacts = contacts;
  return count;
}

}  // namespace soa

template class common::ListKernel<soa::AutoVectorisedPairs, soa::SoaTraits>;

}  // namespace shearbench
