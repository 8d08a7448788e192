#!/usr/bin/env bash
# Installs the Debian 12 packages pkm needs. Idempotent and non-interactive; run as root on a
# fresh Debian 12 machine (a debootstrap --variant=minbase system is the reference: the compose
# test builds its image from one).
#   setup.sh             everything: run, build, test and develop (what CI and the README use)
#   setup.sh --runtime   only what the installed services and the pkm command line need to run
#                        (the runtime image of deploy/Dockerfile: no compilers, no -dev packages)
#   setup.sh --build     what building the services needs (the image's build stage: no tests)
# Keep one purpose a line, with a comment where the reason is not obvious.
set -euo pipefail

# What the binaries link against and call at run time.
runtime_packages=(
  libfastrtps2.9 libfastcdr1 libyaml-cpp0.7 libspdlog1.10 libfmt9 libcairo2
  libssl3 openssl           # DDS Security: the file checks (libcrypto), make-pki.sh
  fastdds-tools             # fast-discovery-server (pkm-discovery-server), fastdds shm clean
  iproute2                  # ip link for can0 (pkm-gateway.service)
  libmujoco2.2.2            # the MuJoCo plant (--plant mujoco) of libs/sim
)

# What building the services, the libraries and the pkm command line needs.
build_packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev libcairo2-dev
  libfastrtps-dev libfastcdr-dev fastddsgen
  libssl-dev                # libs/dds checks the DDS Security files with OpenSSL's C API
  libmujoco-dev             # libs/sim's MuJoCo plant (C API, MuJoCo 2.2.2)
  libcli11-dev              # the services' argument parser (CLI11, header-only)
)

# The tests, benchmarks and developer tools on top of the two lists above.
packages=(
  git ca-certificates
  clang clang-format clang-tidy
  libclang-rt-14-dev        # libFuzzer's runtime for tests/fuzz (libclang_rt.fuzzer-x86_64.a)
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  systemd                   # systemd-analyze verify of the installed units (test_deploy)
  docker.io debootstrap     # the compose test: dockerd started by hand, a minbase base image
  docker-compose can-utils iproute2
  cyclonedds-dev cyclonedds-tools
  # the ROS 2 names test (tests/interop): rosidl translate --to idl of idl/ros2/pkm's .msg
  # files, catkin_pkg for its package.xml (Debian 12 has no ROS 2 runtime, only these tools)
  rosidl-tools python3-rosidl python3-catkin-pkg python3-empy
  # the CAN tests' QEMU guest (tests/guest/run-in-guest.sh): Debian's kernel, not booted here
  qemu-system-x86 linux-image-amd64 busybox-static cpio kmod xz-utils
  iptables                  # the multi-host tests' network faults (tests/multihost)
)

case "${1:-}" in
  "") wanted=("${runtime_packages[@]}" "${build_packages[@]}" "${packages[@]}") ;;
  --runtime) wanted=("${runtime_packages[@]}") ;;
  --build) wanted=("${runtime_packages[@]}" "${build_packages[@]}") ;;
  *) echo "usage: setup.sh [--runtime | --build]" >&2; exit 2 ;;
esac

# tests/mcap judges pkm record's files with npm packages (@mcap/core, ...) run by node: Debian's
# nodejs and npm, only where no npm is installed (a node from elsewhere, e.g. NodeSource's,
# already brings its npm, and Debian's npm would conflict with it).
if [ -z "${1:-}" ] && ! command -v npm >/dev/null 2>&1; then
  wanted+=(nodejs npm)
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "setup.sh: must run as root (it installs Debian packages)" >&2
  exit 1
fi

missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup.sh: all ${#wanted[@]} packages already installed"
  exit 0
fi

echo "setup.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup.sh: done"
