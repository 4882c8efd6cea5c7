#pragma once
// Run-time selection of kernels by name, and the facts about each kernel that
// tests, the harness and scripts (through `shearbench kernels --json`) read
// instead of keeping their own lists. The harness's public headers need only the
// kernel contract (kernel.hpp); this header is for the harness's sources, the
// benchmarks and the tests.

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
  std::string_view precision;  // of the pair arithmetic: "double" or "float" (K::precision)
  unsigned contact_events;     // bit set of the ContactEvents it implements (contact_events_of)
  // Bitwise identical results for every thread count it takes (a serial kernel
  // has one); the determinism and resume tests compare bit for bit where true.
  bool thread_invariant;
  // The registered kernel that runs the same layout at the other precision
  // (simd <-> simd-float); empty when there is none.
  std::string_view precision_twin;
  // Rank in tables, plots and listings (0 first); registered_kernels() is in this order.
  int display_order;
  std::unique_ptr<Kernel> (*make)(const KernelSetup&);
};

// In display order.
[[nodiscard]] std::span<const KernelInfo> registered_kernels() noexcept;

// Throws std::invalid_argument naming the kernel and listing the known ones,
// naming the thread count and the kernel's limit, or naming a scheme the
// kernel does not implement or the step cannot use (check_contact_scheme).
[[nodiscard]] const KernelInfo& find_kernel(std::string_view name);
[[nodiscard]] std::unique_ptr<Kernel> make_kernel(std::string_view name, const KernelSetup& setup);

// The one check of a thread count against a kernel, for every caller (the
// scene validator, the planner, make_kernel): throws std::invalid_argument
// naming the value, the kernel and the allowed range [1, info.max_threads].
void require_thread_count(const KernelInfo& info, int threads);

[[nodiscard]] bool implements(const KernelInfo& info, const ContactScheme& scheme) noexcept;
// Throws std::invalid_argument naming the scheme, the kernel and the schemes it takes.
void require_implemented(const KernelInfo& info, const ContactScheme& scheme);

// The registered kernel that runs `kernel`'s layout at `precision` ("double" or
// "float"): the kernel itself, or its precision twin (simd -> simd-float). Throws
// std::invalid_argument naming the value and the kernels that have it.
[[nodiscard]] std::string kernel_at_precision(std::string_view kernel, std::string_view precision);

// "oracle, aos, ..." for messages and --help.
[[nodiscard]] std::string kernel_names();

}  // namespace shearbench
