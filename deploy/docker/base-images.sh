#!/usr/bin/env bash
# Makes the base images deploy/Dockerfile names, debian:bookworm and debian:bookworm-slim, from
# Debian's mirror (debootstrap --variant=minbase, docker import), for engines that cannot pull from
# a registry. The Dockerfile stays the one a user with a registry builds.
#   deploy/docker/base-images.sh [slim | full]...   the images named (default both)
#   deploy/docker/base-images.sh --rootfs           only the cached rootfs tarballs: no engine
#                                                   needed, so it can run while one is installed
#   - An image that exists is kept (VVT_BASE_REBUILD=1 makes it again).
#   - The root file systems are cached as tarballs under $VVT_ROOTFS_CACHE (/var/cache/vvtlab), so
#     a second run on the same machine only imports them; a cache older than
#     $VVT_ROOTFS_MAX_AGE_DAYS (30) is made again (security updates).
#   - The rootfs gets the runtime's shared libraries (libsqlite3-0, libpq5, libssl3) and jq (the
#     provision script) with --include=, so that the Dockerfile's runtime stage needs no apt and no network
#     (with a registry's slim image it apt-gets them).
#   - Packages come from $suite main, i.e. the latest point release. VVT_BASE_UPGRADE=1 also
#     applies bookworm-updates and bookworm-security (apt-get upgrade in the rootfs): recommended
#     for a deployment, off by default because it costs about a minute more on a cold CI machine.
#   - bookworm-slim drops docs, man pages and locales and keeps dpkg from installing them, like the
#     official slim image.
# Needs root, debootstrap and (but for --rootfs) an engine (DOCKER_HOST; deploy/docker/engine.sh).
set -euo pipefail

cache=${VVT_ROOTFS_CACHE:-/var/cache/vvtlab}
mirror=${VVT_DEBIAN_MIRROR:-http://deb.debian.org/debian}
security=${VVT_DEBIAN_SECURITY_MIRROR:-http://deb.debian.org/debian-security}
max_age_days=${VVT_ROOTFS_MAX_AGE_DAYS:-30}
upgrade=${VVT_BASE_UPGRADE:-0}
suite=bookworm
include=libsqlite3-0,libpq5,libssl3,jq
docker=$(if [[ -x /usr/bin/docker ]]; then echo /usr/bin/docker; else command -v docker || true; fi)
log() { echo "base-images: $*" >&2; }

rootfs_only=0
wanted=()
for a in "$@"; do
  case $a in
    --rootfs) rootfs_only=1 ;;
    slim) wanted+=("debian:$suite-slim") ;;
    full) wanted+=("debian:$suite") ;;
    *)
      echo "usage: $0 [--rootfs] [slim | full]..." >&2
      exit 64
      ;;
  esac
done
((${#wanted[@]})) || wanted=("debian:$suite" "debian:$suite-slim")
if ((!rootfs_only)); then
  missing=()
  for image in "${wanted[@]}"; do
    if [[ ${VVT_BASE_REBUILD:-0} == 1 ]] || ! "$docker" image inspect "$image" >/dev/null 2>&1; then
      missing+=("$image")
    fi
  done
  if ((${#missing[@]} == 0)); then
    log "${wanted[*]} exist; nothing to do"
    exit 0
  fi
  wanted=("${missing[@]}")
fi

arch=$(dpkg --print-architecture)
# One cache entry per set of inputs; changing the package list or the mirror makes a new one.
key=$(printf '%s\n' 3 "$suite" "$arch" "$include" "$mirror" "$security" "$upgrade" | sha1sum | cut -c1-12)
full="$cache/rootfs-$suite-$arch-$key.tar"
slim="$cache/rootfs-$suite-slim-$arch-$key.tar"

make_rootfs() {
  command -v debootstrap >/dev/null || {
    log "debootstrap is not installed (deploy/docker/engine.sh start installs it)"
    exit 1
  }
  mkdir -p "$cache"
  # What a run that was killed left behind.
  rm -rf "$cache"/work.*
  local work
  work=$(mktemp -d "$cache/work.XXXXXX")
  # On any exit: nothing mounted inside, no half-made rootfs left behind.
  # mount(8), which debootstrap calls, leaves an empty /run/mount behind when there was none.
  local keep_run_mount=true
  [[ -e /run/mount ]] || keep_run_mount=false
  # shellcheck disable=SC2064 # expand $work and $keep_run_mount now
  trap "rm -rf '$work'; $keep_run_mount || rmdir /run/mount 2>/dev/null || true" EXIT
  local r=$work/rootfs
  log "debootstrap $suite ($arch, minbase, + $include) from $mirror"
  # Two stages, so that dpkg in the second runs with force-unsafe-io: no fsync per file, which
  # halves it (the rootfs is only tarred up afterwards; a crash just means making it again). In a
  # mount namespace of its own: the /proc and /sys it mounts in the target never reach the host's
  # mount table, even if it fails half-way.
  if ! unshare --mount --propagation private debootstrap --foreign --variant=minbase \
    --arch="$arch" --include="$include" "$suite" "$r" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    ! echo force-unsafe-io >"$r/etc/dpkg/dpkg.cfg.d/vvt-unsafe-io" ||
    ! unshare --mount --propagation private chroot "$r" /debootstrap/debootstrap --second-stage \
      >>"$work/debootstrap.log" 2>&1; then
    tail -n 20 "$work/debootstrap.log" >&2
    exit 1
  fi
  rm "$r/etc/dpkg/dpkg.cfg.d/vvt-unsafe-io"
  cat >"$r/etc/apt/sources.list" <<EOF
deb $mirror $suite main
deb $mirror $suite-updates main
deb $security $suite-security main
EOF
  if [[ $upgrade == 1 ]]; then
    # Stable-updates and security updates, as the official images have them; no service starts.
    printf '#!/bin/sh\nexit 101\n' >"$r/usr/sbin/policy-rc.d"
    chmod 755 "$r/usr/sbin/policy-rc.d"
    log "apt-get upgrade inside the rootfs (bookworm-updates, bookworm-security)"
    # /proc for the maintainer scripts, mounted in a namespace of its own: it goes away with it.
    unshare --fork --pid --mount-proc="$r/proc" chroot "$r" /usr/bin/env \
      DEBIAN_FRONTEND=noninteractive sh -c \
      'apt-get update -qq && apt-get upgrade -y -qq -o Dpkg::Options::=--force-unsafe-io >/dev/null' ||
      { log "apt-get upgrade in the rootfs failed"; exit 1; }
  fi
  # What the official images configure: apt keeps no .deb files, and no package lists.
  cat >"$r/etc/apt/apt.conf.d/docker-clean" <<'EOF'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache ""; Dir::Cache::srcpkgcache "";
EOF
  echo 'Acquire::Languages "none";' >"$r/etc/apt/apt.conf.d/docker-no-languages"
  rm -rf "$r"/var/lib/apt/lists/* "$r"/var/cache/apt/*.bin "$r"/var/cache/apt/archives/*.deb \
    "$r"/var/log/* "$r"/tmp/* "$r/usr/sbin/policy-rc.d"
  # Images get their resolv.conf and hostname from the engine.
  : >"$r/etc/resolv.conf"
  : >"$r/etc/hostname"
  tar -C "$r" --numeric-owner -cf "$full.tmp" .
  # The slim variant: no docs (copyrights kept), man pages or locales, now or from later installs.
  cat >"$r/etc/dpkg/dpkg.cfg.d/docker" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
path-exclude /usr/share/lintian/*
EOF
  find "$r/usr/share/doc" -mindepth 1 ! -name copyright ! -type d -delete
  find "$r/usr/share/doc" -mindepth 1 -type d -empty -delete
  rm -rf "$r"/usr/share/man/* "$r"/usr/share/info/* "$r"/usr/share/lintian/*
  find "$r/usr/share/locale" -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +
  tar -C "$r" --numeric-owner -cf "$slim.tmp" .
  mv "$full.tmp" "$full"
  mv "$slim.tmp" "$slim"
  rm -f "$cache"/rootfs-"$suite"-*.tar.tmp
  # Older cache entries (other inputs) are dead weight.
  find "$cache" -maxdepth 1 -name "rootfs-$suite-*.tar" ! -name "${full##*/}" ! -name "${slim##*/}" -delete
}

if [[ -f $full && -f $slim ]] && [[ -z $(find "$full" -mtime "+$max_age_days") ]]; then
  log "using the cached rootfs $full"
else
  make_rootfs
fi

import() { # TARBALL TAG
  log "docker import $1 as $2"
  "$docker" import --change 'CMD ["bash"]' \
    --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change "LABEL org.vvtlab.rootfs=$key org.vvtlab.upgraded=$upgrade" \
    --message "debootstrap --variant=minbase $suite, made by deploy/docker/base-images.sh" \
    "$1" "$2" >/dev/null
}
((!rootfs_only)) || exit 0
for image in "${wanted[@]}"; do
  if [[ $image == *-slim ]]; then import "$slim" "$image"; else import "$full" "$image"; fi
done
"$docker" image ls --format '{{.Repository}}:{{.Tag}} {{.Size}}' "debian" >&2
