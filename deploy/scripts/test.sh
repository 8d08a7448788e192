#!/usr/bin/env bash
# Builds pkm and runs every test: the full suite on an optimised build, then the unit tests
# again under AddressSanitizer + UndefinedBehaviorSanitizer. Run deploy/scripts/setup.sh first.
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
jobs=$(nproc)

echo "== build (RelWithDebInfo, -Werror)"
"$top/deploy/scripts/build.sh" "$top/build"
echo "== tests"
# Shared-memory segments left by killed Fast DDS processes stall new participants.
fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir "$top/build" --output-on-failure -j "$jobs" -LE guest
echo "== CAN tests on a real Linux CAN stack, in a QEMU guest (tests/guest)"
"$top/tests/guest/run-in-guest.sh" --check || echo "(the guest tests below are skipped)"
ctest --test-dir "$top/build" --output-on-failure -L guest

echo "== build the unit tests (ASan + UBSan)"
cmake -S "$top" -B "$top/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPKM_WERROR=ON \
  -DPKM_SANITIZE=ON -DPKM_BUILD_BENCH=OFF >/dev/null
ninja -C "$top/build-asan" pkm_unit_tests
echo "== unit tests under ASan + UBSan"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$top/deploy/scripts/lsan.supp" \
  ctest --test-dir "$top/build-asan" --output-on-failure -j "$jobs" -L unit
echo "== docker-compose file"
docker-compose -f "$top/deploy/docker-compose.yml" config -q && echo "deploy/docker-compose.yml: valid"
PKM_SECURITY_DIR=/etc/pkm/security docker-compose -f "$top/deploy/docker-compose.yml" \
  -f "$top/deploy/docker-compose.security.yml" config -q
echo "deploy/docker-compose.yml + docker-compose.security.yml: valid"
