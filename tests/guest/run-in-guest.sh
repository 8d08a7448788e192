#!/usr/bin/env bash
# Runs one command inside a QEMU guest with Debian's kernel, for the code that needs a Linux
# CAN stack (AF_CAN, CAN_RAW, vcan) that the host kernel may not have.
#
#   tests/guest/run-in-guest.sh [--timeout S] [--out DIR] [--] COMMAND [ARGS...]
#   tests/guest/run-in-guest.sh --check    # only whether the guest can start here (0 or 77)
#
# The guest: Debian's linux-image-amd64 (/boot/vmlinuz-*, the newest one with its CAN modules)
# and an initramfs of busybox-static plus the kernel's virtio, 9p, can, can-raw and vcan
# modules, built from the installed packages into a cache dir ($PKM_GUEST_CACHE, default
# ${XDG_CACHE_HOME:-~/.cache}/pkm-guest; rebuilt when the kernel, busybox or this script
# change). Its init mounts this machine's / read-only over 9p, tmpfs on /run, /tmp and
# /dev/shm, DIR (--out, default a fresh temporary dir) read-write at the same path, brings up
# lo and vcan0, chroots into / and runs COMMAND in the current directory with
# PKM_GUEST=1 and PKM_GUEST_OUT=DIR, then powers off. KVM when /dev/kvm is usable, TCG else.
#
# Prints the command's output (stdout and stderr, in DIR/guest-output.log) and exits with its
# exit code; 124 when it did not finish within S seconds (default 300; the guest is killed);
# 125 when the guest booted but did not run the command (its console: DIR/guest-console.log);
# 77 when the guest cannot be started here (no qemu, no kernel or modules, no busybox), with
# the reason on stderr: the exit code ctest treats as a skip (SKIP_RETURN_CODE 77).
# Only loopback and vcan0 exist in the guest (no network device). no_timer_check: under TCG on
# a loaded host the kernel's IO-APIC timer check fails and it panics at boot. Two vCPUs (with
# one, cangen's flood starves the emulator): vcan then delivers each sender's frames from its
# own CPU's backlog, so a socket's read order may put a drive's TPDO before the SYNC it answers;
# the kernel's timestamps (candump -L) keep the bus order.
set -euo pipefail

timeout_s=300
out=""
check=0
while [ $# -gt 0 ]; do
  case "$1" in
    --timeout) timeout_s=${2:?--timeout needs seconds}; shift 2 ;;
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --check) check=1; shift ;;
    --) shift; break ;;
    -*) echo "run-in-guest.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [ $# -eq 0 ] && [ "$check" -eq 0 ]; then
  echo "usage: run-in-guest.sh [--timeout S] [--out DIR] [--] COMMAND [ARGS...] | --check" >&2
  exit 2
fi
case "$timeout_s" in '' | *[!0-9]*) echo "run-in-guest.sh: --timeout: not a number: $timeout_s" >&2; exit 2 ;; esac

skip() {
  echo "run-in-guest.sh: guest cannot start: $*" >&2
  exit 77
}

# ---- what the guest needs -------------------------------------------------------------------
qemu=$(command -v qemu-system-x86_64 || true)
[ -n "$qemu" ] || skip "no qemu-system-x86_64 (Debian package qemu-system-x86)"
busybox=/bin/busybox
# (The list is read whole first: grep -q closing the pipe early would fail the pipeline under
# pipefail with SIGPIPE, and the guest would be skipped at random.)
applets=$([ -x "$busybox" ] && "$busybox" --list 2>/dev/null || true)
grep -qx insmod <<<"$applets" ||
  skip "no static busybox at $busybox (Debian package busybox-static)"
command -v cpio >/dev/null || skip "no cpio (Debian package cpio)"
command -v modprobe >/dev/null || skip "no modprobe (Debian package kmod)"
command -v xz >/dev/null || skip "no xz (Debian package xz-utils)"
kernel=${PKM_GUEST_KERNEL:-}
if [ -z "$kernel" ]; then
  for k in $(ls -1 /boot/vmlinuz-* 2>/dev/null | sort -rV); do
    v=${k#/boot/vmlinuz-}
    if [ -d "/lib/modules/$v/kernel/net/can" ]; then kernel=$k; break; fi
  done
fi
[ -n "$kernel" ] && [ -r "$kernel" ] ||
  skip "no readable /boot/vmlinuz-* with CAN modules in /lib/modules (Debian package linux-image-amd64)"
kver=${kernel#/boot/vmlinuz-}

# Modules in load order (dependencies first), as modprobe resolves them for this kernel.
modules=()
for m in virtio_pci 9pnet_virtio 9p can_raw vcan; do
  deps=$(modprobe -S "$kver" --show-depends "$m" 2>/dev/null) || skip "kernel $kver has no module $m"
  while read -r verb path _; do
    [ "$verb" = insmod ] || continue
    case " ${modules[*]-} " in *" $path "*) ;; *) modules+=("$path") ;; esac
  done <<<"$deps"
done

if [ "$check" -eq 1 ]; then
  echo "run-in-guest.sh: guest can start: $qemu, kernel $kernel, ${#modules[@]} modules"
  exit 0
fi

# ---- the initramfs (cached) -----------------------------------------------------------------
cache=${PKM_GUEST_CACHE:-${XDG_CACHE_HOME:-${HOME:-/root}/.cache}/pkm-guest}
mkdir -p "$cache"
key=$( (cat "$0"; echo "$kver"; ls -l --time-style=+%s "$busybox" "${modules[@]}") | sha256sum | cut -c1-16)
initrd="$cache/initramfs-$kver-$key.cpio.gz"

write_init() {
  cat >"$1" <<'INIT'
#!/bin/busybox sh
# pkm guest init (tests/guest/run-in-guest.sh): modules, mounts, lo + vcan0, one command.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in $(cat /modules.order); do insmod "/modules/$m" || echo "pkm-guest: insmod $m failed"; done
out=$(sed -n 's/.*pkm\.out=\([^ ]*\).*/\1/p' /proc/cmdline)
h=/host
mkdir -p $h
mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose host $h || echo "pkm-guest: 9p / failed"
mount -t proc proc $h/proc
mount -t sysfs sys $h/sys
mount -t devtmpfs dev $h/dev
mkdir -p $h/dev/shm $h/dev/pts
mount -t tmpfs -o mode=1777 shm $h/dev/shm
mount -t devpts devpts $h/dev/pts
mount -t tmpfs -o mode=755 run $h/run
# The guest's /tmp is a tmpfs; what the command needs of the host's /tmp (a checkout or build
# under /tmp: pkm.tmpkeep, the top-level names) is bound back into it, read-only as all else.
keep=$(sed -n 's/.*pkm\.tmpkeep=\([^ ]*\).*/\1/p' /proc/cmdline | tr ',' ' ')
mkdir -p $h/run/.hosttmp
mount -o bind $h/tmp $h/run/.hosttmp
mount -t tmpfs -o mode=1777 tmp $h/tmp
for k in $keep; do
  [ -d $h/run/.hosttmp/$k ] || continue
  mkdir -p $h/tmp/$k
  mount -o bind $h/run/.hosttmp/$k $h/tmp/$k || echo "pkm-guest: bind /tmp/$k failed"
done
mkdir -p $h$out  # under the guest's tmpfs /tmp or /run it does not exist yet
mount -t 9p -o trans=virtio,version=9p2000.L,rw out $h$out || echo "pkm-guest: 9p $out failed"
echo "$(cut -d' ' -f1 /proc/uptime)" > $h$out/guest-booted
P=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
chroot $h /usr/bin/env -i PATH=$P /sbin/ip link set lo up
chroot $h /usr/bin/env -i PATH=$P /sbin/ip link add dev vcan0 type vcan
chroot $h /usr/bin/env -i PATH=$P /sbin/ip link set vcan0 up
chroot $h /usr/bin/env -i PATH=$P HOME=/root LANG=C.UTF-8 PKM_GUEST=1 PKM_GUEST_OUT=$out \
  /bin/sh $out/guest-command.sh > $h$out/guest-output.log 2>&1
echo $? > $h$out/guest-rc.tmp
mv $h$out/guest-rc.tmp $h$out/guest-rc
sync
umount $h$out
poweroff -f
INIT
}

if [ ! -s "$initrd" ]; then
  (
    flock 9
    [ -s "$initrd" ] && exit 0
    t0=$(date +%s%N)
    root=$(mktemp -d "$cache/root.XXXXXX")
    trap 'rm -rf "$root"' EXIT
    mkdir -p "$root"/{bin,proc,sys,dev,host,modules}
    cp "$busybox" "$root/bin/busybox"
    : >"$root/modules.order"
    for p in "${modules[@]}"; do
      cp "$p" "$root/modules/"
      basename "$p" >>"$root/modules.order"
    done
    write_init "$root/init"
    chmod 755 "$root/init"
    (cd "$root" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1 >"$initrd.tmp")
    mv "$initrd.tmp" "$initrd"
    for f in "$cache"/initramfs-* "$cache"/vmlinux-*; do  # older builds
      case "$f" in *"-$key"*) ;; *) rm -f "$f" ;; esac
    done
    echo "run-in-guest.sh: built $initrd ($(du -k "$initrd" | cut -f1) KiB, ${#modules[@]} modules)" \
      "in $((($(date +%s%N) - t0) / 1000000)) ms" >&2
  ) 9>"$cache/.lock"
fi

# Debian's vmlinuz is an XZ-compressed bzImage: decompressing it under TCG takes ~12 s of each
# boot. The ELF inside it has a PVH entry point (CONFIG_PVH), which qemu boots directly: it is
# extracted once into the cache (falls back to the bzImage if that fails).
boot_kernel="$cache/vmlinux-$kver-$key"
if [ ! -s "$boot_kernel" ]; then
  (
    flock 9
    [ -s "$boot_kernel" ] && exit 0
    for off in $(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$kernel" | cut -d: -f1); do
      tail -c +$((off + 1)) "$kernel" | xz -dcq >"$boot_kernel.tmp" 2>/dev/null || true
      if [ "$(head -c 4 "$boot_kernel.tmp" | od -An -tx1 | tr -d ' ')" = 7f454c46 ]; then
        mv "$boot_kernel.tmp" "$boot_kernel"
        exit 0
      fi
    done
    rm -f "$boot_kernel.tmp"
  ) 9>"$cache/.lock"
fi
[ -s "$boot_kernel" ] || boot_kernel=$kernel

# ---- the command ------------------------------------------------------------------------------
if [ -z "$out" ]; then
  out=$(mktemp -d /tmp/pkm-guest.XXXXXX)
fi
mkdir -p "$out"
out=$(cd "$out" && pwd -P)
case "$out" in *[!A-Za-z0-9._/+-]*) echo "run-in-guest.sh: --out: unsupported characters in $out" >&2; exit 2 ;; esac
rm -f "$out"/guest-rc "$out"/guest-booted "$out"/guest-output.log "$out"/guest-console.log
{
  printf 'cd %q || exit 125\n' "$PWD"
  printf 'exec'
  printf ' %q' "$@"
  printf '\n'
} >"$out/guest-command.sh"

# Top-level names of the host's /tmp that the command uses (its directory, its paths): the
# guest's init binds them into its own tmpfs /tmp.
tmpkeep=$(for p in "$PWD" "$@"; do
  case $p in /tmp/?*) q=${p#/tmp/}; printf '%s\n' "${q%%/*}" ;; esac
done | sort -u | tr '\n' ',' | sed 's/,$//')
case "$tmpkeep" in *[!A-Za-z0-9._,+-]*) echo "run-in-guest.sh: unsupported characters in /tmp path names: $tmpkeep" >&2; exit 2 ;; esac

accel=tcg
if [ -w /dev/kvm ]; then accel=kvm; fi
t0=$(date +%s%N)
"$qemu" -nodefaults -no-user-config -machine pc,accel=$accel -cpu max -smp 2 -m 1024 \
  -display none -no-reboot \
  -kernel "$boot_kernel" -initrd "$initrd" \
  -append "console=ttyS0 quiet panic=-1 no_timer_check rdinit=/init pkm.out=$out pkm.tmpkeep=$tmpkeep" \
  -serial "file:$out/guest-console.log" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
  -virtfs "local,path=$out,mount_tag=out,security_model=none,multidevs=remap" \
  >"$out/guest-qemu.log" 2>&1 &
qpid=$!
deadline=$(($(date +%s) + timeout_s))
while kill -0 "$qpid" 2>/dev/null; do
  if [ "$(date +%s)" -ge "$deadline" ]; then
    kill "$qpid" 2>/dev/null || true
    wait "$qpid" 2>/dev/null || true
    cat "$out/guest-output.log" 2>/dev/null || true
    echo "run-in-guest.sh: timed out after ${timeout_s} s (console: $out/guest-console.log)" >&2
    exit 124
  fi
  sleep 0.2  # polling qemu's exit with a deadline
done
qrc=0
wait "$qpid" || qrc=$?
elapsed_ms=$((($(date +%s%N) - t0) / 1000000))

if [ ! -e "$out/guest-booted" ]; then
  if [ "$qrc" -ne 0 ]; then
    skip "qemu exited with $qrc before the guest booted: $(tr '\n' ' ' <"$out/guest-qemu.log")"
  fi
  echo "run-in-guest.sh: the guest did not reach its init; console:" >&2
  tail -n 40 "$out/guest-console.log" >&2 || true
  exit 125
fi
cat "$out/guest-output.log" 2>/dev/null || true
if [ ! -s "$out/guest-rc" ]; then
  echo "run-in-guest.sh: the guest booted but the command did not finish; console:" >&2
  tail -n 40 "$out/guest-console.log" >&2 || true
  exit 125
fi
rc=$(cat "$out/guest-rc")
echo "run-in-guest.sh: exit $rc after ${elapsed_ms} ms (boot $(cat "$out/guest-booted") s of guest uptime, $accel)" >&2
exit "$rc"
