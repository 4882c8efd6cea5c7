#!/usr/bin/env bash
# The thread-count subset of the tests (label tsan_subset, listed in
# tests/CMakeLists.txt) built with clang and LLVM's OpenMP runtime and run under
# ThreadSanitizer: every threaded kernel on 1 to 4 threads at small N, and the
# race controls (a deliberate lost update that ThreadSanitizer must report, the
# benchmarks' synchronised variants that it must not). GCC's libgomp hides its
# synchronisation from ThreadSanitizer; libomp's Archer tool (libarcher.so,
# loaded by libomp by itself) reports it. Needs what scripts/setup.sh installs;
# installs its own packages where missing.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# clang, libomp (with Archer) and clang's ThreadSanitizer runtime, which clang
# only recommends (Debian 12: clang 14).
packages=(clang libomp-dev libclang-rt-14-dev)
source scripts/build_helpers.sh
install_missing tsan "${packages[@]}"
set_ccache_launcher
cmake --preset tsan -DSHEARBENCH_LAMMPS=OFF "${launcher[@]}" >/dev/null
cmake --build --preset tsan -j "$(nproc)" --target tsan_subset
ctest --preset tsan -L tsan_subset
