#pragma once
// The OpenMP runtime settings the programs (shearbench, shearbench_bench) run
// with by default, where the user's environment does not say otherwise, and the
// record of what a run actually used.
//
// Why defaults at all, and why these: measured on a 2-core machine
// (scripts/bench_under_load.sh, full steps of every threaded kernel at N = 108
// and 10976, three interleaved rounds) with one other CPU-bound process, 2
// threads ran at 0.33 to 0.49 of 1 thread's rate at N = 10976 (0.04 to 0.07 at
// N = 108) with passive waiting after a short spin (OMP_WAIT_POLICY=passive,
// GOMP_SPINCOUNT=10000), 0.26 to 0.39 (0.08 to 0.16) with libgomp's unset
// policy (300000 spins, then sleep) and 0.59 to 0.83 (0.13 to 0.27) with active
// waiting: a thread that sleeps at a barrier gives its core to the other
// process and waits a scheduler slice to get it back, at every step. Alone, the
// three did not differ beyond the noise. Active waiting is the least bad; no
// setting kept 2 threads at 1 thread's rate under load (results/README.md).
// When more threads than cores run, libgomp itself cuts an active spin to 1000.
//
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
    {"OMP_WAIT_POLICY", "active",
     "a thread waiting at a barrier keeps its core: under load, one that sleeps loses it to the other process for a "
     "time slice at every step (measured: the slowest of the settings tried)"},
    {"GOMP_SPINCOUNT", "30000000000",
     "libgomp's own spin count for active waiting, stated so that the record shows it (libgomp lowers it to 1000 by "
     "itself when more threads than cores run)"},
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
