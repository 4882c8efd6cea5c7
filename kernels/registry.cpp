#include <shearbench/kernels/registry.hpp>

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

template <ContactKernel K>
constexpr KernelInfo info_of() {
  double tolerance = 1e-12;
  if constexpr (requires { K::crosscheck_tolerance; }) tolerance = K::crosscheck_tolerance;
  std::string_view precision = "double";
  if constexpr (requires { K::precision; }) precision = K::precision;
  return {K::name, K::description, K::max_threads, tolerance, precision, contact_events_of<K>(), &make_adapter<K>};
}

// Explicit list rather than static self-registration: the order is fixed and
// nothing depends on static-initialisation order or on the linker keeping
// otherwise unreferenced objects.
constexpr std::array kKernels{
    info_of<OracleKernel>(), info_of<AosKernel>(),  info_of<ColouredCellKernel>(),
    info_of<SoaKernel>(),    info_of<SimdKernel>(), info_of<SimdFloatKernel>(),
};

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
  // Twins are named <double kernel>-float.
  constexpr std::string_view suffix = "-float";
  const std::string twin = precision == "float"       ? std::string(kernel) + std::string(suffix)
                           : kernel.ends_with(suffix) ? std::string(kernel.substr(0, kernel.size() - suffix.size()))
                                                      : std::string();
  for (const auto& other : kKernels) {
    if (other.name == twin && other.precision == precision) return twin;
  }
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
