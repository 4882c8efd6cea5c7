// shearbench: one program, one subcommand per task.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include <shearbench/build_info/build_facts.hpp>
#include <shearbench/build_info/git_revision.hpp>
#include <shearbench/io/openmp_defaults.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  // First: libgomp has read its environment already; this may re-execute the program once.
  shearbench::apply_openmp_defaults(argv, "shearbench");
  CLI::App app{
      "shearbench: contact kernels and a Lees-Edwards shear box for the series spring-dashpot model "
      "of Zhang & Rauenzahn (J. Rheol. 1997). Units: a = 1, m = 1, T_n = sqrt(m/K) = 1."};
  app.set_version_flag(
      "--version",
      fmt::format("shearbench {}\ngit revision {}\nbuild type {}\ncompiler g++ {}\nflags {}\nopenmp {}",
                  shearbench::project_version(), shearbench::git_revision(), shearbench::build_type(), __VERSION__,
                  shearbench::cxx_flags(), shearbench::describe(shearbench::openmp_environment())),
      "Print the version, git revision, build flags and OpenMP settings, and exit");
  app.require_subcommand(1);
  app.fallthrough(false);
  shearbench::cli::add_curves_command(app);
  shearbench::cli::add_collide_command(app);
  shearbench::cli::add_shear_command(app);
  shearbench::cli::add_figures_command(app);
  shearbench::cli::add_kernels_command(app);
  shearbench::cli::add_scene_commands(app);
  shearbench::cli::add_crosscheck_command(app);
  shearbench::cli::add_export_lammps_command(app);
  shearbench::cli::add_accuracy_command(app);
  shearbench::cli::add_rheology_command(app);
  shearbench::cli::add_analyse_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    // app.exit prints the message (or the help); a bad option is bad input,
    // status 2 like every other, whatever CLI11's own code for it.
    return app.exit(error) == 0 ? 0 : 2;
  } catch (const shearbench::cli::Interrupted&) {
    return shearbench::cli::kInterruptedStatus;
  } catch (const std::invalid_argument& error) {
    fmt::print(stderr, "shearbench: error: {}\n", error.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // Runs are refused up front when their estimated memory exceeds the machine's
    // (memory_estimate.hpp); this is what is left when the estimate was short.
    fmt::print(stderr,
               "shearbench: failed: out of memory (std::bad_alloc); `shearbench plan` shows a scene's "
               "memory estimate\n");
    return 1;
  } catch (const std::length_error& error) {
    fmt::print(stderr, "shearbench: failed: a size is beyond what can be allocated ({})\n", error.what());
    return 1;
  } catch (const std::system_error& error) {
    // fmt's print throws this when standard output cannot take more.
    if (std::ferror(stdout)) {
      fmt::print(stderr, "shearbench: failed: cannot write standard output: {}\n", error.code().message());
    } else {
      fmt::print(stderr, "shearbench: failed: {}\n", error.what());
    }
    return 1;
  } catch (const std::exception& error) {
    fmt::print(stderr, "shearbench: failed: {}\n", error.what());
    return 1;
  }
  // What is still buffered for standard output may fail to go out (a full
  // disk, /dev/full, a closed pipe): that is a failure too.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    fmt::print(stderr, "shearbench: failed: cannot write standard output: {}\n", std::strerror(errno));
    return 1;
  }
  return 0;
}
