#pragma once
// What both packings (packing.cpp, disordered_packing.cpp) share: their random
// numbers and the periodic minimum image of the cubic box. Lengths in a.

#include <cmath>
#include <cstddef>
#include <random>

#include <shearbench/physics/units.hpp>

namespace shearbench::packing_detail {

// Explicit conversions keep packings identical across standard libraries, whose
// distributions are implementation-defined.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
inline std::size_t uniform_index(std::mt19937_64& rng, std::size_t n) {
  return static_cast<std::size_t>(uniform01(rng) * static_cast<double>(n));
}

inline Vec3 periodic_delta(Vec3 d, double side) {
  for (int k = 0; k < 3; ++k) d[k] -= std::nearbyint(d[k] / side) * side;
  return d;
}

// x wrapped into [0, side).
inline double wrap_into_box(double x, double side) {
  x -= std::floor(x / side) * side;
  return x >= side ? x - side : x;
}

}  // namespace shearbench::packing_detail
