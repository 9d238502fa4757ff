#!/usr/bin/env bash
# A Docker engine for the compose deployment and its test on a Debian 12 machine that has none
# running (no registry needed; see README "Containers").
#   engine.sh start          installs docker.io, docker-compose, debootstrap (and nftables, for
#                            the clean-up) when missing; unless an engine answers already, starts
#                            dockerd with its own data root, exec root and socket. Prints the
#                            DOCKER_HOST to use on stdout (everything else goes to stderr).
#   engine.sh stop [--purge] stops the engine `start` started, then removes what it left: mounts,
#                            its processes, docker0 and compose bridges, iptables/nft rules and
#                            tables, /run/docker* files, cgroups, the sysctls it changed. The data
#                            root (images, build cache) is kept for the next run unless --purge.
#                            An engine that `start` found running is left alone.
#   engine.sh status         exit 0 and print DOCKER_HOST when an engine answers.
#   engine.sh install [PKG]  only the packages (those named, of the four; default all).
# Environment: VVT_APT_UPDATE=0 skips `apt-get update` (the caller has just run it),
#   VVT_DOCKER_ROOT (/var/lib/vvtlab-docker: data root and dockerd.log, persistent),
#   VVT_DOCKER_RUN (/run/vvtlab-docker: socket, pid file, exec root, what was there before start).
# Exit status of start: 0 an engine answers, 2 no engine can run on this machine, 1 error.
set -euo pipefail

root=${VVT_DOCKER_ROOT:-/var/lib/vvtlab-docker}
run=${VVT_DOCKER_RUN:-/run/vvtlab-docker}
sock="unix://$run/docker.sock"
log() { echo "engine: $*" >&2; }

# Debian's client matches the 20.10 engine; /usr/local/bin/docker may be a newer client without one.
docker_bin() { if [[ -x /usr/bin/docker ]]; then echo /usr/bin/docker; else command -v docker; fi; }

answers() { # HOST: does an engine answer there?
  [[ -n "$(docker_bin 2>/dev/null)" ]] || return 1
  DOCKER_HOST=$1 timeout 10 "$(docker_bin)" version --format '{{.Server.Version}}' >/dev/null 2>&1
}

# The engine to use: $DOCKER_HOST if set, then ours, then the system's default socket.
find_engine() {
  local h
  for h in ${DOCKER_HOST:+"$DOCKER_HOST"} "$sock" unix:///var/run/docker.sock; do
    if answers "$h"; then
      echo "$h"
      return 0
    fi
  done
  return 1
}

packages=(docker.io docker-compose debootstrap nftables)
install_packages() { # [PACKAGE...]
  local p missing=()
  (($#)) || set -- "${packages[@]}"
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  log "installing ${missing[*]}"
  # docker.io's postinst would start a system dockerd on /var/lib/docker; policy-rc.d says no
  # (a base image may ship one already: then it is left as it is).
  local policy=/usr/sbin/policy-rc.d ours=0
  if [[ ! -e $policy ]]; then
    printf '#!/bin/sh\nexit 101\n' >"$policy"
    chmod 755 "$policy"
    ours=1
  fi
  export DEBIAN_FRONTEND=noninteractive
  local rc=0
  if [[ ${VVT_APT_UPDATE:-1} != 0 ]]; then apt-get update -qq || rc=$?; fi
  ((rc)) || apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null || rc=$?
  if ((ours)); then rm -f "$policy"; fi
  return "$rc"
}

# No engine can run without root, overlayfs, network namespaces and cgroups: then the caller skips.
can_run() {
  if [[ $(id -u) != 0 ]]; then
    log "not root: cannot start an engine"
    return 1
  fi
  if ! grep -qw overlay /proc/filesystems && ! modprobe overlay 2>/dev/null; then
    log "the kernel has no overlayfs"
    return 1
  fi
  if ! unshare --net true 2>/dev/null; then
    log "cannot create network namespaces"
    return 1
  fi
  if [[ ! -d /sys/fs/cgroup ]] || [[ -z "$(ls -A /sys/fs/cgroup 2>/dev/null)" ]]; then
    log "no cgroup file system"
    return 1
  fi
}

run_entries() { find /run -mindepth 1 -maxdepth 1 -printf '%f\n' | sort; }
links() { ip -o link show | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }' | sort; }
sysctls=(net.ipv4.ip_forward net.ipv6.conf.all.forwarding net.bridge.bridge-nf-call-iptables
  net.bridge.bridge-nf-call-ip6tables net.bridge.bridge-nf-call-arptables)

# What stop must put back, recorded before dockerd first runs.
snapshot() {
  links >"$run/links.before"
  local s
  for s in "${sysctls[@]}"; do
    if [[ -e /proc/sys/${s//.//} ]]; then echo "$s=$(sysctl -n "$s")"; fi
  done >"$run/sysctl.before"
  nft list tables 2>/dev/null | sort >"$run/nft.before" || true
  run_entries >"$run/run.before"
  find /sys/fs/cgroup -maxdepth 2 -name docker -type d 2>/dev/null | sort >"$run/cgroups.before" || true
  # dockerd writes its identity key there (the folder itself belongs to the docker.io package).
  if [[ -e /etc/docker/key.json ]]; then echo yes; else echo no; fi >"$run/docker-key.before"
  # dockerd sets FORWARD to DROP when it turns forwarding on.
  { iptables -S FORWARD 2>/dev/null || true; } | awk '$1 == "-P" { print $3 }' >"$run/forward-policy.before"
}

start() {
  # As another user, only what is installed already can be used.
  if [[ $(id -u) == 0 ]]; then install_packages; fi
  local h
  if h=$(find_engine); then
    log "an engine answers on $h; using it"
    echo "$h"
    return 0
  fi
  can_run || return 2
  # State of an engine that died without `stop`: clean up after it with what it recorded.
  if [[ -d $run ]]; then
    log "cleaning up after an earlier engine that was not stopped"
    stop
  fi
  mkdir -p "$run" "$root/data"
  chmod 700 "$run"
  snapshot
  log "starting dockerd (data root $root/data, log $root/dockerd.log)"
  # setsid: the engine outlives this script and is stopped by `stop` through its pid file.
  setsid dockerd --data-root "$root/data" --exec-root "$run/exec" -H "$sock" \
    --pidfile "$run/dockerd.pid" </dev/null >"$root/dockerd.log" 2>&1 &
  local i
  for i in $(seq 1 120); do
    if answers "$sock"; then
      log "dockerd $(DOCKER_HOST=$sock "$(docker_bin)" version --format '{{.Server.Version}}') up after $((i / 4)) s"
      echo "$sock"
      return 0
    fi
    if ! kill -0 "$!" 2>/dev/null; then break; fi
    sleep 0.25
  done
  log "dockerd did not answer; its log:"
  tail -n 30 "$root/dockerd.log" >&2 || true
  stop
  return 1
}

# Removes the rules dockerd added to a table that existed before it started: its jumps from the
# built-in chains, then its own DOCKER* chains.
iptables_clean() {
  local t rule c
  command -v iptables >/dev/null || return 0
  for t in filter nat; do
    iptables -t "$t" -S >/dev/null 2>&1 || continue
    while read -r rule; do
      eval "iptables -t $t -D ${rule#-A }" || true
    done < <(iptables -t "$t" -S | grep -E '^-A ' | grep -E 'DOCKER|docker0|br-[0-9a-f]{12}' || true)
    for c in $(iptables -t "$t" -S | awk '$1 == "-N" && $2 ~ /^DOCKER/ { print $2 }'); do
      iptables -t "$t" -F "$c" || true
    done
    for c in $(iptables -t "$t" -S | awk '$1 == "-N" && $2 ~ /^DOCKER/ { print $2 }'); do
      iptables -t "$t" -X "$c" || true
    done
  done
  local policy
  policy=$(cat "$run/forward-policy.before" 2>/dev/null || true)
  iptables -t filter -P FORWARD "${policy:-ACCEPT}" 2>/dev/null || true
}

stop() {
  local pid="" i
  [[ -f $run/dockerd.pid ]] && pid=$(cat "$run/dockerd.pid")
  if [[ -z $pid && ! -d $run ]]; then
    log "no engine of ours to stop"
  elif [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null; then
    log "stopping dockerd ($pid)"
    kill -TERM "$pid"
    for i in $(seq 1 120); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.25
    done
    if kill -0 "$pid" 2>/dev/null; then
      log "dockerd still runs after 30 s: SIGKILL"
      kill -KILL "$pid" || true
    fi
  fi
  # Processes that outlived it (containerd, shims), found by the folders they were given.
  local p
  for p in /proc/[0-9]*; do
    case $(cat "$p/comm" 2>/dev/null) in dockerd | containerd | containerd-shim* | runc) ;; *) continue ;; esac
    if tr '\0' ' ' <"$p/cmdline" 2>/dev/null | grep -qE "$run/|$root/data"; then
      kill -KILL "${p#/proc/}" 2>/dev/null || true
    fi
  done
  # Mounts left under its folders (container rootfs, netns, shm), innermost first.
  awk -v a="$run" -v b="$root/data" 'index($5, a) == 1 || index($5, b) == 1 { print $5 }' \
    /proc/self/mountinfo | sort -r | while read -r m; do umount -l "$m" 2>/dev/null || true; done

  if [[ -f $run/links.before ]]; then
    local l
    for l in $(comm -13 "$run/links.before" <(links)); do
      case $l in docker0 | br-* | veth*) ip link delete "$l" 2>/dev/null || true ;; esac
    done
    iptables_clean
    if [[ -f $run/nft.before ]] && command -v nft >/dev/null; then
      local t
      while read -r t; do
        if [[ -n $t ]]; then eval "nft delete $t" 2>/dev/null || true; fi
      done < <(comm -13 "$run/nft.before" <(nft list tables 2>/dev/null | sort))
    fi
    local kv
    while read -r kv; do sysctl -q -w "$kv" >/dev/null || true; done <"$run/sysctl.before"
    local e
    for e in $(comm -13 "$run/run.before" <(run_entries)); do
      case $e in
        docker* | containerd*) rm -rf "/run/${e:?}" ;;
        mount) rmdir /run/mount 2>/dev/null || true ;; # made by umount above, if left empty
      esac
    done
    for e in $(comm -13 "$run/cgroups.before" \
      <(find /sys/fs/cgroup -maxdepth 2 -name docker -type d 2>/dev/null | sort)); do
      find "$e" -depth -type d -exec rmdir {} + 2>/dev/null || true
    done
    if [[ $(cat "$run/docker-key.before") == no ]]; then rm -f /etc/docker/key.json; fi
  fi
  rm -rf "$run"
  if [[ ${1:-} == --purge ]]; then
    log "purging $root"
    awk -v b="$root" 'index($5, b) == 1 { print $5 }' /proc/self/mountinfo | sort -r |
      while read -r m; do umount -l "$m" 2>/dev/null || true; done
    rm -rf "$root"
  fi
}

status() {
  local h
  h=$(find_engine) || {
    log "no engine answers"
    return 1
  }
  echo "$h"
}

case ${1:-} in
  start) start ;;
  stop) stop "${2:-}" ;;
  status) status ;;
  install)
    shift
    for p in "$@"; do
      [[ " ${packages[*]} " == *" $p "* ]] || { echo "engine: $p is not one of ${packages[*]}" >&2; exit 64; }
    done
    install_packages "$@"
    ;;
  *)
    echo "usage: $0 start | stop [--purge] | status | install [PACKAGE...]" >&2
    exit 64
    ;;
esac
