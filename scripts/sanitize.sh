#!/usr/bin/env bash
# The fast subset of the tests (label sanitize_subset, listed in
# tests/CMakeLists.txt) built and run under AddressSanitizer and
# UndefinedBehaviorSanitizer. Needs what scripts/setup.sh installs.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/build_helpers.sh
set_ccache_launcher
cmake --preset sanitize -DSHEARBENCH_LAMMPS=OFF "${launcher[@]}" >/dev/null
cmake --build --preset sanitize -j "$(nproc)" --target sanitize_subset
# KernelDeterminism (1 to 4 threads, bitwise) is left to the release run: under
# ASan it is a seventh of the subset's time and runs no code the crosschecks do not.
ctest --preset sanitize -L sanitize_subset -E '^KernelDeterminism\.'

