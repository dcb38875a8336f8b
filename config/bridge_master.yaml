# tp-bridge on the operator (master) site: forwards the operator's side of the loop to the robot's
# bridge over UDP unicast and republishes what the robot sends. The robot site runs
# config/bridge_teleoperator.yaml. See docs/two_sites.md.
#   tp-bridge --config config/bridge_master.yaml --peer ROBOT_HOST:17667 --key site.key --peer-key HEX
name: tp-bridge-master
local_url: "udpm://239.255.76.67:7667?ttl=0"   # this site's LCM (--lcm-url overrides)
listen: 17667                 # UDP [address:]port this bridge receives on and sends from; without an
                              # address: the interface that routes to the peer (never 0.0.0.0 unless named)
peer: "10.77.0.2:17667"       # the robot site's bridge (host:port); --peer overrides
to_peer:                      # local channels sent to the peer; first matching rule decides
  - {channel: "TP_ESTOP", kind: event, copies: 3}     # never rate limited, sent three times
  - {channel: "TP_HEARTBEAT", kind: event}            # many publishers share it: never coalesced
  - {channel: "HAPTIC_(LEFT|RIGHT)_STATE", max_rate_hz: 500}   # hand poses for tp-teleop-arm
  - {channel: "PLATFORM_STATE", max_rate_hz: 100}     # platform pose for tp-teleop-base
from_peer:                    # channels accepted from the peer and republished here
  - {channel: "REMOTE_(LEFT|RIGHT)_WRENCH"}           # contact forces rendered by tp-haptic-arm
  - {channel: "REMOTE_STATE"}
  - {channel: "TP_ESTOP"}
  - {channel: "TP_HEARTBEAT"}
ping_rate_hz: 10              # link pings: RTT and liveness
link_timeout_s: 1.0           # nothing from the peer for this long: link down (heartbeat FAULT)
heartbeat_rate_hz: 10         # TP_HEARTBEAT and TP_BRIDGE_STATS
period_s: 0.001               # receive/timer loop period (adds <= period_s to each datagram)
echo_window_s: 1.0            # loop prevention: how long a republished message is remembered
rate_window_s: 1.0            # window of the rates and the loss ratio in TP_BRIDGE_STATS
max_datagram_bytes: 65507     # larger messages are dropped (counted as tx_oversized)
security:                     # the link is authenticated and encrypted (docs/security.md)
  private_key: ""             # this site's key file (`tools/tp keys --out FILE`); --key overrides
  peer_public_key: ""         # the other site's public key (64 hex digits); --peer-key overrides
  rekey_period_s: 300         # new session keys this often
  hello_period_s: 1.0         # key announcements: a restarted peer is back within about this
  insecure: false             # true (or --insecure): nothing authenticated; trusted test networks only
emulation:                    # link emulation for tests only (--delay-ms/--jitter-ms/--loss/--seed)
  delay_ms: 0
  jitter_ms: 0
  loss: 0
  seed: 1
