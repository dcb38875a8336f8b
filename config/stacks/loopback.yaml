# Both sites and both simulations on one machine (the demo and the integration tests).
# Start: tools/tp launch loopback   (or tp-launch config/stacks/loopback.yaml --var SCENARIO=short_straight)
name: loopback
lcm_url: "${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}"
vars:
  CONFIG: "${TP_ROOT}/config"
  SCENARIO: "${CONFIG}/scenarios/paper_path.yaml"
  STRATEGY: "manipulability"
  SPEED: "1.0"
processes:
  # --- teleoperator site: the remote robot first, so it is ready when commands arrive
  - name: remote-sim
    group: teleoperator
    command: [tp-remote-sim, --config, "${CONFIG}/remote_sim.yaml"]
    start_delay_s: 0.5
  - name: teleop-base
    group: teleoperator
    command: [tp-teleop-base, --config, "${CONFIG}/teleop_base.yaml"]
  - name: teleop-arm-left
    group: teleoperator
    command: [tp-teleop-arm, --side, left, --config, "${CONFIG}/teleop_arm.yaml"]
  - name: teleop-arm-right
    group: teleoperator
    command: [tp-teleop-arm, --side, right, --config, "${CONFIG}/teleop_arm.yaml"]
  # --- operator site: controllers before the simulated world, which ends the run at the scenario end
  - name: tracking
    group: master
    command: [tp-tracking, --config, "${CONFIG}/tracking.yaml"]
  - name: haptic-arm-left
    group: master
    command: [tp-haptic-arm, --side, left, --config, "${CONFIG}/haptic_arm.yaml"]
  - name: haptic-arm-right
    group: master
    command: [tp-haptic-arm, --side, right, --config, "${CONFIG}/haptic_arm.yaml"]
  - name: platform
    group: master
    command: [tp-platform, --config, "${CONFIG}/platform.yaml", --strategy, "${STRATEGY}"]
    start_delay_s: 0.3
  - name: master-sim
    group: master
    command: [tp-master-sim, --config, "${CONFIG}/master_sim.yaml", --scenario, "${SCENARIO}", --exit-when-done]
    stop_stack_on_exit: true
