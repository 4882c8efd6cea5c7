#pragma once
// --scheme NAME and --precision double|float, shared by the subcommands.

#include <string>

#include <CLI/CLI.hpp>

#include <shearbench/physics/contact_scheme.hpp>

namespace shearbench::cli {

inline CLI::Option* add_scheme_option(CLI::App& command, ContactScheme& scheme) {
  std::string help = "Integration of the series contact law:";
  std::vector<std::string> names;
  for (const NamedScheme& s : kContactSchemes) {
    help += "\n  " + std::string(s.name) + ": " + std::string(s.summary);
    names.emplace_back(s.name);
  }
  return command
      .add_option_function<std::string>(
          "--scheme", [&scheme](const std::string& name) { scheme = parse_contact_scheme(name); }, help)
      ->check(CLI::IsMember(names))
      ->default_str(std::string(to_string(kPlainScheme)));
}

inline CLI::Option* add_precision_option(CLI::App& command, std::string& precision) {
  return command
      .add_option("--precision", precision,
                  "Precision of the pair arithmetic: double, or float (the kernel's float twin, e.g. simd -> "
                  "simd-float)")
      ->check(CLI::IsMember({"double", "float"}))
      ->capture_default_str();
}

}  // namespace shearbench::cli
