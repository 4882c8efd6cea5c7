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
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if ((${#missing[@]})); then
  echo "tsan: installing ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake --preset tsan -DSHEARBENCH_LAMMPS=OFF "${launcher[@]}" >/dev/null
cmake --build --preset tsan -j "$(nproc)" --target tsan_subset
ctest --preset tsan -L tsan_subset
