#!/usr/bin/env bash
# pkm record / replay / plot against a real lock-step demo stack, judged by readers nobody in
# pkm wrote (tests/mcap/check_recording.cjs: @mcap/core, @foxglove/omgidl-serialization):
#  1. pkm record and two pkm echo run over a lock-step demo: the file is valid MCAP (CRCs,
#     index, statistics), every sample decodes with its stored omgidl schema, and ee_state and
#     drive_command equal what pkm echo received, sample for sample, over the cycles both saw;
#     a second recorder under a file-size limit (ulimit -f: write() fails with EFBIG, as on a
#     full disk with ENOSPC) fails with one clear line and leaves a valid MCAP file; pkm plot
#     draws its four PNGs.
#  1d. the same under ROS 2 names (--ros2-names): ros2msg schemas, every sample decoded by
#     @foxglove/rosmsg2-serialization from them, ee_state and drive_command equal pkm echo's.
#  2. pkm replay of the recording's ee_state (at half speed) is received by pkm echo, every
#     sample equal, in about the recorded time over the rate.
#  3. Bad input: replay of a truncated, a corrupt, a foreign (valid MCAP by @mcap/core, not
#     pkm's) and a non-MCAP file: one line naming the file, exit 1, nothing published;
#     record into an unwritable path: one line, exit 1.
# Usage: test_record_replay.sh PKM_EXE BUILD_DIR
set -euo pipefail
pkm=$1
build=$2
src=$(cd "$(dirname "$0")" && pwd)

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# The pinned foreign readers (tests/mcap/node/package-lock.json), installed from the npm
# registry into the build tree once per lock file.
command -v node >/dev/null && command -v npm >/dev/null ||
  fail "node and npm are needed (deploy/scripts/setup.sh installs Debian's nodejs and npm)"
mods=$build/tests/mcap/node
mkdir -p "$mods"
if ! cmp -s "$src/node/package-lock.json" "$mods/package-lock.json" || [[ ! -d $mods/node_modules ]]; then
  cp "$src/node/package.json" "$src/node/package-lock.json" "$mods/"
  (cd "$mods" && npm ci --no-audit --no-fund --loglevel=error) || fail "npm ci of tests/mcap/node failed"
fi
export PKM_NODE_MODULES=$mods/node_modules
check() { node "$src/check_recording.cjs" "$@"; }

# A DDS domain no other test uses meanwhile (the lock files of tests/stack_cli's testDomain()).
domain=
for d in $(seq 200 231); do
  exec {lockfd}>"/tmp/pkm-stack-cli-domain-$d.lock"
  if flock -n "$lockfd"; then
    domain=$d
    break
  fi
  exec {lockfd}>&-
done
[[ -n $domain ]] || fail "no free DDS domain in 200..231"
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
dds=(--domain "$domain")

# Polls a condition (a command) every 0.1 s until it holds or $1 seconds have passed.
wait_for() {
  local deadline=$((SECONDS + $1))
  shift
  until "$@"; do
    ((SECONDS < deadline)) || return 1
    sleep 0.1
  done
}
has_line() { grep -q -- "$2" "$1" 2>/dev/null; }
gone() { ! kill -0 "$1" 2>/dev/null; }
lines() { if [[ -f $1 ]]; then wc -l <"$1"; else echo 0; fi; }
# Exit status of a background child once it is gone (wait_for gone first).
status_of() {
  local rc=0
  wait "$1" || rc=$?
  echo "$rc"
}

echo "== 1. record and echo a lock-step demo (domain $domain)"
"$pkm" record --out "$tmp/run.mcap" --lockstep "${dds[@]}" >"$tmp/rec.out" 2>"$tmp/rec.err" &
rec=$!
pids+=("$rec")
(
  ulimit -f 400 # 400 KiB: the recording is larger
  exec "$pkm" record --out "$tmp/full.mcap" "${dds[@]}" >"$tmp/full.out" 2>"$tmp/full.err"
) &
full=$!
pids+=("$full")
"$pkm" echo ee_state --json "${dds[@]}" >"$tmp/ee.jsonl" 2>"$tmp/ee.err" &
echo_ee=$!
"$pkm" echo drive_command --json "${dds[@]}" >"$tmp/cmd.jsonl" 2>"$tmp/cmd.err" &
echo_cmd=$!
pids+=("$echo_ee" "$echo_cmd")
wait_for 20 has_line "$tmp/rec.err" "pkm record: recording" || fail "pkm record did not start: $(cat "$tmp/rec.err")"
wait_for 20 has_line "$tmp/full.err" "pkm record: recording" || fail "the limited pkm record did not start: $(cat "$tmp/full.err")"
timeout 180 "$pkm" launch sim --lockstep "${dds[@]}" --demo --demo-duration 2 --out "$tmp/demo" \
  >"$tmp/launch.out" 2>&1 || fail "pkm launch sim --lockstep --demo failed: $(tail -5 "$tmp/launch.out")"
wait_for 20 gone "$full" || fail "the recorder under a 400 KiB file-size limit did not stop"
full_rc=$(status_of "$full")
kill -INT "$echo_ee" "$echo_cmd"
wait_for 20 gone "$echo_ee" && wait_for 20 gone "$echo_cmd" || fail "pkm echo did not stop on SIGINT"
kill -INT "$rec"
wait_for 30 gone "$rec" || fail "pkm record did not stop on SIGINT"
[[ $(status_of "$rec") == 0 ]] || fail "pkm record exited non-zero: $(cat "$tmp/rec.err")"
grep -q "samples (" "$tmp/rec.err" || fail "no progress line from pkm record"
cat "$tmp/rec.out"
check verify "$tmp/run.mcap" || fail "@mcap/core rejects the recording"
check compare "$tmp/run.mcap" pkm/ee_state "$tmp/ee.jsonl" || fail "recording and pkm echo differ (ee_state)"
check compare "$tmp/run.mcap" pkm/drive_command "$tmp/cmd.jsonl" || fail "recording and pkm echo differ (drive_command)"

echo "== 1b. the recorder whose writes failed (EFBIG under ulimit -f)"
[[ $full_rc == 1 ]] || fail "the limited recorder exited $full_rc, not 1: $(cat "$tmp/full.err")"
err_line=$(grep -v "^pkm record: [0-9]* s,\|^pkm record: recording" "$tmp/full.err" || true)
echo "$err_line"
[[ $(printf '%s\n' "$err_line" | wc -l) == 1 && $err_line == *full.mcap*"File too large"* ]] ||
  fail "the write failure is not one clear line naming the file: $err_line"
check verify "$tmp/full.mcap" || fail "the file of the failed recording is not valid MCAP"
n_full=$(check count "$tmp/full.mcap")
((n_full > 0)) || fail "the failed recording kept no samples"
echo "the failed recording kept $n_full samples"
(($(stat -c %s "$tmp/full.mcap") <= 409600)) || fail "the failed recording is larger than the limit"

echo "== 1c. pkm plot"
"$pkm" plot "$tmp/run.mcap" --out "$tmp/plots"
for f in tracking_error sigma_min torques loop_latency; do
  [[ $(head -c 8 "$tmp/plots/$f.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] ||
    fail "$f.png is not a PNG"
done

# Rate 0.5: half the recorded pace (about 500 samples/s, best-effort), so that a loaded machine
# does not make pkm echo miss some, and the rate is seen to scale the timing.
echo "== 1d. ROS 2 names: ros2msg schemas, decoded as ROS 2 messages"
# pkm record --ros2-names over a lock-step demo under ROS 2 names: every channel has the
# ros2msg schema of its message (pkm/msg/...), every sample decodes with @foxglove/rosmsg2-
# serialization from that schema alone, and ee_state / drive_command equal pkm echo's.
ros2=(--ros2-names "${dds[@]}")
"$pkm" record --out "$tmp/ros2.mcap" --lockstep "${ros2[@]}" >"$tmp/r2rec.out" 2>"$tmp/r2rec.err" &
rec2=$!
"$pkm" echo ee_state --json "${ros2[@]}" >"$tmp/r2ee.jsonl" 2>"$tmp/r2ee.err" &
echo_ee2=$!
"$pkm" echo drive_command --json "${ros2[@]}" >"$tmp/r2cmd.jsonl" 2>"$tmp/r2cmd.err" &
echo_cmd2=$!
pids+=("$rec2" "$echo_ee2" "$echo_cmd2")
wait_for 20 has_line "$tmp/r2rec.err" "pkm record: recording" || fail "pkm record --ros2-names did not start: $(cat "$tmp/r2rec.err")"
timeout 180 "$pkm" launch sim --lockstep "${ros2[@]}" --demo --demo-duration 2 --out "$tmp/r2demo" \
  >"$tmp/r2launch.out" 2>&1 || fail "pkm launch sim --lockstep --ros2-names --demo failed: $(tail -5 "$tmp/r2launch.out")"
kill -INT "$echo_ee2" "$echo_cmd2"
wait_for 20 gone "$echo_ee2" && wait_for 20 gone "$echo_cmd2" || fail "pkm echo --ros2-names did not stop on SIGINT"
kill -INT "$rec2"
wait_for 30 gone "$rec2" || fail "pkm record --ros2-names did not stop on SIGINT"
[[ $(status_of "$rec2") == 0 ]] || fail "pkm record --ros2-names exited non-zero: $(cat "$tmp/r2rec.err")"
check verify "$tmp/ros2.mcap" || fail "the ROS 2 recording is not valid MCAP or does not decode"
check schemas "$tmp/ros2.mcap" >"$tmp/r2schemas.txt"
cat "$tmp/r2schemas.txt"
[[ $(wc -l <"$tmp/r2schemas.txt") == 9 ]] && ! grep -v -q "^/pkm/[a-z_]* ros2msg pkm/msg/[A-Za-z]*$" "$tmp/r2schemas.txt" ||
  fail "not every channel of the ROS 2 recording is /pkm/... with a ros2msg schema pkm/msg/..."
check compare "$tmp/ros2.mcap" pkm/ee_state "$tmp/r2ee.jsonl" || fail "ROS 2 recording and pkm echo differ (ee_state)"
check compare "$tmp/ros2.mcap" pkm/drive_command "$tmp/r2cmd.jsonl" || fail "ROS 2 recording and pkm echo differ (drive_command)"
"$pkm" plot "$tmp/ros2.mcap" --out "$tmp/r2plots" >/dev/null || fail "pkm plot does not read the ROS 2 recording"

echo "== 2. replay ee_state at rate 0.5 into pkm echo"
"$pkm" echo ee_state --json "${dds[@]}" >"$tmp/replayed.jsonl" 2>"$tmp/replayed.err" &
echo_rp=$!
pids+=("$echo_rp")
n_ee=$(check count "$tmp/run.mcap" pkm/ee_state)
span=$(check span "$tmp/run.mcap" pkm/ee_state)
"$pkm" replay "$tmp/run.mcap" --topics ee_state --rate 0.5 --wait-readers 20 "${dds[@]}" \
  >"$tmp/replay.out" 2>"$tmp/replay.err" || fail "pkm replay failed: $(cat "$tmp/replay.err")"
cat "$tmp/replay.out"
wait_for 20 test "$(lines "$tmp/replayed.jsonl")" -ge "$n_ee" || true
kill -INT "$echo_rp"
wait_for 20 gone "$echo_rp" || fail "pkm echo did not stop"
check equal "$tmp/run.mcap" pkm/ee_state "$tmp/replayed.jsonl" || fail "replayed ee_state differs from the recording"
took=$(sed -n 's/.* published in \([0-9.]*\) s.*/\1/p' "$tmp/replay.out")
awk -v t="$took" -v s="$span" 'BEGIN { exit !(t >= 0.8 * s / 0.5 && t <= s / 0.5 + 3) }' ||
  fail "replay took $took s for a recorded span of $span s at rate 0.5"
echo "replay took $took s for $span s recorded at rate 0.5"

echo "== 3. bad input"
"$pkm" echo ee_state --json "${dds[@]}" >"$tmp/bad.jsonl" 2>/dev/null &
echo_bad=$!
pids+=("$echo_bad")
size=$(stat -c %s "$tmp/run.mcap")
head -c $((size / 2)) "$tmp/run.mcap" >"$tmp/truncated.mcap"
cp "$tmp/run.mcap" "$tmp/corrupt.mcap"
printf '\x5a' | dd of="$tmp/corrupt.mcap" bs=1 seek=$((size / 3)) conv=notrunc status=none
check foreign "$tmp/foreign.mcap"
cp "$tmp/plots/torques.png" "$tmp/picture.mcap"
expect_bad() { # FILE REASON: one line naming the file, with REASON, exit 1
  local rc=0
  "$pkm" replay "$1" "${dds[@]}" >"$tmp/bad.out" 2>"$tmp/bad.err" || rc=$?
  cat "$tmp/bad.err"
  [[ $rc == 1 ]] || fail "pkm replay $1 exited $rc, not 1"
  [[ $(wc -l <"$tmp/bad.err") == 1 && $(cat "$tmp/bad.err") == *"$1"*"$2"* ]] ||
    fail "pkm replay $1: not one line naming the file and '$2'"
  [[ ! -s $tmp/bad.out ]] || fail "pkm replay $1 printed on stdout: $(cat "$tmp/bad.out")"
}
expect_bad "$tmp/truncated.mcap" truncated
expect_bad "$tmp/corrupt.mcap" "CRC mismatch"
expect_bad "$tmp/foreign.mcap" "not a pkm topic"
expect_bad "$tmp/picture.mcap" "not an MCAP file"
rc=0
"$pkm" record --out "$tmp/run.mcap/x.mcap" "${dds[@]}" >/dev/null 2>"$tmp/bad.err" || rc=$?
cat "$tmp/bad.err"
[[ $rc == 1 && $(wc -l <"$tmp/bad.err") == 1 && $(cat "$tmp/bad.err") == *run.mcap/x.mcap*"Not a directory"* ]] ||
  fail "pkm record into an unwritable path: exit $rc, $(cat "$tmp/bad.err")"
kill -INT "$echo_bad"
wait_for 20 gone "$echo_bad" || fail "pkm echo did not stop"
[[ ! -s $tmp/bad.jsonl ]] || fail "a bad replay published samples: $(head -2 "$tmp/bad.jsonl")"
echo "PASS"
