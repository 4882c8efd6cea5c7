#pragma once
// The parameters of the tests that run every registered kernel: each kernel on 1
// and 2 threads (more threads are tested where bitwise identity is the claim),
// and readable test names. Which kernels claim bitwise identical results for
// every thread count is the registry's KernelInfo::thread_invariant.

#include <algorithm>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>

namespace shearbench::test {

struct KernelCase {
  std::string name;
  int threads;

  friend void PrintTo(const KernelCase& c, std::ostream* os) { *os << c.name << " on " << c.threads << " threads"; }
};

// Every registered kernel on 1 and 2 threads (as far as it takes them); without
// the oracle when the test compares against it.
inline std::vector<KernelCase> kernel_cases(bool with_oracle = true) {
  std::vector<KernelCase> cases;
  for (const KernelInfo& info : registered_kernels()) {
    if (!with_oracle && info.name == "oracle") continue;
    for (int t = 1; t <= std::min(info.max_threads, 2); ++t) cases.push_back({std::string(info.name), t});
  }
  return cases;
}

inline std::string case_name(const ::testing::TestParamInfo<KernelCase>& info) {
  std::string name = info.param.name + "_" + std::to_string(info.param.threads) + "threads";
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

}  // namespace shearbench::test
