#!/usr/bin/env bash
# The compose demo for real (ctest deploy_compose_demo): builds the runtime image from the test
# build (deploy/Dockerfile.prebuilt on a debootstrap minbase Debian 12, deploy/scripts/
# base-image.sh), runs `docker-compose -f deploy/docker-compose.yml up --exit-code-from demo` and
# checks its exit 0 and the demo's report (the circle finished, RMS tracking error below 10 mm,
# the bound of `pkm launch sim --demo`); then the secured variant (deploy/docker-compose.security.yml
# with a fresh PKI) runs the same demo, every service under its own identity; then the bad input:
# a missing and a wrong mechanism file make every service exit 1 naming the file.
#   test-compose.sh BUILD_DIR
# Uses the engine at $DOCKER_HOST (or the default socket) if one answers, else starts one of its
# own (deploy/scripts/docker-engine.sh) and stops it at the end. Exit 77 (ctest: skipped) with
# the reason only where no engine can be had.
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:?usage: test-compose.sh BUILD_DIR}
build=$(cd "$build" && pwd)
compose="$top/deploy/docker-compose.yml"
base=pkm/debian:12-minbase
me=test-compose

fail() {
  echo "$me: FAILED: $*" >&2
  exit 1
}
t0=$SECONDS
lap() { echo "$me: $1 ($((SECONDS - t0)) s)"; t0=$SECONDS; }

command -v docker >/dev/null || { echo "$me: SKIPPED: no docker command (setup.sh installs docker.io)"; exit 77; }
command -v docker-compose >/dev/null || fail "no docker-compose (setup.sh installs it)"

# The engine: one that answers, else our own.
started=0
work=$(mktemp -d "${TMPDIR:-/tmp}/pkm-compose-XXXXXX")
project=pkm-ci-$$
cleanup() {
  docker-compose -f "$compose" -p "$project" down --remove-orphans >/dev/null 2>&1 || true
  rm -rf "$work"
  if [ "$started" = 1 ]; then "$top/deploy/scripts/docker-engine.sh" stop; fi
}
trap cleanup EXIT
if ! timeout 10 docker version --format '{{.Server.Version}}' >/dev/null 2>&1; then
  set +e
  env_line=$("$top/deploy/scripts/docker-engine.sh" start 2>"$work/engine.err")
  rc=$?
  set -e
  if [ $rc -eq 3 ]; then
    echo "$me: SKIPPED: no Docker engine can be started here: $(cat "$work/engine.err")"
    exit 77
  fi
  [ $rc -eq 0 ] || fail "docker-engine.sh start: $(cat "$work/engine.err")"
  eval "$env_line"
  started=1
fi
echo "$me: engine $(docker version --format '{{.Server.Version}}') at ${DOCKER_HOST:-the default socket}"

# A DDS domain of our own, locked as the stack tests lock theirs (tests/stack_cli).
domain=
for d in $(seq 200 231); do
  exec 9>"/tmp/pkm-stack-cli-domain-$d.lock"
  if flock -n 9; then domain=$d; break; fi
  exec 9>&-
done
[ -n "$domain" ] || fail "no free DDS domain in 200..231"

"$top/deploy/scripts/base-image.sh" "$base"
lap "base image $base"

# The runtime image from the test build: the installed tree, as on the rig.
mkdir -p "$work/ctx/deploy/scripts"
DESTDIR="$work/ctx/stage" cmake --install "$build" --prefix /usr/local --strip >"$work/install.log" ||
  fail "cmake --install: $(tail -n 3 "$work/install.log")"
cp "$top/deploy/scripts/setup.sh" "$work/ctx/deploy/scripts/"
cp "$top/deploy/Dockerfile.prebuilt" "$work/ctx/Dockerfile"
old=$(docker image inspect pkm:latest --format '{{.Id}}' 2>/dev/null || true)
docker build --network host --build-arg "BASE=$base" -t pkm:latest "$work/ctx" >"$work/build.log" 2>&1 ||
  fail "docker build: $(tail -n 5 "$work/build.log")"
new=$(docker image inspect pkm:latest --format '{{.Id}}')
if [ -n "$old" ] && [ "$old" != "$new" ]; then docker image rm "$old" >/dev/null 2>&1 || true; fi
lap "image pkm:latest built, $(docker image inspect pkm:latest --format '{{.Size}}' | awk '{printf "%.0f MB", $1 / 1e6}')"

export PKM_DDS_DOMAIN=$domain
unset PKM_RIG_CONFIG PKM_CONFIG_DIR PKM_DISCOVERY_SERVER PKM_DISCOVERY_SERVER_ID PKM_DEMO_DURATION
set +e
timeout 300 docker-compose -f "$compose" -p "$project" --ansi never up --no-build --exit-code-from demo \
  >"$work/up.log" 2>&1
rc=$?
set -e
lap "docker-compose up --exit-code-from demo: exit $rc"
docker-compose -f "$compose" -p "$project" down >/dev/null 2>&1 || true
grep -E '^demo_1 ' "$work/up.log" || true  # the demo's lines: its steps and the report
grep -E '^(gateway|estimator|controller|supervisor)_1 ' "$work/up.log" | tail -n 12 || true
[ $rc -eq 0 ] || fail "docker-compose up --exit-code-from demo exited $rc (log above)"
grep -q '"finished": true' "$work/up.log" || fail "the demo's report does not say the circle finished"
rms=$(sed -n 's/.*"rms_error": \([0-9.eE+-]*\).*/\1/p' "$work/up.log" | head -n 1)
samples=$(sed -n 's/.*"samples": \([0-9]*\).*/\1/p' "$work/up.log" | head -n 1)
span=$(sed -n 's/.*"duration_s": \([0-9.eE+-]*\).*/\1/p' "$work/up.log" | head -n 1)
[ -n "$rms" ] && [ -n "$samples" ] && [ -n "$span" ] ||
  fail "no tracking report (rms_error, samples, duration_s) in the demo's output"
# ControllerStatus comes at 100 Hz: the 3 s circle (PKM_DEMO_DURATION) gives about 300 samples.
awk -v r="$rms" -v n="$samples" -v t="$span" 'BEGIN { exit !(n >= 200 && t >= 2.5 && r < 0.01) }' ||
  fail "the demo's report: $samples samples over $span s, RMS tracking error $rms m (wanted >= 200 samples over >= 2.5 s, RMS < 0.01 m)"
echo "$me: demo circle ran: $samples samples over $span s, RMS tracking error $rms m"

# The secured variant (docker-compose.security.yml over docker-compose.yml): a fresh PKI made by
# make-pki.sh, mounted read-only; every service takes its role's identity, the demo 'operator'.
# The same demo must run, and every service must say it is secured.
"$top/deploy/security/make-pki.sh" "$work/pki" >"$work/pki.log" 2>&1 ||
  fail "make-pki.sh: $(tail -n 3 "$work/pki.log")"
secured=(-f "$compose" -f "$top/deploy/docker-compose.security.yml" -p "$project")
set +e
PKM_SECURITY_DIR="$work/pki" timeout 300 docker-compose "${secured[@]}" --ansi never up --no-build \
  --exit-code-from demo >"$work/up-secured.log" 2>&1
rc=$?
set -e
lap "secured: docker-compose up --exit-code-from demo: exit $rc"
PKM_SECURITY_DIR="$work/pki" docker-compose "${secured[@]}" down >/dev/null 2>&1 || true
grep -E '^demo_1 ' "$work/up-secured.log" | tail -n 5 || true
[ $rc -eq 0 ] || { tail -n 30 "$work/up-secured.log"; fail "secured: docker-compose up exited $rc"; }
for s in gateway estimator controller supervisor; do
  grep -qE "^${s}_1 .*DDS Security on: identity '${s}' from /etc/pkm/security" "$work/up-secured.log" ||
    fail "secured: $s does not say it runs with identity '$s' ($(grep -E "^${s}_1 " "$work/up-secured.log" | head -n 3))"
done
grep -q '"finished": true' "$work/up-secured.log" || fail "secured: the demo's report does not say the circle finished"
rms=$(sed -n 's/.*"rms_error": \([0-9.eE+-]*\).*/\1/p' "$work/up-secured.log" | head -n 1)
awk -v r="$rms" 'BEGIN { exit !(r != "" && r < 0.01) }' || {
  grep -E '^(gateway|estimator|controller|supervisor)_1 ' "$work/up-secured.log" | tail -n 30
  fail "secured: the demo's RMS tracking error '$rms' m (wanted < 0.01 m)"
}
echo "$me: secured demo circle ran: RMS tracking error $rms m, every service secured"

# Bad input: a missing mechanism file, then a file that is no mechanism description.
printf 'mechanism:\n  chains: not-a-list\n' >"$work/bad.yaml"
check_bad() {  # FILE_IN_CONTAINER SERVICE... (environment set by the caller)
  local want=$1
  shift
  for s in "$@"; do
    set +e
    out=$(timeout 180 docker-compose -f "$compose" -p "$project" --ansi never run --rm --no-deps -T "$s" 2>&1)
    local rc=$?
    set -e
    [ $rc -eq 1 ] || fail "$s with $want: exit $rc, wanted 1: $out"
    grep -qF "$want" <<<"$out" || fail "$s with $want: exit 1 without naming the file: $out"
    echo "$me: $s with $want: exit 1: $(grep -F "$want" <<<"$out" | head -n 1)"
  done
}
# (One container start takes seconds on a loaded machine: the gateway and the demo for the
# missing file, the estimator for the wrong one; every service reads the file the same way,
# through the common service main.)
PKM_RIG_CONFIG=missing.yaml check_bad /etc/pkm/config/missing.yaml gateway demo
PKM_CONFIG_DIR=$work PKM_RIG_CONFIG=bad.yaml check_bad /etc/pkm/config/bad.yaml estimator
lap "bad input"
echo "$me: passed"
