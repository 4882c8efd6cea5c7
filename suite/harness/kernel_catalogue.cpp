#include <shearbench/harness/kernel_catalogue.hpp>

#include <shearbench/kernels/registry.hpp>

namespace shearbench::catalogue {

std::span<const KernelEntry> kernels() {
  static const std::vector<KernelEntry> entries = [] {
    std::vector<KernelEntry> out;
    for (const KernelInfo& info : registered_kernels()) {
      std::vector<std::string_view> schemes;
      for (const NamedScheme& s : kContactSchemes) {
        if (implements(info, s.scheme)) schemes.push_back(s.name);
      }
      out.push_back({info.name, info.description, info.max_threads, info.crosscheck_tolerance, info.precision,
                     info.thread_invariant, info.precision_twin, info.display_order, std::move(schemes)});
    }
    return out;
  }();
  return entries;
}

std::unique_ptr<Kernel> make(std::string_view name, const KernelSetup& setup) { return make_kernel(name, setup); }

std::string at_precision(std::string_view kernel, std::string_view precision) {
  return kernel_at_precision(kernel, precision);
}

}  // namespace shearbench::catalogue
