// The registry's names, thread ranges and facts (thread invariance, crosscheck
// tolerance, precision twin, display order) and the precision twins found from
// them.

#include <algorithm>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>

namespace shearbench {
namespace {

std::vector<std::string_view> names_of(std::span<const KernelInfo> kernels) {
  std::vector<std::string_view> names;
  for (const KernelInfo& k : kernels) names.push_back(k.name);
  return names;
}

TEST(KernelRegistry, ListsTheKernelsInDisplayOrderWithTheirThreadRanges) {
  const std::vector<std::string_view> expected{"oracle", "aos", "cells-coloured", "soa", "simd", "simd-float"};
  EXPECT_EQ(names_of(registered_kernels()), expected);
  int rank = 0;
  for (const KernelInfo& k : registered_kernels()) {
    SCOPED_TRACE(std::string(k.name));
    EXPECT_EQ(k.display_order, rank++);
    EXPECT_FALSE(k.description.empty());
    EXPECT_EQ(k.max_threads, k.name == "oracle" ? 1 : kMaxKernelThreads);
    EXPECT_NE(k.make, nullptr);
    EXPECT_EQ(&find_kernel(k.name), &k);
  }
  EXPECT_EQ(kernel_names(), "oracle, aos, cells-coloured, soa, simd, simd-float");
  try {
    (void)find_kernel("no-such-kernel");
    ADD_FAILURE() << "an unknown kernel was found";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'no-such-kernel'"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(kernel_names()), std::string::npos) << error.what();
  }
}

TEST(KernelRegistry, StatesEachKernelsPrecisionToleranceThreadInvarianceAndTwin) {
  for (const KernelInfo& k : registered_kernels()) {
    SCOPED_TRACE(std::string(k.name));
    const bool in_float = k.name == "simd-float";
    EXPECT_EQ(k.precision, in_float ? "float" : "double");
    // Round-off of double; float pair arithmetic (kernel_crosscheck_test: measured 2.25e-6).
    EXPECT_EQ(k.crosscheck_tolerance, in_float ? 1e-5 : 1e-12);
    // Every kernel claims it today (the oracle trivially: one thread count);
    // KernelDeterminism and KernelRace check it bit for bit.
    EXPECT_TRUE(k.thread_invariant);
    const std::string_view twin = k.name == "simd" ? "simd-float" : k.name == "simd-float" ? "simd" : "";
    EXPECT_EQ(k.precision_twin, twin);
    // Every kernel takes the plain scheme.
    EXPECT_TRUE(implements(k, kPlainScheme));
  }
}

TEST(KernelRegistry, PrecisionTwinsAreMutualAndAtTheOtherPrecision) {
  for (const KernelInfo& k : registered_kernels()) {
    SCOPED_TRACE(std::string(k.name));
    EXPECT_EQ(kernel_at_precision(k.name, k.precision), k.name);
    const std::string_view other = k.precision == "double" ? "float" : "double";
    if (k.precision_twin.empty()) {
      EXPECT_THROW((void)kernel_at_precision(k.name, other), std::invalid_argument);
      continue;
    }
    const KernelInfo& twin = find_kernel(k.precision_twin);
    EXPECT_EQ(twin.precision, other);
    EXPECT_EQ(twin.precision_twin, k.name);
    EXPECT_EQ(kernel_at_precision(k.name, other), twin.name);
  }
  try {
    (void)kernel_at_precision("soa", "float");
    ADD_FAILURE() << "soa in float was found";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("not available for kernel 'soa': the kernels in float are simd-float"),
              std::string::npos)
        << error.what();
  }
  EXPECT_THROW((void)kernel_at_precision("simd", "half"), std::invalid_argument);
}

}  // namespace
}  // namespace shearbench
