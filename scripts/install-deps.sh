#!/usr/bin/env bash
# Installs every Debian 12 package whirl needs: the libraries of the module table in
# docs/architecture.md, the build and test tools, and FCL and octomap for bench_screen_fcl.
# Idempotent: when everything is present it prints nothing and touches nothing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libbullet-dev libeigen3-dev libopencv-dev libpcl-dev libceres-dev libapriltag-dev
  libgtest-dev libgmock-dev libbenchmark-dev liburdfdom-dev libassimp-dev libtorch-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev
  libzmq3-dev cppzmq-dev python3-zmq  # the Stretch link (docs/robot-link.md)
  python3-yaml  # the live session tests read calibration.yaml and the task files (tests/live/)
  python3-torch python3-torchvision  # scripts/export-encoders.py: r3d_18 / resnet18 as TorchScript (cli.torchscript_encoders)
  libfcl-dev liboctomap-dev  # bench_screen_fcl only: the screen beside FCL (docs/twin.md)
  # --- whirl study on a Slurm cluster: the cli.study_slurm test's single-node Slurm (docs/cluster.md)
  slurm-wlm munge iproute2 procps  # iproute2: ss (slurm-start.sh finds free ports); procps: pgrep (the test)
  # --- end
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
((${#missing[@]})) || exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "install-deps: installing ${#missing[@]} Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/whirl-apt.log 2>&1 || {
  echo "install-deps: apt-get install failed; the last lines of /tmp/whirl-apt.log:" >&2
  tail -n 20 /tmp/whirl-apt.log >&2
  exit 1
}
echo "install-deps: done"
