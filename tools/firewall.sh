#!/usr/bin/env bash
# tools/tp firewall [--lcm-url URL] [--apply|--remove]: keeps a site's LCM on its host.
#  - routes the stack's multicast group through the loopback interface, so every LCM socket joins
#    the group there (and sends there): multicast from other hosts is then not delivered at all;
#  - nftables rules (table inet tp_lcm) that drop, on every interface but loopback, datagrams to
#    the group (any port: LCM's and every lane's) and unicast datagrams to LCM's port, which
#    upstream LCM's sockets would otherwise take from any host.
# The bridge's own port is not touched. Prints the commands; --apply runs them (start the stack
# afterwards: sockets keep the interface they joined on), --remove undoes them.
set -euo pipefail

url="${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}"
action=print
while [ $# -gt 0 ]; do
  case "$1" in
    --lcm-url) url="${2:?--lcm-url needs a value}"; shift 2 ;;
    --apply) action=apply; shift ;;
    --remove) action=remove; shift ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "tp firewall: unknown argument '$1' (usage: tp firewall [--lcm-url URL] [--apply|--remove])" >&2; exit 2 ;;
  esac
done

if [[ ! "$url" =~ ^udpm://([0-9]+\.[0-9]+\.[0-9]+\.[0-9]+):([0-9]+) ]]; then
  echo "tp firewall: LCM URL '$url' is not udpm://GROUP:PORT[?...]; pass --lcm-url" >&2
  exit 2
fi
group="${BASH_REMATCH[1]}"
port="${BASH_REMATCH[2]}"
case "$url" in
  *ttl=0*) ;;
  *) echo "tp firewall: note: $url has ttl > 0 (the one-LAN mode): these rules would cut the two" \
          "sites apart; they are for stacks whose LCM stays on the host (ttl=0, sites joined by tp-bridge)" >&2 ;;
esac

route() { echo "ip link set lo multicast on"; echo "ip route replace $group/32 dev lo"; }

rules() {
  cat <<RULES
table inet tp_lcm {
  chain input {
    type filter hook input priority filter; policy accept;
    iifname "lo" accept
    ip daddr $group counter drop comment "the stack's LCM group (and its lanes) from another host"
    udp dport $port fib daddr type local counter drop comment "unicast to LCM's port"
  }
}
RULES
}

need_nft() {
  command -v nft >/dev/null || { echo "tp firewall: nft not found: apt-get install nftables" >&2; exit 1; }
}

case "$action" in
  print) route; echo "nft -f - <<'EOF'"; rules; echo "EOF" ;;
  apply)
    need_nft
    ip link set lo multicast on
    ip route replace "$group/32" dev lo
    nft list table inet tp_lcm >/dev/null 2>&1 && nft delete table inet tp_lcm
    rules | nft -f -
    echo "tp firewall: applied: $group routed through lo, nftables table inet tp_lcm" \
         "(nft list table inet tp_lcm shows the counters); start the stack now" >&2 ;;
  remove)
    need_nft
    ip route del "$group/32" dev lo 2>/dev/null || true
    nft list table inet tp_lcm >/dev/null 2>&1 && nft delete table inet tp_lcm
    echo "tp firewall: removed" >&2 ;;
esac
