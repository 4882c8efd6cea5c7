// `shearbench kernels [--json]`: the registered kernels, in display order, and
// with --json every fact of each (what scripts read instead of their own lists).

#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/formats/json_output.hpp>

#include "commands.hpp"

namespace shearbench::cli {
namespace {

nlohmann::json kernel_json(const KernelInfo& kernel) {
  nlohmann::json schemes = nlohmann::json::array();
  for (const NamedScheme& s : kContactSchemes) {
    if (implements(kernel, s.scheme)) schemes.push_back(s.name);
  }
  return {
      {"name", kernel.name},
      {"description", kernel.description},
      {"max_threads", kernel.max_threads},
      {"crosscheck_tolerance", kernel.crosscheck_tolerance},
      {"precision", kernel.precision},
      {"thread_invariant", kernel.thread_invariant},
      {"precision_twin",
       kernel.precision_twin.empty() ? nlohmann::json(nullptr) : nlohmann::json(kernel.precision_twin)},
      {"display_order", kernel.display_order},
      {"schemes", schemes},
  };
}

}  // namespace

void add_kernels_command(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  auto* command = app.add_subcommand("kernels", "List the registered contact kernels");
  command->add_flag("--json", *json,
                    "Print one JSON object: {\"kernels\": [...]} in display order, each with its name, description, "
                    "max_threads, crosscheck_tolerance, precision, thread_invariant, precision_twin (or null), "
                    "display_order and schemes; and \"openmp\": the OpenMP settings this process runs with");
  command->callback([json] {
    if (*json) {
      nlohmann::json kernels = nlohmann::json::array();
      for (const KernelInfo& kernel : registered_kernels()) kernels.push_back(kernel_json(kernel));
      fmt::print("{}\n", nlohmann::json{{"kernels", kernels}, {"openmp", openmp_json()}}.dump(2));
      return;
    }
    for (const KernelInfo& kernel : registered_kernels()) {
      fmt::print("{:<16} threads 1..{:<3} {}\n", kernel.name, kernel.max_threads, kernel.description);
    }
  });
}

}  // namespace shearbench::cli
