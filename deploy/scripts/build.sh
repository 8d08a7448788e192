#!/usr/bin/env bash
# Configures and builds pkm. Usage: build.sh [BUILD_DIR] [--target NAME]... [extra cmake args...]
# Without --target it builds everything (services, pkm, tests, benchmarks); with it, only those
# ninja targets (run-main.sh: --target pkm_main_job, the services and pkm).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
dir=${1:-$top/build}
shift || true
targets=()
while [[ $# -gt 0 && $1 == --target ]]; do
  if [[ $# -lt 2 ]]; then
    echo "build.sh: --target needs a ninja target name" >&2
    exit 2
  fi
  targets+=("$2")
  shift 2
done
cmake -S "$top" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPKM_WERROR=ON "$@" >/dev/null
ninja -C "$dir" "${targets[@]}"
