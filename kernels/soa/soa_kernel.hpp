#pragma once
// The `soa` kernel: struct-of-arrays particles and a flat Verlet half list
// (common/list_system.hpp), with a pair loop written so that the compiler
// vectorises it (g++ -O3 -march=native: AVX-512 gathers, vector sqrt and
// division). Units: physics/units.hpp. Design notes: kernels/soa/README.md.
//
// Pair loop, per sweep of list entries (soa_kernel.cpp):
//   1. every entry: gather both positions, Lees-Edwards minimum image (plain
//      periodic when the box is not sheared), r^2 (vectorised);
//   2. list the entries with r^2 below r0^2 (+ rounding margin), branch-free
//      (scalar), and mark the others' history "not in contact" (vectorised);
//   3. the listed entries: gather velocities, approach increment, contact law
//      with history, f n (vectorised, masked where r >= r0);
//   4. net forces in the fixed order (scalar; ListSystem::accumulate_sweep).
// The arithmetic of each pair is the oracle's (minimum_image,
// image_relative_velocity, approach_increment, pair::contact_step), operation
// for operation, so contacts and forces match it to round-off (the compiler's
// choice of fused multiply-adds, and the net-force sums).

#include <string_view>

#include <shearbench/kernels/kernel.hpp>

#include "common/list_kernel.hpp"

namespace shearbench {

namespace soa {

using common::ListView;
using common::PairConstants;
using common::ParticleView;
using common::SweepScratch;

struct AutoVectorisedPairs {
  template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
  static std::uint32_t evaluate(const PairConstants& k, const ParticleView& p, const ListView& list,
                                std::uint32_t begin, std::uint32_t end, SweepScratch& s);
};

// The traits of the `soa` kernel (list_kernel.hpp).
struct SoaTraits {
  static constexpr std::string_view name = "soa";
  static constexpr std::string_view description =
      "struct-of-arrays, flat cell-built Verlet half list with skin, history parallel to the list, "
      "compiler-vectorised pair loop, OpenMP with deferred cross-range forces (bitwise identical for any "
      "thread count)";
};

}  // namespace soa

// Instantiated in soa_kernel.cpp only, so that the step is compiled there.
using SoaKernel = common::ListKernel<soa::AutoVectorisedPairs, soa::SoaTraits>;
extern template class common::ListKernel<soa::AutoVectorisedPairs, soa::SoaTraits>;

static_assert(ContactKernel<SoaKernel>);
static_assert(ForceOnlyKernel<SoaKernel>);

}  // namespace shearbench
