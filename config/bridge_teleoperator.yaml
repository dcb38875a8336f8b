# tp-bridge on the robot (teleoperator) site: the mirror of config/bridge_master.yaml.
#   tp-bridge --config config/bridge_teleoperator.yaml --peer OPERATOR_HOST:17667 --key site.key --peer-key HEX
# Keys and defaults: see config/bridge_master.yaml.
name: tp-bridge-teleoperator
local_url: "udpm://239.255.76.67:7667?ttl=0"
listen: 17667
peer: "10.77.0.1:17667"       # the operator site's bridge
to_peer:
  - {channel: "TP_ESTOP", kind: event, copies: 3}
  - {channel: "TP_HEARTBEAT", kind: event}
  - {channel: "REMOTE_(LEFT|RIGHT)_WRENCH", max_rate_hz: 500}  # force feedback for tp-haptic-arm
  - {channel: "REMOTE_STATE", max_rate_hz: 100}       # robot state (scene, base) for the operator
from_peer:
  - {channel: "HAPTIC_(LEFT|RIGHT)_STATE"}
  - {channel: "PLATFORM_STATE"}
  - {channel: "TP_ESTOP"}
  - {channel: "TP_HEARTBEAT"}
