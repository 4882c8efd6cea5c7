#pragma once
// Run-time selection of kernels by name.

#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench {

struct KernelInfo {
  std::string_view name;
  std::string_view description;
  int max_threads;  // 1 for serial kernels
  // Largest relative difference from the oracle after one step that the
  // kernel's arithmetic allows (K::crosscheck_tolerance, default 1e-12 for double).
  double crosscheck_tolerance;
  std::unique_ptr<Kernel> (*make)(const KernelSetup&);
};

[[nodiscard]] std::span<const KernelInfo> registered_kernels() noexcept;

// Throws std::invalid_argument naming the kernel and listing the known ones, or
// naming the thread count and the kernel's limit.
[[nodiscard]] const KernelInfo& find_kernel(std::string_view name);
[[nodiscard]] std::unique_ptr<Kernel> make_kernel(std::string_view name, const KernelSetup& setup);

// "oracle, aos, ..." for messages and --help.
[[nodiscard]] std::string kernel_names();

}  // namespace shearbench
