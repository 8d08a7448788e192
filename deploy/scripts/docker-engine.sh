#!/usr/bin/env bash
# A Docker engine of pkm's own, for the compose test and by hand, where no engine runs:
#   eval "$(deploy/scripts/docker-engine.sh start)"   # prints DOCKER_HOST=...; exit 3 = cannot
#   deploy/scripts/docker-engine.sh stop
# Debian's docker.io (dockerd 20.10), started by hand as root with no bridge and no iptables
# rules (containers and builds use the host's network: nothing but the host's own addresses),
# the overlay2 storage driver (vfs copies every layer whole), and its own data root, exec root,
# pidfile and socket, so that it never meets a system engine. PKM_DOCKER_ROOT moves it all
# (default /var/lib/pkm-docker; images are kept there between runs, as a cache).
set -euo pipefail

root=${PKM_DOCKER_ROOT:-/var/lib/pkm-docker}
run=/run/pkm-docker
sock=$run/docker.sock
pidfile=$run/dockerd.pid
log=$root/dockerd.log

usage() {
  echo "usage: docker-engine.sh start|stop|status" >&2
  exit 2
}

alive() {
  [ -f "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null
}

# The engine answers on its socket (docker CLI and daemon of the same package).
answers() {
  DOCKER_HOST=unix://$sock timeout 10 docker version --format '{{.Server.Version}}' >/dev/null 2>&1
}

start() {
  if alive && answers; then
    echo "DOCKER_HOST=unix://$sock; export DOCKER_HOST"
    return 0
  fi
  if [ "$(id -u)" -ne 0 ]; then
    echo "docker-engine.sh: cannot start dockerd: not root" >&2
    return 3
  fi
  if ! command -v dockerd >/dev/null; then
    echo "docker-engine.sh: cannot start dockerd: not installed (apt-get install docker.io)" >&2
    return 3
  fi
  if ! grep -qw overlay /proc/filesystems && ! modprobe overlay 2>/dev/null; then
    echo "docker-engine.sh: cannot start dockerd: the kernel has no overlay file system" >&2
    return 3
  fi
  mkdir -p "$root" "$run"
  # containerd comes with docker.io; dockerd starts its own when none is given.
  nohup dockerd --data-root "$root/data" --exec-root "$run/exec" --pidfile "$pidfile" \
    --host "unix://$sock" --bridge=none --iptables=false --ip6tables=false --ip-masq=false \
    --storage-driver=overlay2 --containerd-namespace pkm --containerd-plugins-namespace pkm-plugins \
    >"$log" 2>&1 </dev/null &
  local deadline=$((SECONDS + 60))
  until answers; do
    if ! kill -0 $! 2>/dev/null; then
      echo "docker-engine.sh: cannot start dockerd: it exited; $log says: $(tail -n 3 "$log" | tr '\n' ' ')" >&2
      return 3
    fi
    if [ $SECONDS -ge $deadline ]; then
      echo "docker-engine.sh: cannot start dockerd: no answer on $sock within 60 s (see $log)" >&2
      kill "$!" 2>/dev/null || true
      return 3
    fi
    sleep 0.5
  done
  echo "DOCKER_HOST=unix://$sock; export DOCKER_HOST"
}

stop() {
  alive || return 0
  local pid
  pid=$(cat "$pidfile")
  kill "$pid"
  local deadline=$((SECONDS + 30))
  while kill -0 "$pid" 2>/dev/null; do
    if [ $SECONDS -ge $deadline ]; then
      kill -9 "$pid" 2>/dev/null || true
      break
    fi
    sleep 0.2
  done
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) alive && answers && echo "running on unix://$sock" || { echo "not running"; exit 1; } ;;
  *) usage ;;
esac
