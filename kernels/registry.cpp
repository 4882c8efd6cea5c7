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
  return {K::name, K::description, K::max_threads, tolerance, &make_adapter<K>};
}

// Explicit list rather than static self-registration: the order is fixed and
// nothing depends on static-initialisation order or on the linker keeping
// otherwise unreferenced objects.
constexpr std::array kKernels{
    info_of<OracleKernel>(),
    info_of<AosKernel>(),
    info_of<ColouredCellKernel>(),
    info_of<SoaKernel>(),
    info_of<SimdKernel>(),
    info_of<SimdFloatKernel>(),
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

std::unique_ptr<Kernel> make_kernel(std::string_view name, const KernelSetup& setup) {
  const KernelInfo& info = find_kernel(name);
  if (setup.threads < 1 || setup.threads > info.max_threads) {
    throw std::invalid_argument("threads = " + std::to_string(setup.threads) + " is out of range for kernel '" +
                                std::string(name) + "': it must be between 1 and " +
                                std::to_string(info.max_threads));
  }
  return info.make(setup);
}

}  // namespace shearbench
