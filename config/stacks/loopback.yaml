# Both sites and both simulations on one machine (the demo and the integration tests).
# Start: tools/tp launch loopback   (or tp-launch config/stacks/loopback.yaml --var SCENARIO=short_straight)
name: loopback
lcm_url: "${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}"
vars:
  CONFIG: "${TP_ROOT}/config"
  SCENARIO: "${CONFIG}/scenarios/paper_path.yaml"
  STRATEGY: "manipulability"
  SPEED: "1.0"
  # Consecutive missed 1 kHz deadlines that make a loop fault. Real hardware: 10 (the default). The
  # simulations share this machine with the controllers and are not real-time: allow stalls of 0.2 s.
  MAX_OVERRUNS: "200"
  # The operator simulation gives up after this many seconds (a scenario that cannot be finished,
  # e.g. the operator waiting for handles held back by a dropped box, must not run forever).
  MAX_DURATION: "300"
  # SCHED_FIFO priority of every control loop and its bus thread (0: normal scheduling). On the real
  # system, on a PREEMPT_RT kernel: e.g. 80 (needs root, CAP_SYS_NICE or `ulimit -r`).
  RT_PRIORITY: "0"
  # The same for the remote physics alone (tp-remote-sim needs about half a core while the box is
  # held). With normal scheduling it fell behind real time in some seconds of every demo run on 2
  # vCPUs (worst one-second real-time factor, median of 5 runs: 0.64 unexperienced, 0.76
  # experienced); with 50 it takes its half core before the other loops (0.95, 0.92), the hand
  # error no worse (docs/demo_history.md, issue 20). Without the permission it runs normally.
  REMOTE_RT_PRIORITY: "50"
  # Phase of the 1 kHz clocks on this host (--phase-us, README "Clocking"): the operator's sensor
  # samples at whole milliseconds of the monotonic clock, the remote physics steps this many us
  # later, after the arm commands of that sample have come and early enough for the contact wrench
  # to be back before the next sample (BENCHMARKS.md, "Phase-locked clocks").
  MASTER_PHASE_US: "0"
  REMOTE_PHASE_US: "500"
  # The e-stop station of the operator (docs/security.md, "The e-stop"). Every actuator-side
  # process starts stopped and obeys it (--estop-stations, default: operator); the stack's start
  # releases it once and enables once every process below holds. After an e-stop:
  # `tools/tp estop release`, then `tools/tp estop enable`.
  ESTOP_AWAIT: "tp-remote-sim,tp-teleop-base,tp-teleop-arm-left,tp-teleop-arm-right,tp-haptic-arm-left,tp-haptic-arm-right,tp-platform,tp-master-sim"
processes:
  # --- operator site: the e-stop station first (nothing moves without it). Never restarted by
  # the launcher: a restart would release and enable again. If it dies, everything stops; start a
  # station by hand (`tools/tp run tp-estop station --name operator`), then release and enable.
  - name: estop-station
    group: master
    command: [tp-estop, station, --name, operator, --released, --enable-when-holding, "${ESTOP_AWAIT}"]
    restart: never
  # --- teleoperator site: the remote robot first, so it is ready when commands arrive
  - name: remote-sim
    group: teleoperator
    command: [tp-remote-sim, --config, "${CONFIG}/remote_sim.yaml", --phase-us, "${REMOTE_PHASE_US}", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${REMOTE_RT_PRIORITY}"]
    start_delay_s: 0.5
  - name: teleop-base
    group: teleoperator
    command: [tp-teleop-base, --config, "${CONFIG}/teleop_base.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: teleop-arm-left
    group: teleoperator
    command: [tp-teleop-arm, --side, left, --config, "${CONFIG}/teleop_arm.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: teleop-arm-right
    group: teleoperator
    command: [tp-teleop-arm, --side, right, --config, "${CONFIG}/teleop_arm.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  # --- operator site: controllers before the simulated world, which ends the run at the scenario end
  - name: tracking
    group: master
    command: [tp-tracking, --config, "${CONFIG}/tracking.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: haptic-arm-left
    group: master
    command: [tp-haptic-arm, --side, left, --config, "${CONFIG}/haptic_arm.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: haptic-arm-right
    group: master
    command: [tp-haptic-arm, --side, right, --config, "${CONFIG}/haptic_arm.yaml", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
  - name: platform
    group: master
    command: [tp-platform, --config, "${CONFIG}/platform.yaml", --strategy, "${STRATEGY}", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
    start_delay_s: 0.3
  - name: master-sim
    group: master
    command: [tp-master-sim, --config, "${CONFIG}/master_sim.yaml", --phase-us, "${MASTER_PHASE_US}", --scenario, "${SCENARIO}", --exit-when-done, --max-duration, "${MAX_DURATION}", --max-overruns, "${MAX_OVERRUNS}", --rt-priority, "${RT_PRIORITY}"]
    stop_stack_on_exit: true
