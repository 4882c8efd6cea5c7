#pragma once
// The registered kernels as the harness offers them to the command line: their
// facts, a kernel made by name, a kernel's precision twin. The command line
// reaches kernels only through this and the harness's runs (the kernel library
// is a private dependency of the harness); the facts are the registry's
// (kernels/registry/include/shearbench/kernels/registry.hpp, KernelInfo).

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench {

struct KernelEntry {
  std::string_view name;
  std::string_view description;
  int max_threads;                        // 1 for serial kernels
  double crosscheck_tolerance;            // largest relative difference from the oracle after one step
  std::string_view precision;             // of the pair arithmetic: "double" or "float"
  bool thread_invariant;                  // bitwise identical results for every thread count
  std::string_view precision_twin;        // the same layout at the other precision; empty: none
  int display_order;                      // rank in tables and plots (0 first)
  std::vector<std::string_view> schemes;  // the contact schemes it implements, by name (kContactSchemes order)
};

namespace catalogue {

// Every registered kernel, in display order.
[[nodiscard]] std::span<const KernelEntry> kernels();

// make_kernel of the registry: throws std::invalid_argument naming an unknown
// kernel, a thread count out of its range or a scheme it does not take.
[[nodiscard]] std::unique_ptr<Kernel> make(std::string_view name, const KernelSetup& setup);

// kernel_at_precision of the registry: the kernel itself or its precision twin.
[[nodiscard]] std::string at_precision(std::string_view kernel, std::string_view precision);

}  // namespace catalogue
}  // namespace shearbench
