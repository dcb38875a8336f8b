# The operator site alone, for two machines on one LAN (pair with teleoperator.yaml on the other host).
# Start: tools/tp launch master        See docs/two_sites.md for the multicast route and firewall.
name: master
extends: loopback.yaml
group: master
lcm_url: "${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=1}"
