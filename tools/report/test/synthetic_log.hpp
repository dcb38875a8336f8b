#pragma once
// Synthetic LCM logs whose report is known analytically (for tp-report's tests).
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <lcm/lcm-cpp.hpp>

#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/platform_target_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/tracking_operator_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::report::testing {

// utime of t = 0 in every synthetic log.
inline constexpr int64_t kStartUtime = 1'700'000'000'000'000;
inline int64_t Utime(double t) { return kStartUtime + static_cast<int64_t>(std::llround(t * 1e6)); }

// Writes events with lcm::LogFile (the format tp-log and lcm-logger write).
class LogWriter {
 public:
  explicit LogWriter(const std::string& path);
  template <class Msg>
  void Write(const std::string& channel, const Msg& msg, int64_t timestamp) {
    std::vector<uint8_t> buf(msg.getEncodedSize());
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    WriteRaw(channel, buf, timestamp);
  }
  void WriteRaw(const std::string& channel, const std::vector<uint8_t>& bytes, int64_t timestamp);

 private:
  std::unique_ptr<lcm::LogFile> log_;
};

tracking_operator_t Torso(double t, const Eigen::Vector2d& p, double yaw);
platform_state_t Platform(double t, double x, double y, double psi, double vx, double vy);
platform_target_t Target(double t, double x, double y, double psi, int8_t strategy);
haptic_state_t Handle(double t, int8_t side, const Eigen::Vector3d& p_NE_N, const Eigen::Vector3d& p_WE_W,
                      double manipulability);
remote_state_t Remote(double t, const Eigen::Vector3d& hand_left, const Eigen::Vector3d& hand_right,
                      bool grasp, const Eigen::Vector3d& box);
heartbeat_t Heartbeat(double t, const std::string& process, int64_t seq);
// A remote wrench with the passivity ledger summed on axis 0 (in, out, dissipated [J]), drift [m].
wrench_t Wrench(double t, double in_J, double out_J, double dissipated_J, double drift_m);

// The passivity ledgers of the reference session (cumulative sums [J], t in seconds).
// Left arm, passivity on: operator side (100 Hz with the haptic states) in = 0.3 t (0.2 t on axis
// x, 0.1 t on rotation y: the report sums the axes), out = 0.1 t + 1 J from t = 3 s on (a burst the
// channel had not been given), dissipated = 0.05 (t - 4) clamped to [0, 0.1]; remote side (50 Hz
// with the remote states, 3 ms later) in = 0.1 t, out = 0.2 t, dissipated = 0.1 clamp(t - 2, 0, 1),
// drift 0.02 m in [6, 7) s, else 0.005 m. Right arm, passivity off: operator in = out = 0.2 t,
// remote in = out = 0, nothing dissipated, no drift.
struct ReferenceEnergy {
  double op_in, op_out, op_dissipated, rm_in, rm_out, rm_dissipated, drift_m;
};
ReferenceEnergy LeftArmEnergy(double t);

// The reference session (10 s) and what its report must say.
//  - operator: stands at (-1, 0) until 1 s, walks +x at 0.25 m/s to (1, 0) (8 s), stands until 10 s;
//    60 Hz with 1 mm Gaussian noise on x and y (fixed seed)
//  - left handle: r = 0.68 m (1 cm inside r_max = 0.69) for t in [2, 4.5), else r = 0.42 m;
//    right handle: z = 0.29 m (1 cm below z_max = 0.3) for t in [4, 6), else z = 0; 100 Hz
//    (default workspace model, see ArmWorkspace)
//  - manipulability: left ramps 0.10 -> 0.30 m/s linearly over 10 s; right 0.25 m/s, 0.05 in [4, 5)
//  - handles in W: left (0.1 t, 0.3, 1.0), right (0.2 t, -0.3, 1.0)
//  - remote hands (50 Hz, phase +3 ms): left = left handle + (0.03, 0.04, 0) -> error 0.05 m;
//    right = right handle 0.1 s ago -> error 0.2 m/s * 0.1 s = 0.02 m
//  - platform (100 Hz): vx = 0.4 sin(pi t / 10) -> max speed 0.4 m/s, distance 8 / pi m
//  - PLATFORM_TARGET strategy ARM_WORKSPACE
//  - box "box" at (0, 1), rests at z = 0.1; lifted to 0.8 during [1, 2] with both hands grasping;
//    released at 7 s and falls freely -> below 0.12 m (rest + 2 cm) at 7 + sqrt(2 * 0.68 / 9.81) s
//    with no hand grasping it, 1.4 m from the goal (1, 0): dropped
//  - heartbeats of tp-platform and tp-haptic-arm-left at 10 Hz; the last ones have overruns 3,
//    rx_rejected 2, rx_lost 1, period p50 4 ms, p99 5 ms, max 9 ms (tp-platform)
//  - bad messages: one NaN torso, one left-arm state on the right channel, one truncated remote state
struct Reference {
  static constexpr double kDistance_m = 2.0;
  static constexpr double kDuration_s = 8.0;
  static constexpr double kSpeed_mps = 0.25;
  static constexpr double kManipMinLeft = 0.10, kManipMeanLeft = 0.20;
  static constexpr double kManipMinRight = 0.05, kManipMeanRight = 0.23;  // (9 * 0.25 + 0.05) / 10
  static constexpr double kLimitLeft = 0.25, kLimitRight = 0.2, kLimitEither = 0.4;
  static constexpr double kHandErrorLeft_m = 0.05, kHandErrorRight_m = 0.02;
  static constexpr double kPlatformSpeedMax_mps = 0.4;
  static constexpr double kDropTime_s = 7.0917;  // 7 + 0.9 / 9.81: its fall passes fall_speed_mps
  static constexpr double kRemoteWrenchPhase_s = 0.003;  // remote samples at k / 50 + 3 ms
};
void WriteReferenceSession(const std::string& log_path, uint32_t seed = 7);

// A log with only the operator walking a circle of radius r about (cx, cy) at `speed`, once round,
// at 60 Hz with noise_m Gaussian noise.
void WriteCircleWalk(const std::string& log_path, double r, double speed, double noise_m, uint32_t seed);

}  // namespace tp::report::testing
