#!/usr/bin/env bash
# The test command of README.md: installs what is missing, configures, builds, and runs the whole
# ctest suite (unit tests per module and the command-line end-to-end tests).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
cd build
ctest -j2 --output-on-failure --timeout 1200
