#!/usr/bin/env bash
# Installs every Debian package the cell stack needs to build, run, test and review.
# Idempotent: packages already installed are skipped; `apt-get update` runs at most once per
# invocation and only when something is missing. Works as root or through sudo.
# Usage: scripts/install_deps.sh [--check | --dry-run]
#   --check    only report what is missing; exit 1 if anything is
#   --dry-run  also check that the archives can provide what is missing (no update, no install)
# CELL_EXTRA_PACKAGES (space-separated) adds packages to the list, for local additions and tests.
set -euo pipefail

# One package per line, grouped by what needs it. Debian bookworm names (no ros-noetic-*).
PACKAGES=(
  # build tools
  build-essential cmake pkg-config catkin python3-catkin-pkg python3-empy catkin-lint
  # ROS 1 core: master, roscpp, roslaunch, rostest, rosbag, command-line tools
  ros-core-dev ros-base-dev rosbash python3-roslaunch python3-rostest librostest-dev
  python3-rosbag librosbag-dev python3-rostopic python3-rosnode python3-rosparam
  ros-message-generation ros-message-runtime libstd-msgs-dev
  # nodelets and plugins
  libnodeletlib-dev libnodelet-dev libnodeletlib-tools pluginlib-dev libtopic-tools-dev
  # messages
  libsensor-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev libdiagnostic-msgs-dev
  ros-sensor-msgs ros-visualization-msgs ros-diagnostic-msgs
  # Python bindings of the messages, for rostopic, rosbag and the plotting scripts
  python3-std-msgs python3-sensor-msgs python3-geometry-msgs python3-visualization-msgs
  python3-diagnostic-msgs python3-tf2-msgs python3-rosgraph-msgs python3-std-srvs libstd-srvs-dev
  # robot description, kinematics, TF
  liburdf-dev liburdfdom-dev liburdfdom-tools libkdl-parser-dev liborocos-kdl-dev
  ros-robot-state-publisher libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev
  tf2-tools python3-tf2-ros
  # images and sensors
  libimage-transport-dev libcv-bridge-dev libimage-geometry-dev libmessage-filters-dev
  libdepth-image-proc-dev libdiagnostic-updater-dev
  # core libraries
  libeigen3-dev libboost-dev libopencv-dev libyaml-cpp-dev libassimp-dev libosmesa6-dev libbullet-dev
  # tests and benchmarks
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  # the black channel's check values (HMAC-SHA256) and random numbers
  libsodium-dev
  # the polishing process: its database (SOCI over SQLite and PostgreSQL; a PostgreSQL server for
  # the tests, started in a temporary folder) and the X3P files (zip)
  libsoci-dev libpq-dev libssl-dev libsqlite3-dev sqlite3 postgresql libzip-dev
  # the robot interface: Robot Web Services over HTTP with Digest authentication; the HMI's
  # HTTP server (cpp-httplib, Server-Sent Events) and JSON
  libcpp-httplib-dev nlohmann-json3-dev
  # the HMI's browser tests: Debian's Chromium, driven by playwright-core (npm, lockfile) through
  # its executablePath (Node.js >= 20 and npm run them: ./cell checks, see browser_deps)
  chromium
  # review: rviz headless, screenshots, plots
  rviz xvfb x11-utils libgl1-mesa-dri imagemagick python3-matplotlib python3-numpy python3-yaml
)
# shellcheck disable=SC2206
PACKAGES+=(${CELL_EXTRA_PACKAGES:-})

mode=install
case "${1:-}" in
  --check) mode=check ;;
  --dry-run) mode=dry-run ;;
  "") ;;
  *) echo "usage: $0 [--check | --dry-run]" >&2; exit 2 ;;
esac

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
if [[ $mode == check ]]; then
  echo "install_deps: missing: ${missing[*]}"
  exit 1
fi

if [[ $(id -u) -eq 0 ]]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
elif [[ $mode == install ]]; then
  echo "install_deps: need root or sudo to install: ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
echo "install_deps: missing ${#missing[@]} packages: ${missing[*]}"
if [[ $mode == install ]]; then
  "${SUDO[@]}" apt-get update -qq
fi

# Name every package the archive cannot provide, instead of apt's first error only.
unavailable=()
for pkg in "${missing[@]}"; do
  cand=$(apt-cache policy "$pkg" 2>/dev/null | awk '/Candidate:/ {print $2}')
  if [[ -z "$cand" || "$cand" == "(none)" ]]; then
    unavailable+=("$pkg")
  fi
done
if [[ ${#unavailable[@]} -gt 0 ]]; then
  echo "install_deps: ERROR: these packages cannot be had from the configured archives: ${unavailable[*]}" >&2
  echo "install_deps: this stack needs Debian 12 (bookworm) main; check /etc/apt/sources.list" >&2
  exit 1
fi

if [[ $mode == dry-run ]]; then
  echo "install_deps: dry run: all ${#missing[@]} missing packages can be installed"
  exit 0
fi
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install_deps: done"
