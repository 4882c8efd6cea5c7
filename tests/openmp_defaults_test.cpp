// The OpenMP defaults (openmp_defaults.hpp): applied only where the user has
// not set a variable, the program re-executed at most once to apply them, and
// what a run used reported with where each value came from. The decision
// itself is checked on given environments; the programs are then run with
// their environment cleared or set, and libgomp's own report of the
// environment it read (OMP_DISPLAY_ENV) shows what it really used and how
// many times the program started.

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_command.hpp"

#include <shearbench/io/openmp_defaults.hpp>

namespace shearbench {
namespace {

using Environment = std::map<std::string, std::string>;

EnvironmentLookup lookup_in(const Environment& environment) {
  return [&environment](const char* name) -> const char* {
    const auto found = environment.find(name);
    return found == environment.end() ? nullptr : found->second.c_str();
  };
}

std::string default_of(std::string_view variable) {
  for (const OpenMPDefault& d : kOpenMPDefaults) {
    if (d.variable == variable) return std::string(d.value);
  }
  ADD_FAILURE() << variable << " has no default";
  return {};
}

const OpenMPSetting& setting(const OpenMPEnvironment& environment, const std::string& variable) {
  for (const OpenMPSetting& s : environment.settings) {
    if (s.variable == variable) return s;
  }
  throw std::logic_error(variable + " is not reported");
}

TEST(OpenMPDefaults, AnEmptyEnvironmentGetsEveryDefault) {
  const Environment empty;
  const auto to_set = openmp_defaults_to_apply(lookup_in(empty));
  ASSERT_EQ(to_set.size(), kOpenMPDefaults.size());
  for (std::size_t i = 0; i < to_set.size(); ++i) {
    EXPECT_EQ(to_set[i].first, kOpenMPDefaults[i].variable);
    EXPECT_EQ(to_set[i].second, kOpenMPDefaults[i].value);
  }
}

TEST(OpenMPDefaults, AVariableTheUserSetIsLeftAlone) {
  const Environment user{{"OMP_PROC_BIND", "close"}};
  for (const auto& [variable, value] : openmp_defaults_to_apply(lookup_in(user))) {
    EXPECT_NE(variable, "OMP_PROC_BIND") << "overrode the user's " << variable;
  }
}

TEST(OpenMPDefaults, TheWaitPolicyAndSpinCountAreOneChoice) {
  // OMP_WAIT_POLICY=active must mean libgomp's active waiting, not active
  // waiting capped by the program's spin count (and the same the other way).
  for (const char* variable : {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT"}) {
    const Environment user{{variable, "1"}};
    const auto to_set = openmp_defaults_to_apply(lookup_in(user));
    ASSERT_EQ(to_set.size(), 1u) << variable;
    EXPECT_EQ(to_set[0].first, "OMP_PROC_BIND") << variable;
  }
}

TEST(OpenMPDefaults, TheGuardMeansNoSecondExecution) {
  const Environment guarded{{std::string(kOpenMPGuardVariable), "pid=1;set=OMP_PROC_BIND"}};
  EXPECT_TRUE(openmp_defaults_to_apply(lookup_in(guarded)).empty());
}

TEST(OpenMPDefaults, SourcesComeFromTheGuardsList) {
  const Environment after_exec{{std::string(kOpenMPGuardVariable), "pid=42;set=GOMP_SPINCOUNT,OMP_PROC_BIND"},
                               {"OMP_WAIT_POLICY", "active"},
                               {"GOMP_SPINCOUNT", default_of("GOMP_SPINCOUNT")},
                               {"OMP_PROC_BIND", "true"}};
  const OpenMPEnvironment environment = describe_openmp_environment(lookup_in(after_exec), 42);
  EXPECT_TRUE(environment.re_executed);
  ASSERT_EQ(environment.settings.size(), kOpenMPDefaults.size());
  EXPECT_EQ(setting(environment, "OMP_WAIT_POLICY").source, OpenMPSource::user);  // not in the list
  EXPECT_EQ(setting(environment, "GOMP_SPINCOUNT").source, OpenMPSource::program_default);
  // Listed, but no longer the program's value: someone changed it since.
  EXPECT_EQ(setting(environment, "OMP_PROC_BIND").source, OpenMPSource::user);
  // Another process's guard (inherited from a parent): not this one's re-execution.
  EXPECT_FALSE(describe_openmp_environment(lookup_in(after_exec), 43).re_executed);
  const Environment empty;
  const OpenMPEnvironment nothing = describe_openmp_environment(lookup_in(empty), 42);
  EXPECT_FALSE(nothing.re_executed);
  for (const OpenMPSetting& s : nothing.settings) {
    EXPECT_EQ(s.source, OpenMPSource::unset) << s.variable;
    EXPECT_FALSE(s.value.has_value()) << s.variable;
  }
}

// The programs, run with a clean OpenMP environment plus `assignments`.
std::string clean_environment(const std::string& assignments) {
  std::string command = "env";
  for (const OpenMPDefault& d : kOpenMPDefaults) command += " -u " + std::string(d.variable);
  command += " -u " + std::string(kOpenMPGuardVariable) + " -u OMP_DISPLAY_ENV " + assignments + " ";
  return command;
}

test::CommandOutcome run_program(const std::string& assignments, const std::string& arguments) {
  return test::run_shell(clean_environment(assignments) + SHEARBENCH_EXECUTABLE + " " + arguments + " 2>/dev/null");
}

nlohmann::json reported_openmp(const std::string& assignments) {
  const test::CommandOutcome outcome = run_program(assignments, "kernels --json");
  EXPECT_EQ(outcome.status, 0) << outcome.output;
  return nlohmann::json::parse(outcome.output)["openmp"];
}

TEST(OpenMPDefaultsProgram, WithNothingSetItReportsTheDefaults) {
  const nlohmann::json openmp = reported_openmp("");
  EXPECT_TRUE(openmp["re_executed"].get<bool>()) << openmp.dump(2);
  EXPECT_TRUE(openmp["note"].is_null()) << openmp.dump(2);
  for (const OpenMPDefault& d : kOpenMPDefaults) {
    const auto& s = openmp["settings"][std::string(d.variable)];
    EXPECT_EQ(s["value"], std::string(d.value)) << openmp.dump(2);
    EXPECT_EQ(s["source"], "default") << openmp.dump(2);
  }
}

TEST(OpenMPDefaultsProgram, TheUsersValuesAreKeptAndReportedAsTheUsers) {
  const nlohmann::json openmp = reported_openmp("OMP_WAIT_POLICY=active OMP_PROC_BIND=close");
  const auto& settings = openmp["settings"];
  EXPECT_EQ(settings["OMP_WAIT_POLICY"]["value"], "active") << openmp.dump(2);
  EXPECT_EQ(settings["OMP_WAIT_POLICY"]["source"], "user") << openmp.dump(2);
  EXPECT_EQ(settings["OMP_PROC_BIND"]["value"], "close") << openmp.dump(2);
  EXPECT_EQ(settings["OMP_PROC_BIND"]["source"], "user") << openmp.dump(2);
  // The user chose the waiting: the program's spin count is not added to it.
  EXPECT_TRUE(settings["GOMP_SPINCOUNT"]["value"].is_null()) << openmp.dump(2);
  EXPECT_EQ(settings["GOMP_SPINCOUNT"]["source"], "unset") << openmp.dump(2);
  // Nothing was left to apply: no re-execution.
  EXPECT_FALSE(openmp["re_executed"].get<bool>()) << openmp.dump(2);
}

TEST(OpenMPDefaultsProgram, WithTheGuardPresentItDoesNotReExecute) {
  const nlohmann::json openmp = reported_openmp(std::string(kOpenMPGuardVariable) + "='pid=1;set='");
  EXPECT_FALSE(openmp["re_executed"].get<bool>()) << openmp.dump(2);
  for (const OpenMPDefault& d : kOpenMPDefaults) {
    EXPECT_EQ(openmp["settings"][std::string(d.variable)]["source"], "unset") << openmp.dump(2);
  }
}

// libgomp prints the settings it read, once per start of the program.
int starts(const std::string& display) {
  int count = 0;
  for (std::size_t at = 0; (at = display.find("OPENMP DISPLAY ENVIRONMENT BEGIN", at)) != std::string::npos; ++at) {
    ++count;
  }
  return count;
}

std::string libgomp_display(const std::string& assignments) {
  const test::CommandOutcome outcome = test::run_shell(clean_environment("OMP_DISPLAY_ENV=verbose " + assignments) +
                                                       SHEARBENCH_EXECUTABLE + " --version 2>&1");
  EXPECT_EQ(outcome.status, 0) << outcome.output;
  return outcome.output;
}

TEST(OpenMPDefaultsProgram, LibgompRunsWithTheDefaultsAfterExactlyOneReExecution) {
  const std::string display = libgomp_display("");
  EXPECT_EQ(starts(display), 2) << display;
  const std::string last = display.substr(display.rfind("OPENMP DISPLAY ENVIRONMENT BEGIN"));
  // libgomp prints the policy in capitals.
  std::string policy = default_of("OMP_WAIT_POLICY");
  std::transform(policy.begin(), policy.end(), policy.begin(), [](unsigned char c) { return std::toupper(c); });
  EXPECT_NE(last.find("OMP_WAIT_POLICY = '" + policy + "'"), std::string::npos) << last;
  EXPECT_NE(last.find("GOMP_SPINCOUNT = '" + default_of("GOMP_SPINCOUNT") + "'"), std::string::npos) << last;
  EXPECT_NE(last.find("OMP_PROC_BIND = 'FALSE'"), std::string::npos) << last;
  // --version says what was used, and where it came from.
  EXPECT_NE(last.find("OMP_WAIT_POLICY=" + default_of("OMP_WAIT_POLICY") + " (default)"), std::string::npos) << last;
}

TEST(OpenMPDefaultsProgram, NoReExecutionWhenTheUserSetEverythingOrTheGuardIsThere) {
  EXPECT_EQ(starts(libgomp_display("OMP_WAIT_POLICY=active OMP_PROC_BIND=true")), 1);
  EXPECT_EQ(starts(libgomp_display(std::string(kOpenMPGuardVariable) + "='pid=1;set='")), 1);
}

TEST(OpenMPDefaultsProgram, AFailedReExecutionRunsOnAndSaysSo) {
  // Without /proc (a private mount namespace, which needs the privilege to
  // make one) /proc/self/exe cannot be executed.
  const std::string isolate = "unshare --mount --propagation private sh -c 'umount -l /proc && ";
  if (test::run_shell(isolate + "true' 2>/dev/null").status != 0) {
    GTEST_SKIP() << "cannot make a mount namespace without /proc here";
  }
  const test::CommandOutcome outcome =
      test::run_shell(isolate + clean_environment("") + SHEARBENCH_EXECUTABLE + " kernels --json' 2>&1");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto json_at = outcome.output.find('{');
  ASSERT_NE(json_at, std::string::npos) << outcome.output;
  const std::string warning = outcome.output.substr(0, json_at);
  EXPECT_NE(warning.find("shearbench: warning: re-executing /proc/self/exe"), std::string::npos) << warning;
  const nlohmann::json openmp = nlohmann::json::parse(outcome.output.substr(json_at))["openmp"];
  EXPECT_FALSE(openmp["re_executed"].get<bool>()) << openmp.dump(2);
  EXPECT_TRUE(openmp["note"].is_string()) << openmp.dump(2);
  // What libgomp read: nothing of the program's.
  for (const OpenMPDefault& d : kOpenMPDefaults) {
    EXPECT_EQ(openmp["settings"][std::string(d.variable)]["source"], "unset") << openmp.dump(2);
  }
}

TEST(OpenMPDefaultsProgram, TheShearSummaryRecordsTheSettings) {
  const auto out =
      std::filesystem::path(::testing::TempDir()) / ("shearbench-openmp-test-" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const test::CommandOutcome outcome = run_program(
      "OMP_PROC_BIND=spread", "shear --n 108 --phi 0.5 --steps 20 --packing-sweeps 5 --out " + out.string());
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  std::ifstream file(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(file);
  const auto& settings = summary["openmp"]["settings"];
  EXPECT_EQ(settings["OMP_PROC_BIND"]["value"], "spread") << summary["openmp"].dump(2);
  EXPECT_EQ(settings["OMP_PROC_BIND"]["source"], "user") << summary["openmp"].dump(2);
  EXPECT_EQ(settings["OMP_WAIT_POLICY"]["source"], "default") << summary["openmp"].dump(2);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace shearbench
