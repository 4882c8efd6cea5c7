// `shearbench kernels`: the registered kernels.

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>

#include "commands.hpp"

namespace shearbench::cli {

void add_kernels_command(CLI::App& app) {
  auto* command = app.add_subcommand("kernels", "List the registered contact kernels");
  command->callback([] {
    for (const KernelInfo& info : registered_kernels()) {
      fmt::print("{:<16} threads 1..{:<3} {}\n", info.name, info.max_threads, info.description);
    }
  });
}

}  // namespace shearbench::cli
