#!/usr/bin/env bash
# The main job: builds pkm and the services, launches the whole stack in simulation
# (pkm-sim-gateway, pkm-estimator, pkm-controller, pkm-supervisor over Fast DDS, real-time
# mode at 1 kHz), runs the demo circle, prints the tracking and latency report, writes the
# plot and the report to out/demo/, stops everything and exits 0 (non-zero if the demo failed).
# Run deploy/scripts/setup.sh first (the README's command does).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
# Only what the main job runs (the services and pkm), not the tests and benchmarks:
# deploy/scripts/test.sh builds everything.
"$top/deploy/scripts/build.sh" "$top/build" --target pkm_main_job
out=${1:-$top/out/demo}
fastdds shm clean >/dev/null 2>&1 || true  # leftovers of killed Fast DDS processes
exec "$top/build/services/pkm/pkm" launch sim --demo \
  --config "$top/deploy/config/hkust-rig.yaml" --out "$out"
