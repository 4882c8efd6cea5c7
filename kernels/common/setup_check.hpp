#pragma once
// The checks every neighbour-structure kernel makes of its setup when it is
// made, with one wording: the thread count, the skin and the box width.

#include <string_view>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench::common {

// Throws std::invalid_argument unless the box is wider than 2 reach (one image
// per pair) and the reach (r0 + skin) is positive.
void check_reach(const LeesEdwardsBox& box, double reach);

// Returns setup; throws std::invalid_argument for a thread count outside
// [1, max_threads], a negative skin, or a box not wider than 2 (r0 + skin).
const KernelSetup& checked_setup(const KernelSetup& setup, std::string_view kernel_name, int max_threads);

}  // namespace shearbench::common
