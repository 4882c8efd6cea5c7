#pragma once
// The OpenMP runtime settings the programs (shearbench, shearbench_bench) run
// with by default, where the user's environment does not say otherwise, and the
// record of what a run actually used.
//
// Why defaults at all, and why these: measured on a 2-core machine
// (scripts/bench_under_load.sh, full steps of every threaded kernel at N = 108
// and 10976, three interleaved rounds; results/README.md, "Two threads under
// load"). With one other CPU-bound process, a 2-thread step waits at every
// barrier for a thread the scheduler has taken off its core: with a team that
// always runs on its threads, 2 threads ran at 0.38 to 0.46 of 1 thread's rate
// at N = 10976 with passive waiting after a short spin (OMP_WAIT_POLICY=passive,
// GOMP_SPINCOUNT=10000) and 0.58 to 0.95 with active waiting. The kernels'
// adaptive team (kernels/common/team_policy.hpp) then runs the threads' work on
// one thread; a worker that waits actively spins on its idle core all the
// while and competes with that thread and the other process, one that sleeps
// does not: with the adaptive team (every threaded kernel), 2 threads ran at
// 0.98 to 1.00 of 1 thread with passive waiting and 0.91 to 1.02 with active
// waiting (results/under_load/, N = 10976). Alone the two did not differ
// beyond the noise (1.40 to 1.48 and 1.36 to 1.47). Passive waiting after
// 10000 spins is the default.
// How: libgomp reads its environment once, when it is loaded, before main()
// runs, so setting a variable in main is too late. apply_openmp_defaults(),
// called first thing in main, sets the defaults the user has not set and
// re-executes the program (/proc/self/exe, same arguments) once, marked by the
// guard variable kOpenMPGuardVariable so that it never happens twice. If the
// exec fails, the program runs on with libgomp's own settings and says so on
// standard error and in what it records.
//
// The wait policy and the spin count are one choice: where the user sets
// either (OMP_WAIT_POLICY or GOMP_SPINCOUNT), the program sets neither, so that
// e.g. OMP_WAIT_POLICY=active means what libgomp documents (a spin count of 3e10)
// and not active waiting capped by the program's spin count.

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shearbench {

struct OpenMPDefault {
  std::string_view variable;
  std::string_view value;
  std::string_view reason;
};

// The program's defaults: the single place where their values are chosen.
inline constexpr std::array<OpenMPDefault, 3> kOpenMPDefaults{{
    {"OMP_WAIT_POLICY", "passive",
     "an idle worker sleeps instead of spinning: under load the kernels' adaptive team runs a step's work on one "
     "thread, and a spinning worker would take CPU from it and from the other process (measured at N = 10976: 2 "
     "threads at 0.98 to 1.00 of 1 thread under load, against 0.91 to 1.02 with active waiting; alone, no "
     "difference)"},
    {"GOMP_SPINCOUNT", "10000",
     "a short spin before sleeping, so that the barriers of a step on an idle machine rarely sleep (measured as fast "
     "as active waiting alone)"},
    {"OMP_PROC_BIND", "false",
     "threads are not bound to cores, so the scheduler can move one away from a core another process is using"},
}};

// Set by apply_openmp_defaults() for the re-executed program (and inherited by
// its children): "pid=<pid>;set=<the variables it set, comma separated>".
inline constexpr std::string_view kOpenMPGuardVariable = "SHEARBENCH_OPENMP_DEFAULTS";

enum class OpenMPSource {
  user,             // the environment the program was started with
  program_default,  // kOpenMPDefaults, set by apply_openmp_defaults()
  unset,            // neither: libgomp's own behaviour
};
[[nodiscard]] std::string_view to_string(OpenMPSource source);

struct OpenMPSetting {
  std::string variable;
  std::optional<std::string> value;  // empty: unset
  OpenMPSource source = OpenMPSource::unset;
};

struct OpenMPEnvironment {
  std::vector<OpenMPSetting> settings;  // one per kOpenMPDefaults entry, in its order
  bool re_executed = false;             // this process is the re-execution that applied defaults
  std::string note;                     // why a default is not in effect (a failed exec); empty when none
};

// The environment as seen by a lookup (getenv, or a test's map): nullptr when unset.
using EnvironmentLookup = std::function<const char*(const char*)>;

// What apply_openmp_defaults() would set, in kOpenMPDefaults order, before
// re-executing: empty when the guard variable is present (never a second exec)
// or when the user has set everything.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> openmp_defaults_to_apply(
    const EnvironmentLookup& lookup);

// What a process whose environment is `lookup` and whose id is `pid` runs with.
[[nodiscard]] OpenMPEnvironment describe_openmp_environment(const EnvironmentLookup& lookup, long pid);

// Called first thing in main, before anything else is done or printed: sets
// the defaults the user has not set and re-executes the program once (does not
// return then). `program` names the program in the warning printed when the exec fails.
void apply_openmp_defaults(char** argv, std::string_view program);

// What this process runs with (after apply_openmp_defaults, or without it:
// then every variable is the user's or unset).
[[nodiscard]] const OpenMPEnvironment& openmp_environment();

// One line: "OMP_WAIT_POLICY=passive (default), GOMP_SPINCOUNT=10000 (default), OMP_PROC_BIND=false (user)".
[[nodiscard]] std::string describe(const OpenMPEnvironment& environment);

}  // namespace shearbench
