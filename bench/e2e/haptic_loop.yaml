# The processes of one arm's haptic loop and nothing else (tp-bench-e2e, bench/run.sh): the
# simulated operator and arm mechanics, the left haptic arm, the left teleoperator arm and the remote
# simulation. The platform, tracking, the remote base and the right arm are not running (their
# simulated hardware holds still on stale commands), so the round trip is measured without the
# other six processes of the loopback stack competing for the CPU. Compare with the full stack.
name: haptic_loop
lcm_url: "${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}"
vars:
  CONFIG: "${TP_ROOT}/config"
  SCENARIO: "${TP_ROOT}/bench/e2e/stand_still_long.yaml"
  MAX_OVERRUNS: "200"
  MAX_DURATION: "900"
  RT_PRIORITY: "0"
  # Phase of the 1 kHz clocks on this host (--phase-us, README "Clocking"): the operator's sensor
  # samples at whole milliseconds of the monotonic clock, the remote physics steps this many us
  # later, after the arm commands of that sample have come and early enough for the contact wrench
  # to be back before the next sample (BENCHMARKS.md, "Phase-locked clocks").
  MASTER_PHASE_US: "0"
  REMOTE_PHASE_US: "500"
processes:
  - name: estop-station   # as in config/stacks/loopback.yaml: released and enabled by the start
    group: master
    command: [tp-estop, station, --name, operator, --released, --enable-when-holding, "tp-remote-sim,tp-teleop-arm-left,tp-haptic-arm-left,tp-master-sim"]
    restart: never
  - name: remote-sim
    group: teleoperator
    command: [tp-remote-sim, --config, "${CONFIG}/remote_sim.yaml", --phase-us, "${REMOTE_PHASE_US}", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
    start_delay_s: 0.5
  - name: teleop-arm-left
    group: teleoperator
    command: [tp-teleop-arm, --side, left, --config, "${CONFIG}/teleop_arm.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: haptic-arm-left
    group: master
    command: [tp-haptic-arm, --side, left, --config, "${CONFIG}/haptic_arm.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: master-sim
    group: master
    command: [tp-master-sim, --config, "${CONFIG}/master_sim.yaml", --phase-us, "${MASTER_PHASE_US}", --scenario, "${SCENARIO}", --exit-when-done, --max-duration, "${MAX_DURATION}", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
    stop_stack_on_exit: true
