// bench_controllers: one cycle of each controller with realistic inputs, and one physics step of
// the remote simulation with the shipped configuration (config/*.yaml below $TP_ROOT).
//   HapticArmCycle      HapticArmController::Update (admittance, eq. 1, + inverse function,
//                       eq. 4-10) on recorded closed-loop sensor readings of the ArmSim mechanics
//   Vishard7InverseKinematics   the paper's inverse function alone, targets on a circle
//   PlatformCycle/<strategy>    PlatformCycle::Update: eq. 17-22 + P-controller + eq. 11
//   RemoteArmInverseKinematics  remote::ArmInverseKinematics, hand targets on a circle
//   RemoteSimStep       RemoteSim::Step (1 ms of Bullet physics), counter real_time_factor
//   RemoteSimJammed/<variant>  the same with the held box jammed against the robot (shipped, hull,
//                       iterations20)
//   PassivityCycle      both ends of one arm's channel per 1 kHz cycle (common/tdpa): the two
//                       PeerEnergy::Receive, ImpedanceStep and AdmittanceStep with drift
//                       compensation, 6 axes each, on a contact that keeps both controllers busy
//                       (HapticArmCycle includes the operator side's share of it)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/geometry/geometry.hpp"
#include "common/kinematics/vishard7.hpp"
#include "master/arm_sim/arm_sim.hpp"
#include "master/haptic_arm/controller.hpp"
#include "master/platform/platform_config.hpp"
#include "common/tdpa/tdpa.hpp"
#include "teleoperator/remote_model/arm_kinematics.hpp"
#include "teleoperator/remote_sim/remote_sim.hpp"

namespace tp {
namespace {

std::string ConfigPath(const std::string& name) {
  const char* root = std::getenv("TP_ROOT");
  return std::string(root && *root ? root : TP_SOURCE_DIR) + "/config/" + name;
}

// Targets on a 5 cm circle (n points) around p, for the inverse-function benchmarks.
std::vector<Eigen::Vector3d> Circle(const Eigen::Vector3d& p, int n) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    out.push_back(p + 0.05 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.5 * std::sin(2 * a)));
  }
  return out;
}

// ---- Haptic arm: closed loop with the ArmSim mechanics (as master/haptic_arm/test/rig.hpp) while
// the operator pushes with a 2 s period sinusoid of 10 N; the sensor readings of one period are
// recorded once the controller runs, then replayed to the controller cycle after cycle.
void HapticArmCycle(benchmark::State& state) {
  const HapticArmConfig cfg =
      LoadHapticArmConfig(ConfigNode::LoadFile(ConfigPath("haptic_arm.yaml")), "left");
  HapticArmController ctl(cfg);
  ArmSim sim(ArmSimConfig{}, cfg.model, 7);
  platform_state_t platform{};
  platform.x = 1.0;
  platform.y = -0.5;
  platform.psi = 0.5;
  wrench_t feedback{};
  feedback.force[0] = 2.0;
  feedback.torque[2] = 0.1;
  feedback.valid = true;
  const double dt = cfg.period_s;
  const Eigen::Matrix3d R_NW =
      (PlanarPose(platform.x, platform.y, platform.psi) * cfg.mounting.X_PN()).linear().transpose();
  haptic_sensor_t sensor{};
  ControllerInput in;
  in.dt_s = dt;
  in.sensor = &sensor;
  in.sensor_age_s = 0;
  in.platform = &platform;
  in.platform_age_s = 0;
  in.feedback = &feedback;
  in.feedback_age_s = 0;
  ControllerOutput out;
  const int warm = static_cast<int>((cfg.sensor.tare_duration_s + 0.5) / dt);
  const int period = static_cast<int>(2.0 / dt);
  std::vector<haptic_sensor_t> recorded;
  for (int k = 0; k < warm + period; ++k) {
    sim.FillSensor(&sensor);
    if (k >= warm) recorded.push_back(sensor);
    ctl.Update(in, &out);
    sim.ApplyCommand(out.command);
    const double f = k < warm ? 0.0 : 10.0 * std::sin(2 * M_PI * (k - warm) * dt / 2.0);
    sim.Step(dt, R_NW * Eigen::Vector3d(f, 0.5 * f, 0), Eigen::Vector3d::Zero());
  }
  if (ctl.mode() != ArmMode::kRunning) {
    state.SkipWithError("haptic arm controller is not running after the tare");
    return;
  }
  size_t i = 0;
  for (auto _ : state) {
    sensor = recorded[i];
    i = i + 1 == recorded.size() ? 0 : i + 1;
    ctl.Update(in, &out);
    benchmark::DoNotOptimize(out.command.q_ref[0]);
  }
  state.counters["running"] = ctl.mode() == ArmMode::kRunning ? 1 : 0;
}
BENCHMARK(HapticArmCycle);

// The inverse kinematics problem both solvers below get: the shipped left arm, hand targets on a
// circle around the home pose with a fixed orientation, starting from the home configuration.
struct Vishard7IkProblem {
  Vishard7IkProblem()
      : model(LoadHapticArmConfig(ConfigNode::LoadFile(ConfigPath("haptic_arm.yaml")), "left").model),
        q0(HomeConfiguration(model)) {
    const Eigen::Isometry3d X_NE = ForwardKinematics(model, q0);
    targets = Circle(X_NE.translation(), 1000);
    R = X_NE.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY());
  }
  Vishard7Model model;
  Vector7d q0;
  std::vector<Eigen::Vector3d> targets;
  Eigen::Matrix3d R;
};

void Vishard7InverseKinematics(benchmark::State& state) {
  const Vishard7IkProblem p;
  const Vishard7Model& m = p.model;
  const auto& targets = p.targets;
  const Eigen::Matrix3d& R = p.R;
  Vector7d q = p.q0;
  size_t i = 0;
  for (auto _ : state) {
    const IkResult r = InverseKinematics(m, targets[i], R, q);
    q = r.q;
    i = i + 1 == targets.size() ? 0 : i + 1;
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(Vishard7InverseKinematics);

// A generic damped least squares inverse kinematics of the same arm (the alternative to the paper's
// inverse function): Newton steps dq = J^T (J J^T + lambda^2 I)^-1 e on the 6-D pose error, from
// the previous solution, until |e| < 1e-9 or 50 iterations. Same targets as above, so the ratio of
// the two is the price of not using the closed form. Counters: iterations per solve, final error.
void Vishard7DampedLeastSquares(benchmark::State& state) {
  const Vishard7IkProblem p;
  const Vishard7Model& m = p.model;
  const auto& targets = p.targets;
  const Eigen::Matrix3d& R = p.R;
  Vector7d q = p.q0;
  constexpr double kLambda = 1e-3;
  size_t i = 0;
  int64_t iterations = 0, solves = 0;
  double worst = 0;
  for (auto _ : state) {
    double err = 0;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Isometry3d X = ForwardKinematics(m, q);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = targets[i] - X.translation();
      const Eigen::AngleAxisd aa(R * X.linear().transpose());
      e.tail<3>() = aa.angle() * aa.axis();
      err = e.norm();
      if (err < 1e-9) break;
      const Matrix67d J = GeometricJacobian(m, q);
      const Eigen::Matrix<double, 6, 6> A =
          J * J.transpose() + kLambda * kLambda * Eigen::Matrix<double, 6, 6>::Identity();
      q += J.transpose() * A.ldlt().solve(e);
      ++iterations;
    }
    worst = std::max(worst, err);
    ++solves;
    i = i + 1 == targets.size() ? 0 : i + 1;
    benchmark::DoNotOptimize(q);
  }
  state.counters["iterations_per_solve"] = static_cast<double>(iterations) / static_cast<double>(solves);
  state.counters["worst_error"] = worst;
}
BENCHMARK(Vishard7DampedLeastSquares);

// ---- Platform: the operator's hands sway 10 cm about a point 20 cm ahead of the optimum, so the
// platform drives (not in the dead band); shoulders known for the arm-workspace strategy.
void PlatformCycleUpdate(benchmark::State& state, Strategy strategy) {
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::LoadFile(ConfigPath("platform.yaml")));
  cfg.cycle.strategy = strategy;
  PlatformCycle cycle(cfg.geometry, cfg.cycle);
  CycleInput in;
  in.handles_valid = true;
  in.mounting = SymmetricMounting(0.5, 0.15);
  in.r_opt = 0.42;
  in.operator_valid = true;
  in.p_PSl = Eigen::Vector2d(1.0, -0.2);
  in.p_PSr = Eigen::Vector2d(1.0, 0.2);
  in.dt = 1.0 / cfg.rate_hz;
  int k = 0;
  for (auto _ : state) {
    const double s = 0.1 * std::sin(2 * M_PI * (k++ % 1000) / 1000.0);
    in.p_PL = Eigen::Vector2d(0.85 + s, -0.25 + 0.5 * s);
    in.p_PR = Eigen::Vector2d(0.85 + s, 0.25 + 0.5 * s);
    const CycleOutput out = cycle.Update(in);
    in.measured_angle = out.wheels.angle;
    benchmark::DoNotOptimize(out.wheels.v_cmd);
  }
}
BENCHMARK_CAPTURE(PlatformCycleUpdate, manipulability, Strategy::kManipulability)
    ->Name("PlatformCycle/manipulability");
BENCHMARK_CAPTURE(PlatformCycleUpdate, arm_workspace, Strategy::kArmWorkspace)
    ->Name("PlatformCycle/arm_workspace");

void RemoteArmInverseKinematics(benchmark::State& state) {
  const remote::RemoteSimConfig cfg = remote::LoadRemoteSimConfig(ConfigPath("remote_sim.yaml"));
  const remote::ArmKinematics& k = cfg.robot.kinematics(remote::Side::kLeft);
  Eigen::Isometry3d X_AH = Eigen::Isometry3d::Identity();
  X_AH.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto targets = Circle(cfg.robot.home_p_AH_left, 1000);
  remote::ArmVector q = remote::ArmVector::Zero();
  size_t i = 0;
  for (auto _ : state) {
    X_AH.translation() = targets[i];
    q = remote::ArmInverseKinematics(k, X_AH, q).q;
    i = i + 1 == targets.size() ? 0 : i + 1;
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(RemoteArmInverseKinematics);

// Steps the simulation in the benchmark loop. Counters: real_time_factor (simulated time / wall
// time), what a step solved on average (RemoteSim::StepStats: solver iterations, constraint rows,
// contact points) and its thread CPU time as RemoteSim measures it (step_cpu_us, step_cpu_max_us).
void TimedSteps(benchmark::State& state, remote::RemoteSim& sim) {
  double iterations = 0, rows = 0, points = 0, cpu_s = 0, cpu_max_s = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    sim.Step();
    const remote::RemoteSim::StepStats& st = sim.last_step();
    iterations += st.solver_iterations;
    rows += st.joint_rows + st.contact_rows + st.friction_rows;
    points += st.contact_points;
    cpu_s += st.cpu_s;
    cpu_max_s = std::max(cpu_max_s, st.cpu_s);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double n = static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = wall_s > 0 ? n * sim.config().time_step_s / wall_s : 0.0;
  state.counters["solver_iterations"] = iterations / n;
  state.counters["solver_rows"] = rows / n;
  state.counters["contact_points"] = points / n;
  state.counters["step_cpu_us"] = 1e6 * cpu_s / n;
  state.counters["step_cpu_max_us"] = 1e6 * cpu_max_s;
}

// ---- One physics step: shipped config and scene, the robot standing at its start, both hands
// open (holding nothing) and commanded to stay where they are. Counter real_time_factor =
// simulated time / wall time (>= 1: faster than real time).
void RemoteSimStep(benchmark::State& state) {
  const remote::RemoteSimConfig cfg = remote::LoadRemoteSimConfig(ConfigPath("remote_sim.yaml"));
  remote::RemoteSim sim(cfg);
  for (remote::Side s : remote::kSides) {
    remote::ArmCommand c;
    c.q = sim.arm(s).q;
    sim.CommandArm(s, c);
  }
  for (int k = 0; k < 200; ++k) sim.Step();  // contacts settle, solver arrays at their size
  TimedSteps(state, sim);
  state.counters["time_step_s"] = cfg.time_step_s;
  state.counters["grasped"] =
      (sim.arm(remote::Side::kLeft).grasped >= 0) + (sim.arm(remote::Side::kRight).grasped >= 0);
}
BENCHMARK(RemoteSimStep)->Unit(benchmark::kMicrosecond);

// ---- The held box jammed against the robot: shipped config and scene, the robot at its start with
// the box on the table between the hands (as the demo starts); the hands close on it, grip, lift it
// 5 cm, pull it 0.3 m back towards the base (as a remote base lagging the platform does) and 5 cm
// sideways, so that both hands press it into the left arm's linear-axis column while they hold it.
// Timed there. Variants, side by side in one run: shipped (config/remote_sim.yaml), hull (the
// box as the convex hull of its mesh vertices: physics.box_primitives false) and iterations20
// (physics.solver_iterations 20 instead of 50: the jam never reaches the residual threshold, the
// iterations run to the cap). Counters: those
// of TimedSteps, robot_contacts (manifold points on robot links: the jam), grasped (hands holding
// the box), slips.
void DriveHands(remote::RemoteSim& sim, const Eigen::Vector3d target_B[2], double grip, double seconds) {
  const remote::RemoteRobotModel& m = sim.config().robot;
  const Eigen::Isometry3d X_WB = PlanarPose(sim.base().x, sim.base().y, sim.base().psi);
  Eigen::Vector3d from_B[2];
  for (remote::Side s : remote::kSides)
    from_B[remote::Index(s)] = X_WB.inverse() * sim.arm(s).X_WH.translation();
  const int n = static_cast<int>(seconds / sim.config().time_step_s);
  for (int i = 0; i < n; ++i) {
    const double f = std::min(1.0, (i + 1.0) / (0.7 * n));
    for (remote::Side s : remote::kSides) {
      const int k = remote::Index(s);
      Eigen::Isometry3d X_AH = Eigen::Isometry3d::Identity();
      X_AH.translation() = m.X_BA(s).inverse() * (from_B[k] + f * (target_B[k] - from_B[k]));
      remote::ArmCommand c;
      c.q = remote::ArmInverseKinematics(m.kinematics(s), X_AH, sim.arm(s).q_ref).q;
      c.grip = grip;
      sim.CommandArm(s, c);
    }
    sim.Step();
  }
}

void RemoteSimJammed(benchmark::State& state, void (*variant)(remote::RemoteSimConfig*)) {
  remote::RemoteSimConfig cfg = remote::LoadRemoteSimConfig(ConfigPath("remote_sim.yaml"));
  variant(&cfg);
  remote::RemoteSim sim(cfg);
  const Eigen::Isometry3d X_WB = PlanarPose(sim.base().x, sim.base().y, sim.base().psi);
  Eigen::Vector3d p_B[2];
  for (remote::Side s : remote::kSides) p_B[remote::Index(s)] = X_WB.inverse() * sim.arm(s).X_WH.translation();
  const Eigen::Vector3d mid = 0.5 * (p_B[0] + p_B[1]);
  for (Eigen::Vector3d& p : p_B) p -= 0.004 * (p - mid).normalized();  // 2 mm gap + 2 mm squeeze
  DriveHands(sim, p_B, 0.0, 1.0);
  DriveHands(sim, p_B, 1.0, 0.2);
  for (Eigen::Vector3d& p : p_B) p.z() += 0.05;
  DriveHands(sim, p_B, 1.0, 1.0);
  for (Eigen::Vector3d& p : p_B) p.x() -= 0.3;
  DriveHands(sim, p_B, 1.0, 1.0);
  for (Eigen::Vector3d& p : p_B) p.y() += 0.05;
  DriveHands(sim, p_B, 1.0, 1.0);
  const int box = sim.FindObject("box");
  TimedSteps(state, sim);
  state.counters["grasped"] =
      (sim.arm(remote::Side::kLeft).grasped == box) + (sim.arm(remote::Side::kRight).grasped == box);
  state.counters["slips"] = static_cast<double>(sim.slip_events());
  state.counters["robot_contacts"] = sim.robot_contact_points();
}
void Shipped(remote::RemoteSimConfig*) {}
void Hull(remote::RemoteSimConfig* c) { c->box_primitives = false; }
void Iterations20(remote::RemoteSimConfig* c) { c->solver_iterations = 20; }
BENCHMARK_CAPTURE(RemoteSimJammed, shipped, Shipped)->Unit(benchmark::kMicrosecond)->Name("RemoteSimJammed/shipped");
BENCHMARK_CAPTURE(RemoteSimJammed, hull, Hull)->Unit(benchmark::kMicrosecond)->Name("RemoteSimJammed/hull");
BENCHMARK_CAPTURE(RemoteSimJammed, iterations20, Iterations20)
    ->Unit(benchmark::kMicrosecond)
    ->Name("RemoteSimJammed/iterations20");


}  // namespace
}  // namespace tp

// ---- Passivity: one arm's channel, both ends, a stiff contact moved sinusoidally; the energies
// cross with a one-cycle delay (the cost does not depend on the delay).
void PassivityCycle(benchmark::State& state) {
  tp::tdpa::PeerEnergy peer_operator, peer_remote;
  tp::tdpa::Ledger operator_side, remote_side;
  const tp::tdpa::DriftConfig drift_config;
  tp::tdpa::Axes drift = tp::tdpa::Axes::Zero();
  const double dt = 0.001;
  int64_t seq = 0;
  int acted = 0;
  for (auto _ : state) {
    const double phase = 2 * M_PI * static_cast<double>(seq % 2000) / 2000.0;
    const tp::tdpa::Axes dx = tp::tdpa::Axes::Constant(1e-4 * std::cos(phase));
    const tp::tdpa::Axes f = tp::tdpa::Axes::Constant(50.0 * std::sin(phase) + 20.0);
    peer_operator.Receive(seq, remote_side.in.data());
    peer_remote.Receive(seq, operator_side.in.data());
    tp::tdpa::Axes rendered = -f, commanded = dx;
    acted += tp::tdpa::ImpedanceStep(peer_operator, dx, &rendered, &operator_side) != 0;
    acted += tp::tdpa::AdmittanceStep(peer_remote, drift_config, dt, f, &commanded, &drift,
                                  &remote_side) != 0;
    benchmark::DoNotOptimize(rendered.data());
    benchmark::DoNotOptimize(commanded.data());
    ++seq;
  }
  state.counters["acting_fraction"] = seq > 0 ? 0.5 * acted / static_cast<double>(seq) : 0;
}
BENCHMARK(PassivityCycle);

BENCHMARK_MAIN();
