#!/bin/sh
# The main job (deploy/scripts/run-main.sh) builds the ninja target pkm_main_job: it must
# build pkm and the services the demo launches, and nothing of the tests or benchmarks.
# Usage: main_job_target.sh NINJA BUILD_DIR
set -eu
ninja=$1
dir=$2
inputs=$("$ninja" -C "$dir" -t inputs pkm_main_job)
bad=$(printf '%s\n' "$inputs" | grep -E '(^|/)(tests|bench)/|gtest|gmock|benchmark' || true)
if [ -n "$bad" ]; then
  echo "pkm_main_job builds files of the tests or benchmarks:"
  printf '%s\n' "$bad" | head -20
  exit 1
fi
direct=$("$ninja" -C "$dir" -t query services/pkm_main_job)
for exe in services/pkm/pkm services/sim-gateway/pkm-sim-gateway services/estimator/pkm-estimator \
  services/controller/pkm-controller services/supervisor/pkm-supervisor \
  services/drive-gateway/pkm-drive-gateway services/drive-emulator/pkm-drive-emulator; do
  if ! printf '%s\n' "$direct" | grep -qx "    $exe"; then
    echo "pkm_main_job does not build $exe"
    exit 1
  fi
done
echo "pkm_main_job: pkm and the six services, $(printf '%s\n' "$inputs" | wc -l) inputs, no test or bench file"
