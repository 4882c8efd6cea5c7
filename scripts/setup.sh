#!/usr/bin/env bash
# Installs the Debian packages shearbench needs (only those missing), then
# configures and builds the release preset. Sourced by main-job.sh and test.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

packages=(
  cmake g++ make git pkg-config clang-format ccache
  libgomp1 libeigen3-dev libfmt-dev libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  libgtest-dev libbenchmark-dev
  gnuplot-nox python3
  python3-pandas python3-ase  # tests/csv_format_test.py, tests/xyz_dump_test.py
  python3-scipy               # the U test of shearbench_reports.bench_compare, the t test of shearbench_reports.tradeoff_report
  lammps liblammps-dev openmpi-bin  # shearbench-lammps (suite/lammps) and its mpirun tests
)
# (scripts/tsan.sh installs what its ThreadSanitizer build needs besides these:
# clang, libomp-dev, libclang-rt-14-dev.)
source scripts/build_helpers.sh
install_missing setup "${packages[@]}"
set_ccache_launcher
cmake --preset release -DSHEARBENCH_WERROR="${SHEARBENCH_WERROR:-OFF}" "${launcher[@]}" >/dev/null
cmake --build --preset release -j "$(nproc)"
