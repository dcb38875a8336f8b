# The remote (teleoperator) site alone, for two machines on one LAN (pair with master.yaml).
# Start: tools/tp launch teleoperator
name: teleoperator
extends: loopback.yaml
group: teleoperator
lcm_url: "${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=1}"
