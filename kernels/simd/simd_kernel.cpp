// The explicit-SIMD pair loop of the `simd` and `simd-float` kernels
// (simd_kernel.hpp). std::experimental::simd for the arithmetic; where the
// target has AVX-512 (or AVX2) the data movement that the Parallelism TS does
// not cover (gather by index, compress) uses intrinsics on the same registers,
// with portable lane-by-lane code otherwise.

#if defined(__AVX2__) || defined(__AVX512F__)
// First, and with this warning off: GCC 12 reports the intrinsics' own
// _mm512_undefined_pd() placeholders as uninitialised once inlined (GCC bug
// 105593); diagnostics follow the header's source locations.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#include "simd/simd_kernel.hpp"

#include "common/list_engine.hpp"

#include <experimental/simd>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <shearbench/physics/pair_update.hpp>

namespace shearbench {
namespace simd {
namespace {

namespace stdx = std::experimental;
using common::ListView;
using common::PairConstants;
using common::ParticleView;
using common::SweepScratch;

#ifdef SHEARBENCH_SIMD_SCALAR
template <class T>
using Native = stdx::simd<T, stdx::simd_abi::scalar>;
#else
template <class T>
using Native = stdx::native_simd<T>;
#endif
template <class T>
using OneLane = stdx::simd<T, stdx::simd_abi::scalar>;
using NativeDouble = Native<double>;

constexpr double kNotInContact = std::numeric_limits<double>::quiet_NaN();

// The batch functions below are called once per vector of pairs; left to
// itself GCC keeps some out of line, and each call then costs a vzeroupper and
// reloads of every pointer.
#define SHEARBENCH_SIMD_INLINE [[gnu::always_inline]] inline

// Where intrinsics apply: 8 (AVX-512) or 4 (AVX2) lanes of native doubles.
template <class D>
constexpr bool kAvx512Doubles =
#if defined(__AVX512F__) && defined(__AVX512VL__)
    std::is_same_v<D, stdx::native_simd<double>>&& D::size() == 8;
#else
    false;
#endif
template <class D>
constexpr bool kAvx2Doubles =
#if defined(__AVX2__)
    std::is_same_v<D, stdx::native_simd<double>>&& D::size() == 4;
#else
    false;
#endif

// base[index[l]] for every lane l.
template <class D>
SHEARBENCH_SIMD_INLINE D gather(const double* base, const std::uint32_t* index) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index));
    return D(_mm512_i32gather_pd(i, base, 8));
#endif
  } else if constexpr (kAvx2Doubles<D>) {
#if defined(__AVX2__)
    const __m128i i = _mm_loadu_si128(reinterpret_cast<const __m128i*>(index));
    return D(_mm256_i32gather_pd(base, i, 8));
#endif
  } else if constexpr (NativeDouble::size() > 1 && D::size() == 2 * NativeDouble::size()) {
    // The float kernel's doubles: two native halves.
    return stdx::static_simd_cast<D>(
        stdx::concat(gather<NativeDouble>(base, index), gather<NativeDouble>(base, index + NativeDouble::size())));
  } else {
    return D([&](auto lane) { return base[index[lane]]; });
  }
}

// base[index[l]] for every lane l, where index is ascending (the rows of
// consecutive list entries): when the lanes' indices lie within 8 of each
// other, as they nearly always do, one load and a permute instead of a gather.
template <class D>
SHEARBENCH_SIMD_INLINE D gather_ascending(const double* base, const std::uint32_t* index,
                                          [[maybe_unused]] std::uint32_t size) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    const std::uint32_t lowest = index[0];
    if (index[7] - lowest < 8) {
      const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index));
      const __m512i lane = _mm512_cvtepu32_epi64(_mm256_sub_epi32(i, _mm256_set1_epi32(static_cast<int>(lowest))));
      // Lanes past the last particle are masked: a masked load does not touch them.
      const std::uint32_t left = size - lowest;
      const auto valid = static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1u);
      return D(_mm512_permutexvar_pd(lane, _mm512_maskz_loadu_pd(valid, base + lowest)));
    }
#endif
  }
  return gather<D>(base, index);
}

// Bit l set where value[l] < bound.
template <class D>
SHEARBENCH_SIMD_INLINE std::uint32_t bits_below(const D& value, double bound) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    return _mm512_cmp_pd_mask(static_cast<__m512d>(value), _mm512_set1_pd(bound), _CMP_LT_OQ);
#endif
  } else {
    const auto below = value < bound;
    std::uint32_t bits = 0;
    for (std::size_t l = 0; l < D::size(); ++l) bits |= static_cast<std::uint32_t>(static_cast<bool>(below[l])) << l;
    return bits;
  }
}

// Bit l set where value[l] is not NaN (a pair with a force history).
template <class D>
SHEARBENCH_SIMD_INLINE std::uint32_t bits_known(const D& value) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    const auto v = static_cast<__m512d>(value);
    return _mm512_cmp_pd_mask(v, v, _CMP_ORD_Q);
#endif
  } else {
    const auto known = !stdx::isnan(value);
    std::uint32_t bits = 0;
    for (std::size_t l = 0; l < D::size(); ++l) bits |= static_cast<std::uint32_t>(static_cast<bool>(known[l])) << l;
    return bits;
  }
}

// The lanes whose bit is set, packed to the front of out; whole vectors are
// stored (the scratch arrays have room past the end).
template <class D>
SHEARBENCH_SIMD_INLINE void compress(std::uint32_t bits, const D& value, double* out) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    _mm512_storeu_pd(out, _mm512_maskz_compress_pd(static_cast<__mmask8>(bits), static_cast<__m512d>(value)));
#endif
  } else {
    std::uint32_t at = 0;
    for (std::size_t l = 0; l < D::size(); ++l) {
      out[at] = value[l];
      at += (bits >> l) & 1u;
    }
  }
}

template <class D>
SHEARBENCH_SIMD_INLINE void compress(std::uint32_t bits, const std::uint32_t* in, std::uint32_t* out) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm256_maskz_compress_epi32(static_cast<__mmask8>(bits), i));
#endif
  } else {
    std::uint32_t at = 0;
    for (std::size_t l = 0; l < D::size(); ++l) {
      out[at] = in[l];
      at += (bits >> l) & 1u;
    }
  }
}

// The same for the indices q, q + 1, ... (built in a register: eight scalar
// stores read back as one vector would stall store forwarding).
template <class D>
SHEARBENCH_SIMD_INLINE void compress_slots(std::uint32_t bits, std::uint32_t q, std::uint32_t* out) {
  if constexpr (kAvx512Doubles<D>) {
#if defined(__AVX512F__)
    const __m256i slots =
        _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(q)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out),
                        _mm256_maskz_compress_epi32(static_cast<__mmask8>(bits), slots));
#endif
  } else {
    std::uint32_t at = 0;
    for (std::size_t l = 0; l < D::size(); ++l) {
      out[at] = q + static_cast<std::uint32_t>(l);
      at += (bits >> l) & 1u;
    }
  }
}

// Pass 1 for the D::size() entries from q: minimum_image (lees_edwards.hpp;
// without shear nearest_image<false>, features.hpp, which needs no image index)
// and r^2, lane-wise the oracle's operations; the candidates (r^2 below
// contact_squared_bound) appended, packed, at `count`; the others' history
// set to "not in contact". Returns the new count.
template <ContactEvents Events, bool Sheared, class D>
SHEARBENCH_SIMD_INLINE std::uint32_t separation_batch(const PairConstants& k, const ParticleView& p,
                                                      const std::uint32_t* row, const std::uint32_t* partner,
                                                      double* history, std::uint32_t q, SweepScratch& s,
                                                      std::uint32_t count) {
  const std::uint32_t* i = row + q;
  const std::uint32_t* j = partner + q;
  D sx = gather<D>(p.x, j) - gather_ascending<D>(p.x, i, p.size);
  D sy = gather<D>(p.y, j) - gather_ascending<D>(p.y, i, p.size);
  D sz = gather<D>(p.z, j) - gather_ascending<D>(p.z, i, p.size);
  const D kz = pair::minimum_image<Sheared>(sx, sy, sz, k.side, k.inverse_side, k.offset);
  const D r_squared = sx * sx + sy * sy + sz * sz;
  std::uint32_t bits = bits_below(r_squared, k.contact_squared_bound);
  D h(history + q, stdx::element_aligned);
  if constexpr (Events == ContactEvents::corrected) {
    // Pairs in contact last step stay candidates: they may have been released.
    bits |= bits_known(h);
  } else {
    stdx::where(!(r_squared < k.contact_squared_bound), h) = kNotInContact;
    h.copy_to(history + q, stdx::element_aligned);
  }

  compress_slots<D>(bits, q, s.kept.data() + count);
  compress<D>(bits, i, s.row.data() + count);
  compress<D>(bits, j, s.partner.data() + count);
  compress(bits, sx, s.separation_x.data() + count);
  compress(bits, sy, s.separation_y.data() + count);
  compress(bits, sz, s.separation_z.data() + count);
  compress(bits, r_squared, s.r_squared.data() + count);
  if constexpr (Sheared) compress(bits, kz, s.image_z.data() + count);
  return count + static_cast<std::uint32_t>(std::popcount(bits));
}

// A mask of V's lanes from a mask of the same number of doubles.
template <class V, class M>
SHEARBENCH_SIMD_INLINE typename V::mask_type as_mask(const M& mask) {
  if constexpr (std::is_same_v<typename V::mask_type, M>) {
    return mask;
  } else {
    stdx::rebind_simd_t<double, V> flag = 0.0;
    stdx::where(mask, flag) = 1.0;
    return stdx::static_simd_cast<V>(flag) != 0;
  }
}

// Pass 2 for the V::size() packed candidates from m (the first `lanes` real):
// image_relative_velocity (without shear v_j - v_i), approach_increment, the
// pair step (pair::contact_step) and f n, lane-wise the oracle's
// operations in Real.
template <ContactModel Model, ContactEvents Events, bool Sheared, class V>
SHEARBENCH_SIMD_INLINE std::uint32_t contact_batch(const PairConstants& k,
                                                   const pair::StepLaw<typename V::value_type>& law,
                                                   const ParticleView& p, double* history, SweepScratch& s,
                                                   std::uint32_t m, std::uint32_t lanes) {
  using Real = typename V::value_type;
  using D = stdx::rebind_simd_t<double, V>;
  const std::uint32_t* i = s.row.data() + m;
  const std::uint32_t* j = s.partner.data() + m;
  const std::uint32_t* slots = s.kept.data() + m;
  const D sx(s.separation_x.data() + m, stdx::element_aligned);
  const D sy(s.separation_y.data() + m, stdx::element_aligned);
  const D sz(s.separation_z.data() + m, stdx::element_aligned);
  const D r_squared(s.r_squared.data() + m, stdx::element_aligned);
  D wx = gather<D>(p.vx, j) - gather<D>(p.vx, i);
  if constexpr (Sheared) wx -= D(s.image_z.data() + m, stdx::element_aligned) * k.image_velocity;
  const D wy = gather<D>(p.vy, j) - gather<D>(p.vy, i);
  const D wz = gather<D>(p.vz, j) - gather<D>(p.vz, i);

  // In contact exactly when the oracle's r = sqrt(r^2) < r0.
  typename D::mask_type in_contact_d;
  V r;
  V overlap;
  if constexpr (std::is_same_v<Real, double>) {
    r = stdx::sqrt(r_squared);
    in_contact_d = r < k.law.contact_distance;
    overlap = law.contact_distance - r;
  } else {
    in_contact_d = r_squared < k.contact_squared_sure;
    const auto near_r0 = !in_contact_d && r_squared < k.contact_squared_bound;
    if (stdx::any_of(near_r0)) in_contact_d = stdx::sqrt(r_squared) < k.law.contact_distance;
    r = stdx::sqrt(stdx::static_simd_cast<V>(r_squared));
    // r0 - r = (r0^2 - r^2) / (r0 + r): float's relative precision even for a
    // tiny overlap, which a float difference of two near-equal r would lose.
    const D squared_overlap = k.law.contact_distance * k.law.contact_distance - r_squared;
    overlap = stdx::static_simd_cast<V>(squared_overlap) / (law.contact_distance + r);
  }
  const auto in_contact = as_mask<V>(in_contact_d);

  // drift = dv dt; r_old = |d - drift|; s = drift . (drift - 2 d) / (r_old + r).
  // The numerator in double: for a pair sliding past (drift nearly normal to
  // d) it is a small difference of terms of order |drift| |d|, and the
  // parallel model multiplies it by R / dt; in float it would cost about 1e-6
  // of the largest force. The square root and the divisions are Real.
  const pair::Drift<D> drift = pair::drift_terms(sx, sy, sz, wx, wy, wz, k.dt);
  const V r_old = stdx::sqrt(stdx::static_simd_cast<V>(drift.old_distance_squared));
  const V approach = pair::approach_from(stdx::static_simd_cast<V>(drift.closing), r_old, r);
  const V dx = stdx::static_simd_cast<V>(sx), dy = stdx::static_simd_cast<V>(sy), dz = stdx::static_simd_cast<V>(sz);

  // NaN history: not in contact at the start of the step (the parallel law keeps none).
  V previous(Real(0));
  if constexpr (Model == ContactModel::series) previous = stdx::static_simd_cast<V>(gather<D>(history, slots));
  const pair::PairStep<V> step =
      pair::contact_step<Model, Events>(previous, !stdx::isnan(previous), in_contact, approach, overlap, r, law);
  const V applied = step.applied;
  const V force_over_distance = applied / r;
  stdx::static_simd_cast<D>(force_over_distance * dx).copy_to(s.pair_force_x.data() + m, stdx::element_aligned);
  stdx::static_simd_cast<D>(force_over_distance * dy).copy_to(s.pair_force_y.data() + m, stdx::element_aligned);
  stdx::static_simd_cast<D>(force_over_distance * dz).copy_to(s.pair_force_z.data() + m, stdx::element_aligned);
  D new_history = stdx::static_simd_cast<D>(step.history);
  stdx::where(!in_contact_d, new_history) = kNotInContact;
  for (std::uint32_t l = 0; l < lanes; ++l) history[slots[l]] = new_history[l];
  return static_cast<std::uint32_t>(stdx::popcount(in_contact_d));  // padded lanes are out of contact
}

#undef SHEARBENCH_SIMD_INLINE

}  // namespace

// Flattened: every call inside is inlined, the library's simd helpers
// included. Left to its inlining budget GCC keeps some of those (the concat of
// a 16-lane gather, masked assignments) out of line in the float form, and
// each call costs a vzeroupper and a round trip of the live vectors through
// the stack.
template <class Real>
template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
[[gnu::flatten]] std::uint32_t ExplicitSimdPairs<Real>::evaluate(const PairConstants& k, const ParticleView& p,
                                                                 const ListView& list, std::uint32_t begin,
                                                                 std::uint32_t end, SweepScratch& s) {
  const std::uint32_t n = end - begin;
  const std::uint32_t* row = list.row + begin;
  const std::uint32_t* partner = list.partner + begin;
  double* history = list.history + begin;

  // 1. Every entry, whole vectors then a scalar tail.
  constexpr auto kLanes = static_cast<std::uint32_t>(NativeDouble::size());
  std::uint32_t count = 0, q = 0;
  for (; q + kLanes <= n; q += kLanes)
    count = separation_batch<Events, Sheared, NativeDouble>(k, p, row, partner, history, q, s, count);
  for (; q < n; ++q)
    count = separation_batch<Events, Sheared, OneLane<double>>(k, p, row, partner, history, q, s, count);

  // 2. The candidates, whole vectors; the last one padded with lanes at
  // particle 0 and distance 2 r0 (out of contact, finite arithmetic), whose
  // results are not used.
  using V = Native<Real>;
  constexpr auto kRealLanes = static_cast<std::uint32_t>(V::size());
  const std::uint32_t padded = (count + kRealLanes - 1) / kRealLanes * kRealLanes;
  for (std::uint32_t m = count; m < padded; ++m) {
    s.kept[m] = 0;
    s.row[m] = 0;
    s.partner[m] = 0;
    s.separation_x[m] = 2.0 * k.law.contact_distance;
    s.separation_y[m] = 0.0;
    s.separation_z[m] = 0.0;
    s.r_squared[m] = 4.0 * k.law.contact_distance * k.law.contact_distance;
    if constexpr (Sheared) s.image_z[m] = 0.0;
  }
  const pair::StepLaw<Real> law = k.law.as<Real>();
  std::uint32_t contacts = 0;
  for (std::uint32_t m = 0; m < count; m += kRealLanes) {
    contacts += contact_batch<Model, Events, Sheared, V>(k, law, p, history, s, m, std::min(kRealLanes, count - m));
  }
  s.contacts = contacts;
  return count;
}

}  // namespace simd

template class common::ListKernel<simd::ExplicitSimdPairs<double>, simd::SimdTraits>;
template class common::ListKernel<simd::ExplicitSimdPairs<float>, simd::SimdFloatTraits>;

}  // namespace shearbench
