#include <shearbench/io/openmp_defaults.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>

namespace shearbench {
namespace {

bool is_wait_variable(std::string_view variable) {
  return variable == "OMP_WAIT_POLICY" || variable == "GOMP_SPINCOUNT";
}

// The guard's two fields; nullopt when the guard is absent.
struct Guard {
  long pid = -1;
  std::vector<std::string> set;
};

std::optional<Guard> parse_guard(const char* text) {
  if (text == nullptr) return std::nullopt;
  Guard guard;
  const std::string_view value(text);
  const auto pid_at = value.find("pid=");
  if (pid_at != std::string_view::npos) guard.pid = std::strtol(text + pid_at + 4, nullptr, 10);
  const auto set_at = value.find("set=");
  if (set_at != std::string_view::npos) {
    std::string_view names = value.substr(set_at + 4);
    while (!names.empty()) {
      const auto comma = names.find(',');
      guard.set.emplace_back(names.substr(0, comma));
      if (comma == std::string_view::npos) break;
      names.remove_prefix(comma + 1);
    }
  }
  return guard;
}

// This process's record, filled once by apply_openmp_defaults() or on first use.
std::optional<OpenMPEnvironment>& recorded() {
  static std::optional<OpenMPEnvironment> environment;
  return environment;
}

const char* getenv_lookup(const char* name) { return std::getenv(name); }

}  // namespace

std::string_view to_string(OpenMPSource source) {
  switch (source) {
    case OpenMPSource::user:
      return "user";
    case OpenMPSource::program_default:
      return "default";
    case OpenMPSource::unset:
      return "unset";
  }
  return "unset";
}

std::vector<std::pair<std::string, std::string>> openmp_defaults_to_apply(const EnvironmentLookup& lookup) {
  std::vector<std::pair<std::string, std::string>> to_set;
  if (lookup(std::string(kOpenMPGuardVariable).c_str()) != nullptr) return to_set;
  const bool user_chose_waiting = std::any_of(kOpenMPDefaults.begin(), kOpenMPDefaults.end(), [&](const auto& d) {
    return is_wait_variable(d.variable) && lookup(std::string(d.variable).c_str()) != nullptr;
  });
  for (const OpenMPDefault& d : kOpenMPDefaults) {
    const std::string variable(d.variable);
    if (lookup(variable.c_str()) != nullptr) continue;
    if (user_chose_waiting && is_wait_variable(d.variable)) continue;
    to_set.emplace_back(variable, std::string(d.value));
  }
  return to_set;
}

OpenMPEnvironment describe_openmp_environment(const EnvironmentLookup& lookup, long pid) {
  OpenMPEnvironment environment;
  const std::optional<Guard> guard = parse_guard(lookup(std::string(kOpenMPGuardVariable).c_str()));
  environment.re_executed = guard && guard->pid == pid;
  for (const OpenMPDefault& d : kOpenMPDefaults) {
    OpenMPSetting setting;
    setting.variable = std::string(d.variable);
    if (const char* value = lookup(setting.variable.c_str())) {
      setting.value = value;
      // Listed by the guard and still the program's value: the program set it
      // (in this process's re-execution, or in a parent shearbench program).
      const bool set_by_program =
          guard && std::find(guard->set.begin(), guard->set.end(), setting.variable) != guard->set.end();
      setting.source = set_by_program && *setting.value == d.value ? OpenMPSource::program_default : OpenMPSource::user;
    }
    environment.settings.push_back(std::move(setting));
  }
  return environment;
}

void apply_openmp_defaults(char** argv, std::string_view program) {
  const auto to_set = openmp_defaults_to_apply(getenv_lookup);
  if (!to_set.empty()) {
    std::string names;
    for (const auto& [variable, value] : to_set) {
      ::setenv(variable.c_str(), value.c_str(), 1);
      names += (names.empty() ? "" : ",") + variable;
    }
    const std::string guard = fmt::format("pid={};set={}", static_cast<long>(::getpid()), names);
    ::setenv(std::string(kOpenMPGuardVariable).c_str(), guard.c_str(), 1);
    ::execv("/proc/self/exe", argv);
    // Only reached when the exec failed: libgomp has read the environment as the
    // user gave it, so take the defaults back out and say so.
    const std::string reason = std::strerror(errno);
    for (const auto& [variable, value] : to_set) ::unsetenv(variable.c_str());
    ::unsetenv(std::string(kOpenMPGuardVariable).c_str());
    OpenMPEnvironment environment = describe_openmp_environment(getenv_lookup, static_cast<long>(::getpid()));
    environment.note = fmt::format(
        "re-executing /proc/self/exe to apply the OpenMP defaults ({}) failed: {}; running with libgomp's own "
        "settings",
        names, reason);
    fmt::print(stderr, "{}: warning: {}\n", program, environment.note);
    recorded() = std::move(environment);
    return;
  }
  recorded() = describe_openmp_environment(getenv_lookup, static_cast<long>(::getpid()));
}

const OpenMPEnvironment& openmp_environment() {
  if (!recorded()) recorded() = describe_openmp_environment(getenv_lookup, static_cast<long>(::getpid()));
  return *recorded();
}

std::string describe(const OpenMPEnvironment& environment) {
  std::string text;
  for (const OpenMPSetting& s : environment.settings) {
    if (!text.empty()) text += ", ";
    text += s.value ? fmt::format("{}={} ({})", s.variable, *s.value, to_string(s.source))
                    : fmt::format("{} unset", s.variable);
  }
  if (!environment.note.empty()) text += "; " + environment.note;
  return text;
}

}  // namespace shearbench
