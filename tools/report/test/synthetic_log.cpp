#include "tools/report/test/synthetic_log.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/runtime/node.hpp"

namespace tp::report::testing {

LogWriter::LogWriter(const std::string& path) : log_(std::make_unique<lcm::LogFile>(path, "w")) {
  if (!log_->good()) throw std::runtime_error("cannot create log " + path);
}

void LogWriter::WriteRaw(const std::string& channel, const std::vector<uint8_t>& bytes, int64_t timestamp) {
  lcm::LogEvent ev;
  ev.eventnum = 0;
  ev.timestamp = timestamp;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(bytes.size());
  ev.data = const_cast<uint8_t*>(bytes.data());
  if (log_->writeEvent(&ev) != 0) throw std::runtime_error("cannot write log event");
}

tracking_operator_t Torso(double t, const Eigen::Vector2d& p, double yaw) {
  tracking_operator_t m{};
  m.utime = Utime(t);
  m.p_WT[0] = p.x();
  m.p_WT[1] = p.y();
  m.p_WT[2] = 1.2;
  m.quat_WT[0] = std::cos(yaw / 2);
  m.quat_WT[3] = std::sin(yaw / 2);
  m.yaw = yaw;
  return m;
}

platform_state_t Platform(double t, double x, double y, double psi, double vx, double vy) {
  platform_state_t m{};
  m.utime = Utime(t);
  m.x = x;
  m.y = y;
  m.psi = psi;
  m.vx = vx;
  m.vy = vy;
  m.tracking_fused = true;
  return m;
}

platform_target_t Target(double t, double x, double y, double psi, int8_t strategy) {
  platform_target_t m{};
  m.utime = Utime(t);
  m.x = x;
  m.y = y;
  m.psi = psi;
  m.strategy = strategy;
  return m;
}

haptic_state_t Handle(double t, int8_t side, const Eigen::Vector3d& p_NE_N, const Eigen::Vector3d& p_WE_W,
                      double manipulability) {
  haptic_state_t m{};
  m.utime = Utime(t);
  m.side = side;
  for (int k = 0; k < 3; ++k) {
    m.p_NE_N[k] = p_NE_N[k];
    m.p_WE_W[k] = p_WE_W[k];
  }
  m.quat_WE[0] = 1;
  m.manipulability = manipulability;
  m.r_opt = 0.42;
  m.p_PN_P[0] = 0.2;
  m.p_PN_P[1] = side == haptic_state_t::LEFT ? -0.25 : 0.25;
  return m;
}

remote_state_t Remote(double t, const Eigen::Vector3d& hand_left, const Eigen::Vector3d& hand_right, bool grasp,
                      const Eigen::Vector3d& box) {
  remote_state_t m{};
  m.utime = Utime(t);
  m.sim_time_s = t;
  m.base_x = hand_left.x() - 0.5;
  m.base_y = 0.0;
  for (int k = 0; k < 3; ++k) {
    m.p_WH_left[k] = hand_left[k];
    m.p_WH_right[k] = hand_right[k];
  }
  m.grasp_left = m.grasp_right = grasp;
  remote_object_t o{};
  o.name = "box";
  for (int k = 0; k < 3; ++k) o.p[k] = box[k];
  o.quat[0] = 1;
  m.objects.push_back(o);
  m.num_objects = 1;
  return m;
}

heartbeat_t Heartbeat(double t, const std::string& process, int64_t seq) {
  heartbeat_t m{};
  m.utime = Utime(t);
  m.seq = seq;
  m.process = process;
  m.state = heartbeat_t::RUNNING;
  m.period_target_s = 0.004;
  m.period_p50_s = 0.004;
  m.period_p99_s = 0.005;
  m.period_p999_s = 0.008;
  m.period_max_s = 0.009;
  m.cycles = seq * 25;
  // Counters grow with time; the report must take the last heartbeat's values.
  m.overruns = seq >= 99 ? 3 : seq / 50;
  m.rx_rejected = seq >= 99 ? 2 : 0;
  m.rx_lost = seq >= 99 ? 1 : 0;
  return m;
}

wrench_t Wrench(double t, double in_J, double out_J, double dissipated_J, double drift_m) {
  wrench_t m{};
  m.utime = Utime(t);
  m.energy_in_J[0] = in_J;
  m.energy_out_J[0] = out_J;
  m.energy_dissipated_J[0] = dissipated_J;
  m.drift_m = drift_m;
  m.valid = true;
  return m;
}

ReferenceEnergy LeftArmEnergy(double t) {
  ReferenceEnergy e;
  e.op_in = 0.3 * t;
  e.op_out = 0.1 * t + (t >= 3.0 ? 1.0 : 0.0);
  e.op_dissipated = 0.05 * std::clamp(t - 4.0, 0.0, 2.0);
  e.rm_in = 0.1 * t;
  e.rm_out = 0.2 * t;
  e.rm_dissipated = 0.1 * std::clamp(t - 2.0, 0.0, 1.0);
  e.drift_m = (t >= 6.0 && t < 7.0) ? 0.02 : 0.005;
  return e;
}

namespace {

// The passivity ledgers of LeftArmEnergy (left) and of a controller that is off (right).
void SetEnergy(double t, haptic_state_t* left, haptic_state_t* right) {
  const ReferenceEnergy e = LeftArmEnergy(t);
  left->energy_in_J[0] = 0.2 * t;
  left->energy_in_J[4] = e.op_in - 0.2 * t;
  left->energy_out_J[0] = e.op_out;
  left->energy_dissipated_J[0] = e.op_dissipated;
  right->energy_in_J[0] = right->energy_out_J[0] = 0.2 * t;
}

}  // namespace

void WriteReferenceSession(const std::string& log_path, uint32_t seed) {
  LogWriter log(log_path);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.001);
  // Events are written in time order of all streams (as a logger would receive them).
  struct Event {
    double t;
    std::function<void()> write;
  };
  std::vector<Event> events;
  const auto left_W = [](double t) { return Eigen::Vector3d(0.1 * t, 0.3, 1.0); };
  const auto right_W = [](double t) { return Eigen::Vector3d(0.2 * t, -0.3, 1.0); };

  for (int k = 0; k <= 600; ++k) {  // torso, 60 Hz
    const double t = k / 60.0;
    const double x = -1.0 + 0.25 * std::clamp(t - 1.0, 0.0, 8.0);
    const Eigen::Vector2d p(x + noise(rng), noise(rng));
    events.push_back({t, [&log, t, p] { log.Write(channels::kTrackingOperator, Torso(t, p, 0.0), Utime(t)); }});
  }
  for (int k = 0; k <= 1000; ++k) {  // haptic states and platform, 100 Hz
    const double t = k / 100.0;
    const double r_left = (t >= 2.0 && t < 4.5) ? 0.68 : 0.42;
    const double z_right = (t >= 4.0 && t < 6.0) ? 0.29 : 0.0;
    const double m_left = 0.10 + 0.02 * t;
    const double m_right = (t >= 4.0 && t < 5.0) ? 0.05 : 0.25;
    const Eigen::Vector3d pl(r_left * std::cos(0.3), r_left * std::sin(0.3), 0.0);
    const Eigen::Vector3d pr(0.42, 0.0, z_right);
    const double vx = 0.4 * std::sin(M_PI * t / 10.0);
    const double x = -1.5 + 0.4 * 10.0 / M_PI * (1.0 - std::cos(M_PI * t / 10.0));
    events.push_back({t, [&, t, pl, pr, m_left, m_right, x, vx] {
                        haptic_state_t left = Handle(t, 0, pl, left_W(t), m_left);
                        haptic_state_t right = Handle(t, 1, pr, right_W(t), m_right);
                        SetEnergy(t, &left, &right);
                        log.Write(channels::HapticState("LEFT"), left, Utime(t));
                        log.Write(channels::HapticState("RIGHT"), right, Utime(t));
                        log.Write(channels::kPlatformState, Platform(t, x, 0.0, 0.0, vx, 0.0), Utime(t));
                        log.Write(channels::kPlatformTarget,
                                  Target(t, x + 0.01, 0.0, 0.0, platform_target_t::ARM_WORKSPACE), Utime(t));
                      }});
  }
  for (int k = 0; k < 500; ++k) {  // remote, 50 Hz, 3 ms after the arm samples
    const double t = k / 50.0 + Reference::kRemoteWrenchPhase_s;
    const Eigen::Vector3d hl = left_W(t) + Eigen::Vector3d(0.03, 0.04, 0.0);
    const Eigen::Vector3d hr = right_W(t - 0.1);
    double z = 0.1;
    if (t >= 1.0 && t < 2.0) z = 0.1 + 0.7 * (t - 1.0);
    if (t >= 2.0 && t < 7.0) z = 0.8;
    if (t >= 7.0) z = std::max(0.1, 0.8 - 0.5 * 9.81 * (t - 7.0) * (t - 7.0));
    const bool grasp = t >= 0.9 && t < 7.0;
    events.push_back({t, [&log, t, hl, hr, grasp, z] {
                        log.Write(channels::kRemoteState, Remote(t, hl, hr, grasp, Eigen::Vector3d(0, 1, z)),
                                  Utime(t));
                        const ReferenceEnergy e = LeftArmEnergy(t);
                        log.Write(channels::RemoteWrench("LEFT"),
                                  Wrench(t, e.rm_in, e.rm_out, e.rm_dissipated, e.drift_m), Utime(t));
                        log.Write(channels::RemoteWrench("RIGHT"), Wrench(t, 0, 0, 0, 0), Utime(t));
                      }});
  }
  for (int k = 0; k <= 99; ++k) {  // heartbeats, 10 Hz
    const double t = k / 10.0 + 0.001;
    events.push_back({t, [&log, t, k] {
                        log.Write(channels::kHeartbeat, Heartbeat(t, "tp-platform", k), Utime(t));
                        log.Write(channels::kHeartbeat, Heartbeat(t, "tp-haptic-arm-left", k), Utime(t));
                      }});
  }
  // Bad messages, each must be rejected and counted.
  events.push_back({5.0005, [&log] {
                      tracking_operator_t bad = Torso(5.0005, {0.0, 0.0}, 0.0);
                      bad.p_WT[0] = NAN;
                      log.Write(channels::kTrackingOperator, bad, Utime(5.0005));
                      log.Write(channels::HapticState("RIGHT"),
                                Handle(5.0005, 0, Eigen::Vector3d(0.42, 0, 0.0), Eigen::Vector3d(5, 5, 5), 9.0),
                                Utime(5.0005));
                      log.WriteRaw(channels::kRemoteState, std::vector<uint8_t>(12, 0xab), Utime(5.0005));
                    }});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  for (auto& e : events) e.write();
}

void WriteCircleWalk(const std::string& log_path, double r, double speed, double noise_m, uint32_t seed) {
  LogWriter log(log_path);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  const double period = 2 * M_PI * r / speed;
  const int n = static_cast<int>(std::ceil(period * 60.0));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(k / 60.0, period);
    const double a = 2 * M_PI * t / period;
    const Eigen::Vector2d p(r * std::cos(a) + noise(rng), r * std::sin(a) + noise(rng));
    log.Write(channels::kTrackingOperator, Torso(t, p, a + M_PI / 2), Utime(t));
  }
}

}  // namespace tp::report::testing
