#include <shearbench/kernels/registry.hpp>

#include <algorithm>
#include <array>
#include <stdexcept>

#include "aos/aos_kernel.hpp"
#include "cells_coloured/coloured_cell_kernel.hpp"
#include "oracle/oracle_kernel.hpp"
#include "soa/soa_kernel.hpp"
#include "simd/simd_kernel.hpp"

namespace shearbench {
namespace {

template <ContactKernel K>
std::unique_ptr<Kernel> make_adapter(const KernelSetup& setup) {
  return std::make_unique<KernelAdapter<K>>(setup);
}

// What a kernel's registration states besides the traits its class declares
// (name, description, threads, crosscheck tolerance, precision, schemes).
struct Registration {
  int display_order;              // KernelInfo::display_order
  bool thread_invariant = false;  // KernelInfo::thread_invariant
  std::string_view precision_twin{};
};

template <ContactKernel K>
constexpr KernelInfo registration(const Registration& r) {
  double tolerance = 1e-12;
  if constexpr (requires { K::crosscheck_tolerance; }) tolerance = K::crosscheck_tolerance;
  std::string_view precision = "double";
  if constexpr (requires { K::precision; }) precision = K::precision;
  return {.name = K::name,
          .description = K::description,
          .max_threads = K::max_threads,
          .crosscheck_tolerance = tolerance,
          .precision = precision,
          .contact_events = contact_events_of<K>(),
          .thread_invariant = r.thread_invariant,
          .precision_twin = r.precision_twin,
          .display_order = r.display_order,
          .make = &make_adapter<K>};
}

template <std::size_t N>
constexpr std::array<KernelInfo, N> in_display_order(std::array<KernelInfo, N> kernels) {
  std::sort(kernels.begin(), kernels.end(),
            [](const KernelInfo& a, const KernelInfo& b) { return a.display_order < b.display_order; });
  return kernels;
}

template <std::size_t N>
constexpr const KernelInfo* registered(const std::array<KernelInfo, N>& kernels, std::string_view name) {
  for (const KernelInfo& k : kernels) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

// The facts hold together: display orders are 0..N-1, names are unique, and a
// precision twin is registered, at the other precision, with this kernel as its twin.
template <std::size_t N>
constexpr bool consistent(const std::array<KernelInfo, N>& kernels) {
  for (std::size_t i = 0; i < N; ++i) {
    if (kernels[i].display_order != static_cast<int>(i)) return false;
    if (registered(kernels, kernels[i].name) != &kernels[i]) return false;
    if (kernels[i].precision_twin.empty()) continue;
    const KernelInfo* twin = registered(kernels, kernels[i].precision_twin);
    if (twin == nullptr || twin->precision == kernels[i].precision || twin->precision_twin != kernels[i].name) {
      return false;
    }
  }
  return true;
}

// Explicit list rather than static self-registration: nothing depends on
// static-initialisation order or on the linker keeping otherwise unreferenced
// objects. A kernel is one line here; its class states the rest.
constexpr std::array kKernels = in_display_order(std::array{
    registration<OracleKernel>({.display_order = 0, .thread_invariant = true}),  // serial: one thread count
    registration<AosKernel>({.display_order = 1, .thread_invariant = true}),
    registration<ColouredCellKernel>({.display_order = 2, .thread_invariant = true}),
    registration<SoaKernel>({.display_order = 3, .thread_invariant = true}),
    registration<SimdKernel>({.display_order = 4, .thread_invariant = true, .precision_twin = "simd-float"}),
    registration<SimdFloatKernel>({.display_order = 5, .thread_invariant = true, .precision_twin = "simd"}),
});
static_assert(consistent(kKernels), "display orders must be 0..N-1, names unique, and precision twins mutual");

}  // namespace

std::span<const KernelInfo> registered_kernels() noexcept { return kKernels; }

std::string kernel_names() {
  std::string names;
  for (const auto& info : kKernels) {
    if (!names.empty()) names += ", ";
    names += info.name;
  }
  return names;
}

const KernelInfo& find_kernel(std::string_view name) {
  for (const auto& info : kKernels) {
    if (info.name == name) return info;
  }
  throw std::invalid_argument("unknown kernel '" + std::string(name) + "': choose one of " + kernel_names());
}

void require_thread_count(const KernelInfo& info, int threads) {
  if (threads < 1 || threads > info.max_threads) {
    throw std::invalid_argument("threads = " + std::to_string(threads) + " is out of range for kernel '" +
                                std::string(info.name) + "': it must be in [1, " + std::to_string(info.max_threads) +
                                "]");
  }
}

std::unique_ptr<Kernel> make_kernel(std::string_view name, const KernelSetup& setup) {
  const KernelInfo& info = find_kernel(name);
  // A library boundary: callers outside the harness may pass anything.
  require_thread_count(info, setup.threads);
  require_implemented(info, setup.scheme);
  check_contact_scheme(setup.model, setup.law, setup.dt, setup.scheme, setup.allow_unstable_scheme);
  return info.make(setup);
}

std::string kernel_at_precision(std::string_view kernel, std::string_view precision) {
  if (precision != "double" && precision != "float") {
    throw std::invalid_argument("precision = '" + std::string(precision) + "' is unknown: choose double or float");
  }
  const KernelInfo& info = find_kernel(kernel);
  if (info.precision == precision) return std::string(kernel);
  if (!info.precision_twin.empty()) return std::string(info.precision_twin);  // at the other precision
  std::string with;
  for (const auto& other : kKernels) {
    if (other.precision != precision) continue;
    if (!with.empty()) with += ", ";
    with += other.name;
  }
  throw std::invalid_argument("precision = " + std::string(precision) + " is not available for kernel '" +
                              std::string(kernel) + "': the kernels in " + std::string(precision) + " are " + with);
}

void require_implemented(const KernelInfo& info, const ContactScheme& scheme) {
  if (implements(info, scheme)) return;
  std::string names;
  for (const NamedScheme& s : kContactSchemes) {
    if (!implements(info, s.scheme)) continue;
    if (!names.empty()) names += ", ";
    names += s.name;
  }
  throw std::invalid_argument("scheme = '" + std::string(to_string(scheme)) + "' is not implemented by kernel '" +
                              std::string(info.name) + "': it takes " + names);
}

bool implements(const KernelInfo& info, const ContactScheme& scheme) noexcept {
  return (info.contact_events >> static_cast<unsigned>(scheme.events) & 1u) != 0;
}

}  // namespace shearbench
