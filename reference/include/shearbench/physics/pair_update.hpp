#pragma once
// The physics of one pair over one step, written once for every kernel: the
// Lees-Edwards minimum image, the approach increment, the series and parallel
// contact laws and the two event corrections (reference/PHYSICS.md sections 2,
// 5 and 6.1). Units: see units.hpp.
//
// Every function is a template on the value type T, a scalar (double or float)
// or a vector of lanes (std::experimental::simd, as the simd kernels use), and
// is branch-free: a choice is a select(mask, a, b), so that one source compiles
// to the scalar oracle, to the loops the compiler vectorises (soa) and to
// explicit vectors (simd, simd-float); contact_step's Branching::branches is
// the one exception, for scalar loops. A mask is a bool for a scalar and the
// simd's mask type for lanes. The order of the operations within each
// expression is part of the definition, as the kernels wrote it out by hand
// before. What the source does not fix is which product of a sum a*b + c*d the
// compiler fuses into an FMA (-march=native contracts): GCC picks by the
// control flow around the statements, so a select where a kernel had a branch
// can move the rounding of the last bit (the corrected events of the scalar
// kernels; see the kernels' README).
//
// A new contact event or contact law is written here (and given a name in
// contact_scheme.hpp). Every pair loop (the oracle's, the kernels' and the
// LAMMPS pair style's) calls contact_step, which decides what a new, a known
// and a released pair keep and apply; ContactUpdate (contact_law.hpp) calls
// the contact laws for the binary collisions and the tests.

#include <cmath>
#include <type_traits>

#if __has_include(<experimental/simd>)
#include <experimental/simd>
#define SHEARBENCH_PAIR_UPDATE_LANES 1
#endif

#include <shearbench/physics/contact_model.hpp>
#include <shearbench/physics/contact_scheme.hpp>

// Always inlined: the simd kernels' batch functions are always_inline, and a
// call left out of line there costs a vzeroupper and a trip of every vector
// through memory.
#if defined(__GNUC__)
#define SHEARBENCH_PAIR_INLINE [[gnu::always_inline]] inline
#else
#define SHEARBENCH_PAIR_INLINE inline
#endif

namespace shearbench::pair {

// ---- The few operations whose spelling differs between scalars and lanes ----

// mask ? a : b, lane by lane.
[[nodiscard]] SHEARBENCH_PAIR_INLINE double select(bool mask, double a, double b) noexcept { return mask ? a : b; }
[[nodiscard]] SHEARBENCH_PAIR_INLINE float select(bool mask, float a, float b) noexcept { return mask ? a : b; }
// The smaller of a and b, as a select (std::fmin is a library call without
// -ffinite-math-only and would keep a loop from vectorising; the values are
// never NaN here).
[[nodiscard]] SHEARBENCH_PAIR_INLINE double smaller(double a, double b) noexcept { return a < b ? a : b; }
[[nodiscard]] SHEARBENCH_PAIR_INLINE float smaller(float a, float b) noexcept { return a < b ? a : b; }
// t clamped to [0, 1].
[[nodiscard]] SHEARBENCH_PAIR_INLINE double clamp_unit(double t) noexcept {
  return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}
[[nodiscard]] SHEARBENCH_PAIR_INLINE float clamp_unit(float t) noexcept {
  return t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
}

template <class T>
struct Scalar {
  using type = T;
};

#ifdef SHEARBENCH_PAIR_UPDATE_LANES
namespace lanes = std::experimental;

template <class T, class Abi>
struct Scalar<lanes::simd<T, Abi>> {
  using type = T;
};

template <class T, class Abi>
[[nodiscard]] SHEARBENCH_PAIR_INLINE lanes::simd<T, Abi> select(const lanes::simd_mask<T, Abi>& mask,
                                                                const lanes::simd<T, Abi>& a,
                                                                const lanes::simd<T, Abi>& b) noexcept {
  lanes::simd<T, Abi> result = b;
  lanes::where(mask, result) = a;
  return result;
}
template <class T, class Abi>
[[nodiscard]] SHEARBENCH_PAIR_INLINE lanes::simd<T, Abi> smaller(const lanes::simd<T, Abi>& a,
                                                                 const lanes::simd<T, Abi>& b) noexcept {
  return lanes::min(a, b);
}
template <class T, class Abi>
[[nodiscard]] SHEARBENCH_PAIR_INLINE lanes::simd<T, Abi> clamp_unit(const lanes::simd<T, Abi>& t) noexcept {
  return lanes::clamp(t, lanes::simd<T, Abi>(T(0)), lanes::simd<T, Abi>(T(1)));
}
#endif

// The scalar type of T (T itself, or the lanes' element type).
template <class T>
using scalar_t = typename Scalar<T>::type;
// A coefficient of the run: a scalar, broadcast to every lane.
template <class T>
using Coefficient = std::type_identity_t<T>;

// ---- Geometry ----

// Lees-Edwards minimum image of the separation (dx, dy, dz) = x_j - x_i, in
// place (reference/PHYSICS.md section 6.1): z first, where an image crossing
// shifts x by the offset of the image above; then x and y. Returns kz, the
// number of boxes subtracted in z (j's image velocity is v_j - kz gamma L e_x).
// Without shear the box is plain periodic and the offset term is left out.
template <bool Sheared, class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T minimum_image(T& dx, T& dy, T& dz, Coefficient<scalar_t<T>> side,
                                                     Coefficient<scalar_t<T>> inverse_side,
                                                     Coefficient<scalar_t<T>> offset) noexcept {
  using std::nearbyint;
  const T kz = nearbyint(dz * inverse_side);
  dz -= kz * side;
  if constexpr (Sheared) dx -= kz * offset;
  dx -= nearbyint(dx * inverse_side) * side;
  dy -= nearbyint(dy * inverse_side) * side;
  return kz;
}

// The pair's drift over the step, drift = dv dt with dv the relative velocity
// of j's image: the numerator drift . (drift - 2 d) of the approach increment
// and the squared distance r_old^2 = |d - drift|^2 at the start of the step, d
// the separation at its end.
template <class T>
struct Drift {
  T closing;
  T old_distance_squared;
};

template <class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE Drift<T> drift_terms(const T& dx, const T& dy, const T& dz, const T& wx,
                                                          const T& wy, const T& wz,
                                                          Coefficient<scalar_t<T>> dt) noexcept {
  const T ex = wx * dt, ey = wy * dt, ez = wz * dt;
  const T ox = dx - ex, oy = dy - ey, oz = dz - ez;
  using Real = scalar_t<T>;
  return {ex * (ex - Real(2) * dx) + ey * (ey - Real(2) * dy) + ez * (ez - Real(2) * dz), ox * ox + oy * oy + oz * oz};
}

// Approach increment s = r_old - r = (r_old^2 - r^2) / (r_old + r), the
// closing distance over the step (pair_geometry.hpp says why this form).
template <class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T approach_from(const T& closing, const T& old_distance, const T& r) noexcept {
  return closing / (old_distance + r);
}

template <class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T approach_increment(const T& dx, const T& dy, const T& dz, const T& wx,
                                                          const T& wy, const T& wz, Coefficient<scalar_t<T>> dt,
                                                          const T& r) noexcept {
  using std::sqrt;
  const Drift<T> drift = drift_terms(dx, dy, dz, wx, wy, wz, dt);
  return approach_from(drift.closing, T(sqrt(drift.old_distance_squared)), r);
}

// ---- Contact laws (reference/PHYSICS.md section 2) ----

// Series law over one step: f' = f decay + gain s, with f the history (0 for a
// new contact) and s the approach. Unless the events are `step`, a new contact
// counts only the approach made after first touch, at most its overlap
// delta = r0 - r (section 5): min(s, delta), which for a known contact is not
// taken (the select keeps s there).
template <ContactEvents Events, class T, class Mask>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T series_force(const T& force, const T& approach, const T& overlap,
                                                    const Mask& new_contact, Coefficient<T> decay,
                                                    Coefficient<T> gain) noexcept {
  if constexpr (Events == ContactEvents::step) {
    return force * decay + gain * approach;
  } else {
    const T counted = select(new_contact, smaller(overlap, approach), approach);
    return force * decay + gain * counted;
  }
}

// Parallel law: f = K delta + (R / dt) s.
template <class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T parallel_force(const T& approach, const T& overlap, Coefficient<T> stiffness,
                                                      Coefficient<T> damping_per_step) noexcept {
  return stiffness * overlap + damping_per_step * approach;
}

// ---- Event corrections of the `corrected` events (reference/PHYSICS.md section 5) ----

// First touch (section 5.1). The pair touched a fraction phi = delta/s of the
// step ago (at most the whole step) with f rising at K v_n from 0; the kicks
// missed K s (phi - 1/2)^2 / 2 = K (min(delta, s) - s/2)^2 / (2 s) of the
// impulse over dt, added to the force of the kick of a new contact (not to its
// history). 0 unless the pair closed during the step.
template <class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T start_correction(const T& approach, const T& overlap,
                                                        Coefficient<T> stiffness) noexcept {
  using Real = scalar_t<T>;
  const T late = smaller(overlap, approach) - Real(0.5) * approach;
  return select(approach > Real(0), T(stiffness * late * late / (Real(2) * approach)), T(Real(0)));
}

// Release (section 5.2) of a pair in contact at t_n with force `previous` and
// beyond r0 at t_{n+1}: it crossed r0 a fraction theta = (r0 - r_n) /
// (r_{n+1} - r_n) = (r0 - r - s) / (-s) into the step (r_n = r + s, s < 0),
// clamped to [0, 1]. With f linear through t_n, slope f' dt = advanced -
// previous (`advanced` the force the law would have reached over the step:
// series_force of the known contact), the impulse over [t_n - dt/2, t_n +
// theta dt] exceeds the kick's previous dt by previous (theta - 1/2) dt + f'
// dt^2 (theta^2 - 1/4) / 2; that, over dt, is this force, applied at the next
// kick. 0 unless the pair was separating.
template <class T>
[[nodiscard]] SHEARBENCH_PAIR_INLINE T release_correction(const T& previous, const T& advanced, const T& approach,
                                                          const T& r, Coefficient<T> contact_distance) noexcept {
  using Real = scalar_t<T>;
  const T theta = clamp_unit(T((contact_distance - r - approach) / -approach));
  const T slope_step = advanced - previous;
  return select(approach < Real(0),
                T(previous * (theta - Real(0.5)) + Real(0.5) * slope_step * (theta * theta - Real(0.25))), T(Real(0)));
}

// ---- The pair step ----

// The coefficients of both contact laws for one step, fixed for a run
// (step_law in contact_law.hpp computes them), in the precision of the
// arithmetic: double, or float for the float kernels.
template <class Real>
struct StepLaw {
  Real contact_distance;  // r0 [a]
  Real decay;             // series: f' = f decay + gain s
  Real gain;              // [m / T_n^2]
  Real stiffness;         // K [m / T_n^2]: the parallel spring, the series law's slope at first touch
  Real damping_per_step;  // parallel: R / dt [m / T_n^2]

  template <class To>
  [[nodiscard]] constexpr StepLaw<To> as() const noexcept {
    return {static_cast<To>(contact_distance), static_cast<To>(decay), static_cast<To>(gain),
            static_cast<To>(stiffness), static_cast<To>(damping_per_step)};
  }
};

// What a pair does over one step.
template <class T>
struct PairStep {
  T history;  // the force it carries into the next step; used only where in contact now
  T applied;  // the force of this step's kick, +applied n on j and -applied n on i
};

// The step of one pair that was in contact at the start of the step (`known`,
// with force `previous`) or is within r0 at its end (`in_contact`, overlap
// delta = r0 - r), with approach s over the step:
// - in contact now, new:   history = the law's force from 0 (from first touch,
//                          unless the events are `step`); applied = history,
//                          plus the start correction with corrected events;
// - in contact now, known: history = applied = the law's force from previous;
// - released (known, not in contact now): applied = the release correction
//                          with corrected events, else 0; history unused;
// - neither: applied = 0 (a pair a loop keeps as a candidate without contact).
// `previous` is not read where the pair is new (it may be NaN or stale there).
//
// Branching::selects computes both corrections of the corrected events and
// keeps the one that applies: branch-free, for lanes and for the loops the
// compiler vectorises (a division under a condition keeps a loop scalar).
// Branching::branches computes only the correction that applies, for a scalar
// loop that is not vectorised: there the two divisions per pair of the
// branch-free form cost a third of the step (aos and cells-coloured with
// exp-event, measured). The values are the same expressions either way.
enum class Branching { selects, branches };

template <ContactModel Model, ContactEvents Events, Branching How = Branching::selects, class T, class Mask>
[[nodiscard]] SHEARBENCH_PAIR_INLINE PairStep<T> contact_step(const T& previous, const Mask& known,
                                                              const Mask& in_contact, const T& approach,
                                                              const T& overlap, const T& r,
                                                              const StepLaw<scalar_t<T>>& law) noexcept {
  using Real = scalar_t<T>;
  const T zero(Real(0));
  if constexpr (Model == ContactModel::parallel) {
    const T force = parallel_force<T>(approach, overlap, law.stiffness, law.damping_per_step);
    return {force, select(in_contact, force, zero)};
  } else {
    const Mask new_contact = !known;
    // For a known contact, what f would have become over the step.
    const T force =
        series_force<Events>(select(known, previous, zero), approach, overlap, new_contact, T(law.decay), T(law.gain));
    if constexpr (Events != ContactEvents::corrected) {
      return {force, select(in_contact, force, zero)};
    } else if constexpr (How == Branching::branches) {
      static_assert(std::is_same_v<Mask, bool>, "Branching::branches is for scalar loops");
      if (in_contact) return {force, known ? force : T(force + start_correction<T>(approach, overlap, law.stiffness))};
      return {force, known ? release_correction<T>(previous, force, approach, r, law.contact_distance) : zero};
    } else {
      const T start = select(new_contact, start_correction<T>(approach, overlap, law.stiffness), zero);
      const T release = select(known, release_correction<T>(previous, force, approach, r, law.contact_distance), zero);
      return {force, select(in_contact, T(force + start), release)};
    }
  }
}

}  // namespace shearbench::pair
