#!/usr/bin/env bash
# The main job of README.md. Installs what is missing, configures and builds, then runs whirl on
# its built-in synthetic data: a D415-like camera watching a Stretch move an AprilTag on its
# gripper, calibrated camera-to-base with the report, overlays and residual plot in out/demo/.
# (Until `whirl demo` exists, this is the calibration of issue 2.)
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh whirl
out=out/demo
rm -rf "$out"
./build/apps/whirl calibrate synth --out "$out/dataset" --seed 0
./build/apps/whirl calibrate solve --dataset "$out/dataset" --out "$out/calibration.yaml" \
  --ground-truth "$out/dataset/ground_truth.yaml"
