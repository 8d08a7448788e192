#!/usr/bin/env bash
# A Debian 12 base image with nothing preinstalled, made offline from Debian's archive:
#   deploy/scripts/base-image.sh [TAG]       (default pkm/debian:12-minbase; needs root)
# debootstrap --variant=minbase bookworm from the Debian mirror apt uses on this machine (read
# from /etc/apt/sources.list*), with the same Debian apt sources (bookworm, -updates, -security)
# as the host, then `docker import`. Nothing is done if the engine already has TAG. The image is
# what deploy/Dockerfile starts from in the compose test: PKM_BASE_IMAGE=TAG.
set -euo pipefail
tag=${1:-pkm/debian:12-minbase}

if docker image inspect "$tag" >/dev/null 2>&1; then
  echo "base-image.sh: $tag is there"
  exit 0
fi
command -v debootstrap >/dev/null || { echo "base-image.sh: debootstrap is not installed" >&2; exit 1; }

# The Debian mirror of the host's apt sources: deb822 (URIs: + Suites:) or one-line format.
sources=$(ls /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
mirror=$(awk '
  /^URIs:/ { uri = $2 } /^Suites:/ { for (i = 2; i <= NF; i++) if ($i == "bookworm" && uri != "") { print uri; exit } }
  /^deb[ \t]/ { for (i = 2; i <= NF; i++) if ($i !~ /^\[/) { if ($(i + 1) == "bookworm") { print $i; exit } break } }
' $sources /dev/null)
if [ -z "$mirror" ]; then
  echo "base-image.sh: no Debian bookworm mirror in /etc/apt/sources.list*" >&2
  exit 1
fi
security=$(awk '/^URIs:/ { uri = $2 } /^Suites:/ && /bookworm-security/ { print uri; exit }
  /^deb[ \t]/ && / bookworm-security/ { for (i = 2; i <= NF; i++) if ($i !~ /^\[/) { print $i; exit } }' \
  $sources /dev/null)

root=$(mktemp -d "${TMPDIR:-/tmp}/pkm-minbase-XXXXXX")
trap 'rm -rf "$root"' EXIT
echo "base-image.sh: debootstrap --variant=minbase bookworm from $mirror"
start=$SECONDS
debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1 || {
  echo "base-image.sh: debootstrap failed: $(tail -n 3 "$root.log" | tr '\n' ' ')" >&2
  rm -f "$root.log"
  exit 1
}
rm -f "$root.log"
{
  echo "deb $mirror bookworm main"
  echo "deb $mirror bookworm-updates main"
  [ -n "$security" ] && echo "deb $security bookworm-security main"
} >"$root/etc/apt/sources.list"
rm -f "$root"/var/cache/apt/archives/*.deb
rm -rf "$root"/var/lib/apt/lists/*
tar -C "$root" --numeric-owner -c . | docker import --change 'CMD ["bash"]' - "$tag" >/dev/null
echo "base-image.sh: $tag imported ($((SECONDS - start)) s)"
