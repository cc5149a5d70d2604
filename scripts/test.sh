#!/usr/bin/env bash
# Runs every test: installs what is missing, builds the dev preset (warnings as errors) and runs ctest,
# then the same tests under ASan+UBSan (the asan preset). WORKZONE_TEST_ASAN=0 skips the sanitizer pass.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
cmake --preset dev >/dev/null
cmake --build --preset dev
ctest --preset dev
if [[ ${WORKZONE_TEST_ASAN:-1} == 1 ]]; then
  cmake --preset asan >/dev/null
  cmake --build --preset asan
  ctest --preset asan
fi
