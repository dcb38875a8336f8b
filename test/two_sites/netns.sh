#!/usr/bin/env bash
# Two hosts on one machine: network namespaces <prefix>_master and <prefix>_remote joined by a veth
# pair, each with lo up, multicast on and a multicast route, so LCM udpm works inside each
# namespace (ttl=0) and across the veth (ttl=1) like two hosts on one LAN. A third namespace,
# <prefix>_attack, is a host on another segment of the robot's host (a veth pair of its own,
# <subnet+1>.3 <-> <subnet+1>.2, routed to the operator's subnet): the attacker of the security tests.
#
#   netns.sh [--prefix P] up                  build both namespaces (tears down leftovers first)
#   netns.sh [--prefix P] down                stop what runs inside them, delete them
#   netns.sh [--prefix P] exec SITE CMD...    run CMD inside SITE (master | remote); replaces this
#                                             shell, so the PID of `netns.sh exec` is CMD's PID
#   netns.sh [--prefix P] addr SITE           print SITE's veth address (e.g. 10.77.0.2)
#   netns.sh [--prefix P] status              show namespaces, addresses and routes
#
# Environment: TP_NETNS_PREFIX (default tp: namespaces tp_master, tp_remote), TP_NETNS_SUBNET
# (default 10.77.0: master .1/24, remote .2/24).
# Exit codes: 0 done, 1 failed, 77 not possible here (not root, no iproute2, no netns support):
# tests skip on 77.
set -euo pipefail

prefix="${TP_NETNS_PREFIX:-tp}"
subnet="${TP_NETNS_SUBNET:-10.77.0}"
if [[ "${1:-}" == "--prefix" ]]; then
  prefix="${2:?--prefix needs a value}"
  shift 2
fi
cmd="${1:-}"
[[ $# -gt 0 ]] && shift

usage() {
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
  exit 1
}
die() {
  echo "netns.sh: $*" >&2
  exit 1
}
unavailable() {
  echo "netns.sh: $*" >&2
  exit 77
}

# Interface names are limited to 15 characters: "<prefix>-veth-m".
[[ "$prefix" =~ ^[a-z][a-z0-9]{0,5}$ ]] ||
  die "prefix '$prefix' must be 1-6 lower-case letters/digits starting with a letter"
[[ "$subnet" =~ ^[0-9]{1,3}\.[0-9]{1,3}\.[0-9]{1,3}$ ]] ||
  die "TP_NETNS_SUBNET '$subnet' must look like 10.77.0"

attack_subnet="${subnet%.*}.$(( ${subnet##*.} + 1 ))"
ns_of() {
  case "$1" in
    master) echo "${prefix}_master" ;;
    remote) echo "${prefix}_remote" ;;
    attacker) echo "${prefix}_attack" ;;
    *) die "site '$1' is neither master, remote nor attacker" ;;
  esac
}
veth_of() {
  case "$1" in master) echo "${prefix}-veth-m" ;; remote) echo "${prefix}-veth-r" ;;
    attacker) echo "${prefix}-veth-a" ;; robot-side) echo "${prefix}-veth-x" ;; esac
}
addr_of() {
  case "$1" in master) echo "${subnet}.1" ;; remote) echo "${subnet}.2" ;;
    attacker) echo "${attack_subnet}.3" ;; robot-side) echo "${attack_subnet}.2" ;; esac
}

require_tools() {
  command -v ip >/dev/null 2>&1 || unavailable "the 'ip' command (iproute2) is missing: apt-get install iproute2"
  [[ "$(id -u)" -eq 0 ]] ||
    unavailable "needs root (network namespaces need CAP_SYS_ADMIN and CAP_NET_ADMIN): run it with sudo"
}

exists() { ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "$1"; }

# Stops every process still running in a namespace (TERM, then KILL after 2 s), by PID.
stop_processes() {
  local ns="$1" pids
  pids="$(ip netns pids "$ns" 2>/dev/null || true)"
  [[ -z "$pids" ]] && return 0
  echo "netns.sh: stopping processes left in $ns: $(echo $pids)" >&2
  kill -TERM $pids 2>/dev/null || true
  for _ in $(seq 20); do
    pids="$(ip netns pids "$ns" 2>/dev/null || true)"
    [[ -z "$pids" ]] && return 0
    sleep 0.1
  done
  kill -KILL $pids 2>/dev/null || true
}

down() {
  local site ns
  for site in master remote attacker; do
    ns="$(ns_of "$site")"
    if exists "$ns"; then
      stop_processes "$ns"
      ip netns del "$ns" || die "cannot delete namespace $ns"
    fi
  done
  # The veth pairs live in the namespaces and go with them; remove a half-made one, if any.
  ip link del "$(veth_of master)" 2>/dev/null || true
  ip link del "$(veth_of attacker)" 2>/dev/null || true
}

up() {
  down
  local m r
  m="$(ns_of master)"
  r="$(ns_of remote)"
  if ! err="$(ip netns add "$m" 2>&1)"; then
    unavailable "cannot create network namespace $m ($err): this kernel or container does not allow network namespaces"
  fi
  trap 'echo "netns.sh: setting up failed at line $LINENO; cleaning up" >&2; down' ERR
  ip netns add "$r"
  ip link add "$(veth_of master)" type veth peer name "$(veth_of remote)"
  local site ns dev
  for site in master remote; do
    ns="$(ns_of "$site")"
    dev="$(veth_of "$site")"
    ip link set "$dev" netns "$ns"
    ip -n "$ns" link set lo up
    ip -n "$ns" link set lo multicast on
    ip -n "$ns" addr add "$(addr_of "$site")/24" dev "$dev"
    ip -n "$ns" link set "$dev" multicast on
    ip -n "$ns" link set "$dev" up
    # LCM udpm needs a multicast route; via the veth, ttl=0 stays on this host, ttl=1 crosses.
    ip -n "$ns" route add 224.0.0.0/4 dev "$dev"
  done
  attacker_up
  trap - ERR
  # Wait until both ends report carrier (veth carrier comes up asynchronously).
  for _ in $(seq 50); do
    if ip -n "$m" -o link show "$(veth_of master)" | grep -q "state UP" &&
       ip -n "$r" -o link show "$(veth_of remote)" | grep -q "state UP"; then
      echo "netns.sh: up: $m ($(addr_of master)) <-> $r ($(addr_of remote))"
      return 0
    fi
    sleep 0.1
  done
  down
  die "the veth link between $m and $r did not come up"
}

# The attacker: its own segment to the robot's host, with a route to the operator's subnet through
# it (the robot's host does not forward; a datagram to the robot's addresses is delivered there).
attacker_up() {
  local a r
  a="$(ns_of attacker)"
  r="$(ns_of remote)"
  ip netns add "$a"
  ip link add "$(veth_of attacker)" type veth peer name "$(veth_of robot-side)"
  ip link set "$(veth_of attacker)" netns "$a"
  ip link set "$(veth_of robot-side)" netns "$r"
  ip -n "$a" link set lo up
  ip -n "$a" addr add "$(addr_of attacker)/24" dev "$(veth_of attacker)"
  ip -n "$a" link set "$(veth_of attacker)" multicast on
  ip -n "$a" link set "$(veth_of attacker)" up
  ip -n "$a" route add "${subnet}.0/24" via "$(addr_of robot-side)"
  ip -n "$a" route add 224.0.0.0/4 dev "$(veth_of attacker)"
  ip -n "$r" addr add "$(addr_of robot-side)/24" dev "$(veth_of robot-side)"
  ip -n "$r" link set "$(veth_of robot-side)" multicast on
  ip -n "$r" link set "$(veth_of robot-side)" up
}

status() {
  local site ns
  for site in master remote attacker; do
    ns="$(ns_of "$site")"
    if exists "$ns"; then
      echo "== $ns"
      ip -n "$ns" -brief addr
      ip -n "$ns" route
    else
      echo "== $ns: absent"
    fi
  done
}

case "$cmd" in
  up) require_tools; up ;;
  down) require_tools; down ;;
  status) require_tools; status ;;
  addr)
    site="${1:?addr needs a site: master or remote}"
    ns_of "$site" >/dev/null
    addr_of "$site"
    ;;
  exec)
    require_tools
    site="${1:?exec needs a site (master, remote or attacker) and a command}"
    shift
    [[ $# -gt 0 ]] || die "exec $site: no command given"
    ns="$(ns_of "$site")"
    exists "$ns" || die "namespace $ns does not exist: run '$0 --prefix $prefix up' first"
    exec ip netns exec "$ns" "$@"
    ;;
  *) usage ;;
esac
