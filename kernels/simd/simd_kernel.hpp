#pragma once
// The `simd` and `simd-float` kernels: the struct-of-arrays particles, flat
// Verlet half list, history, threads and net-force order of the `soa` kernel
// (common/list_system.hpp), with a pair loop in explicit SIMD written with
// std::experimental::simd (native_simd: AVX-512, AVX2 or SSE2 as the target
// has them; defining SHEARBENCH_SIMD_SCALAR forces one lane). Units:
// physics/units.hpp. Design notes: kernels/simd/README.md.
//
// Pair loop, per sweep of list entries (simd_kernel.cpp):
//   1. entries in batches of native_simd<double>::size(): gather both
//      positions, Lees-Edwards minimum image (plain periodic when the box is
//      not sheared: no offset, no image index), r^2, in double; compress the
//      entries with r^2 below r0^2 (+ rounding margin) and their separations
//      into packed arrays (AVX-512: vcompress); a scalar (one-lane) tail;
//   2. the packed entries in batches of native_simd<Real>::size(): gather
//      velocities and history, approach increment, contact law, f n; the last
//      batch is padded with harmless lanes; history written back lane by lane;
//   3. net forces in the fixed order, scalar (ListSystem::accumulate_sweep):
//      no two lanes ever write one particle.
//
// `simd` (Real = double) does the oracle's arithmetic, operation for operation
// (up to the compiler's FMA contraction, as in every kernel), so it matches the
// oracle to round-off. `simd-float` (Real = float) keeps positions, velocities,
// net forces and the minimum image in double, and decides contact exactly as
// the oracle does (on the double r^2, with a double sqrt for the rare pairs
// within rounding of r0); the rest of the pair arithmetic (r, approach,
// contact law, f n) is float, with the overlap r0 - r formed as
// (r0^2 - r^2) / (r0 + r) from the double r^2 so that it keeps float's relative
// precision. Contact forces then differ from the oracle's by 1e-7 to 2e-6 of
// the largest force (the history is effectively float; the parallel model's two
// terms can be much larger than their sum); kernels/simd/README.md has the
// measured differences and the tolerance the crosscheck uses (1e-5).

#include <string_view>

#include <shearbench/kernels/kernel.hpp>

#include "common/list_kernel.hpp"

namespace shearbench {

namespace simd {

template <class Real>
struct ExplicitSimdPairs {
  template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
  static std::uint32_t evaluate(const common::PairConstants& k, const common::ParticleView& p,
                                const common::ListView& list, std::uint32_t begin, std::uint32_t end,
                                common::SweepScratch& s);
};

// The traits of the `simd` and `simd-float` kernels (list_kernel.hpp).
struct SimdTraits {
  static constexpr std::string_view name = "simd";
  static constexpr std::string_view description =
      "struct-of-arrays and flat Verlet half list (as soa), explicit SIMD pair loop in double "
      "(std::experimental::simd, gathers, compressed contact candidates), OpenMP with deferred cross-range "
      "forces (bitwise identical for any thread count)";
};

struct SimdFloatTraits {
  static constexpr std::string_view name = "simd-float";
  static constexpr double crosscheck_tolerance = 1e-5;  // float pair arithmetic
  static constexpr std::string_view precision = "float";
  static constexpr std::string_view description =
      "as simd, with the contact law and pair forces in float (positions, velocities, minimum image, contact "
      "decision and net forces in double); forces within 2e-6 of the oracle's, relative to the largest";
};

}  // namespace simd

// Instantiated in simd_kernel.cpp only, so that the step is compiled there.
using SimdKernel = common::ListKernel<simd::ExplicitSimdPairs<double>, simd::SimdTraits>;
using SimdFloatKernel = common::ListKernel<simd::ExplicitSimdPairs<float>, simd::SimdFloatTraits>;
extern template class common::ListKernel<simd::ExplicitSimdPairs<double>, simd::SimdTraits>;
extern template class common::ListKernel<simd::ExplicitSimdPairs<float>, simd::SimdFloatTraits>;

static_assert(ContactKernel<SimdKernel>);
static_assert(ForceOnlyKernel<SimdKernel>);
static_assert(ContactKernel<SimdFloatKernel>);
static_assert(ForceOnlyKernel<SimdFloatKernel>);

}  // namespace shearbench
