#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds with warnings as errors, runs every test
# (unit, command-line, integration) and then the unit tests again under ASan + UBSan.
# Usage: bash deploy/test.sh            (from the repository root)
#        VVT_SKIP_ASAN=1 bash deploy/test.sh   to skip the sanitizer pass locally
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash deploy/install-deps.sh

echo "== build (dev preset: Debug, -Werror)"
cmake --preset dev >/dev/null
cmake --build --preset dev -j "$jobs"
echo "== tests (dev)"
ctest --preset dev -j "$jobs"

if [[ "${VVT_SKIP_ASAN:-0}" != 1 ]]; then
  echo "== build (asan preset: ASan + UBSan, -Werror)"
  cmake --preset asan >/dev/null
  # Only the unit-test binaries (and vvtctl, which the CLI tests spawn): the integration tests
  # already ran above, and the sanitizer build of everything else would double CI time.
  cmake --build --preset asan -j "$jobs" --target \
    test_linalg test_lti test_ident test_control test_sim test_api test_cli test_server vvtctl
  echo "== unit tests (asan)"
  ctest --preset asan -j "$jobs" -L unit
fi
