#!/usr/bin/env bash
# Set up and build, then run the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/setup.sh

ctest --preset release
