#include "tools/report/session.hpp"

#include "common/runtime/log_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>
#include <yaml-cpp/yaml.h>

#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"

namespace tp::report {
namespace fs = std::filesystem;

namespace {

constexpr double kMaxPosition_m = 100.0;  // anything farther from W's origin is garbage
constexpr double kMaxSpeed_mps = 20.0;

bool InBox(const double (&p)[3], double limit = kMaxPosition_m) {
  return AllFinite(p) && std::fabs(p[0]) <= limit && std::fabs(p[1]) <= limit &&
         std::fabs(p[2]) <= limit;
}

bool UnitQuaternion(const double (&q)[4]) {
  if (!AllFinite(q)) return false;
  const double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  return std::fabs(n - 1.0) < 0.05;
}

double YawOfWxyz(const double (&q)[4]) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

double Seconds(int64_t utime, int64_t start_utime) { return (utime - start_utime) * 1e-6; }

Eigen::Vector3d V3(const double (&p)[3]) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// Cumulative passivity energies: finite, >= 0 and below an implausible bound [J].
bool ValidEnergies(const double (&e)[6]) {
  for (double x : e)
    if (!std::isfinite(x) || x < 0 || x > 1e9) return false;
  return true;
}

double Sum(const double (&e)[6]) {
  double s = 0;
  for (double x : e) s += x;
  return s;
}

template <class T>
void SortByTime(std::vector<T>* v) {
  std::stable_sort(v->begin(), v->end(), [](const T& a, const T& b) { return a.t < b.t; });
}

}  // namespace

std::string ValidateTrackingOperator(const tracking_operator_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (m.stale) return "torso stale (frozen pose)";
  if (!InBox(m.p_WT)) return "torso position not finite or out of range";
  if (!std::isfinite(m.yaw)) return "yaw not finite";
  return "";
}

std::string ValidatePlatformState(const platform_state_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (!AllFinite({m.x, m.y, m.psi, m.vx, m.vy, m.psi_dot})) return "pose or velocity not finite";
  if (std::fabs(m.x) > kMaxPosition_m || std::fabs(m.y) > kMaxPosition_m) return "pose out of range";
  if (std::hypot(m.vx, m.vy) > kMaxSpeed_mps) return "velocity out of range";
  return "";
}

std::string ValidatePlatformTarget(const platform_target_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (!AllFinite({m.x, m.y, m.psi})) return "target pose not finite";
  if (std::fabs(m.x) > kMaxPosition_m || std::fabs(m.y) > kMaxPosition_m) return "target out of range";
  if (m.strategy != platform_target_t::MANIPULABILITY && m.strategy != platform_target_t::ARM_WORKSPACE)
    return "unknown strategy " + std::to_string(m.strategy);
  return "";
}

std::string ValidateHapticState(const haptic_state_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (m.side != haptic_state_t::LEFT && m.side != haptic_state_t::RIGHT) return "side not 0 or 1";
  if (!InBox(m.p_NE_N, 5.0)) return "p_NE_N not finite or out of range";
  if (!InBox(m.p_WE_W)) return "p_WE_W not finite or out of range";
  if (!InBox(m.p_PN_P, 5.0)) return "p_PN_P not finite or out of range";
  if (!std::isfinite(m.manipulability) || m.manipulability < 0 || m.manipulability > 100)
    return "manipulability not finite or out of [0, 100] m/s";
  if (!std::isfinite(m.r_opt) || m.r_opt < 0 || m.r_opt > 5) return "r_opt out of range";
  if (!ValidEnergies(m.energy_in_J) || !ValidEnergies(m.energy_out_J) || !ValidEnergies(m.energy_dissipated_J))
    return "passivity energies not finite or negative";
  return "";
}

std::string ValidateWrench(const wrench_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (!AllFinite(m.force) || !AllFinite(m.torque)) return "wrench not finite";
  if (!ValidEnergies(m.energy_in_J) || !ValidEnergies(m.energy_out_J) || !ValidEnergies(m.energy_dissipated_J))
    return "passivity energies not finite or negative";
  if (!std::isfinite(m.drift_m) || m.drift_m < 0 || m.drift_m > kMaxPosition_m) return "drift_m out of range";
  return "";
}

// Joint values of an arm: finite and within a bound no joint of ours reaches [rad or m].
bool ValidJoints(const double (&q)[7]) {
  if (!AllFinite(q)) return false;
  for (double x : q)
    if (std::fabs(x) > 100.0) return false;
  return true;
}

std::string ValidateArmCommand(const remote_arm_command_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (!ValidJoints(m.q) || !AllFinite(m.qd)) return "joint references not finite or out of range";
  if (!std::isfinite(m.grip) || m.grip < 0 || m.grip > 1) return "grip not in [0, 1]";
  return "";
}

std::string ValidateTruth(const master_sim_truth_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (m.phase < master_sim_truth_t::SETTLING || m.phase > master_sim_truth_t::DONE) return "unknown phase";
  if (!std::isfinite(m.walk_own_time_s) || m.walk_own_time_s < 0 || m.walk_own_time_s > 1e5)
    return "walk_own_time_s not finite or out of range";
  return "";
}

std::string ValidateRemoteState(const remote_state_t& m) {
  if (m.utime <= 0) return "utime not set";
  if (!std::isfinite(m.sim_time_s)) return "sim_time_s not finite";
  if (!ValidJoints(m.q_left) || !ValidJoints(m.q_right)) return "joint positions not finite or out of range";
  if (!AllFinite(m.wrench_left) || !AllFinite(m.wrench_right)) return "wrench not finite";
  if (!AllFinite({m.base_x, m.base_y, m.base_psi})) return "base pose not finite";
  if (std::fabs(m.base_x) > kMaxPosition_m || std::fabs(m.base_y) > kMaxPosition_m)
    return "base pose out of range";
  if (!InBox(m.p_WH_left) || !InBox(m.p_WH_right)) return "hand position not finite or out of range";
  if (m.num_objects < 0 || m.num_objects > 10000 ||
      static_cast<size_t>(m.num_objects) != m.objects.size())
    return "num_objects inconsistent";
  for (const auto& o : m.objects) {
    if (!InBox(o.p) || !UnitQuaternion(o.quat)) return "object '" + o.name + "' pose invalid";
  }
  return "";
}

std::string ValidateHeartbeat(const heartbeat_t& m) {
  if (m.process.empty()) return "empty process name";
  if (!AllFinite({m.period_target_s, m.period_p50_s, m.period_p99_s, m.period_p999_s, m.period_max_s,
                  m.jitter_p99_s, m.compute_p50_s, m.compute_max_s}))
    return "loop statistics not finite";
  if (m.cycles < 0 || m.overruns < 0 || m.rx_rejected < 0 || m.rx_lost < 0) return "negative counter";
  return "";
}

TorsoSample ToSample(const tracking_operator_t& m, int64_t start_utime) {
  return TorsoSample{Seconds(m.utime, start_utime), V3(m.p_WT), m.yaw};
}

PlatformSample ToSample(const platform_state_t& m, int64_t start_utime) {
  return PlatformSample{Seconds(m.utime, start_utime), m.x, m.y, m.psi, m.vx, m.vy,
                        m.tracking_fused != 0, m.psi_dot, m.flags};
}

TargetSample ToSample(const platform_target_t& m, int64_t start_utime) {
  return TargetSample{Seconds(m.utime, start_utime), m.x, m.y, m.psi, m.strategy};
}

HandleSample ToSample(const haptic_state_t& m, int64_t start_utime) {
  HandleSample s;
  s.t = Seconds(m.utime, start_utime);
  s.p_NE_N = V3(m.p_NE_N);
  s.p_WE_W = V3(m.p_WE_W);
  s.p_PN_P = V3(m.p_PN_P);
  s.manipulability = m.manipulability;
  s.r_opt = m.r_opt;
  s.flags = m.flags;
  return s;
}

RemoteSample ToSample(const remote_state_t& m, int64_t start_utime) {
  RemoteSample s;
  s.t = Seconds(m.utime, start_utime);
  s.sim_time_s = m.sim_time_s;
  s.base_x = m.base_x;
  s.base_y = m.base_y;
  s.base_psi = m.base_psi;
  s.p_WH = {V3(m.p_WH_left), V3(m.p_WH_right)};
  s.f_W = {Eigen::Vector3d(m.wrench_left[0], m.wrench_left[1], m.wrench_left[2]),
           Eigen::Vector3d(m.wrench_right[0], m.wrench_right[1], m.wrench_right[2])};
  s.q = {Eigen::Map<const JointVector>(m.q_left), Eigen::Map<const JointVector>(m.q_right)};
  s.grasp = {m.grasp_left != 0, m.grasp_right != 0};
  s.objects.reserve(m.objects.size());
  for (const auto& o : m.objects) s.objects.push_back(ObjectPose{o.name, V3(o.p), YawOfWxyz(o.quat)});
  return s;
}

ArmCommandSample ToSample(const remote_arm_command_t& m, int64_t start_utime) {
  return ArmCommandSample{Seconds(m.utime, start_utime), Eigen::Map<const JointVector>(m.q), m.grip,
                          m.enable != 0};
}

TruthSample ToSample(const master_sim_truth_t& m, int64_t start_utime) {
  return TruthSample{Seconds(m.utime, start_utime), m.phase, m.walk_own_time_s,
                     (m.flags & master_sim_truth_t::FLAG_WAITING) != 0};
}

EnergySample ToEnergySample(const haptic_state_t& m, int64_t start_utime) {
  return EnergySample{Seconds(m.utime, start_utime), Sum(m.energy_in_J), Sum(m.energy_out_J),
                      Sum(m.energy_dissipated_J), 0.0};
}

EnergySample ToEnergySample(const wrench_t& m, int64_t start_utime) {
  return EnergySample{Seconds(m.utime, start_utime), Sum(m.energy_in_J), Sum(m.energy_out_J),
                      Sum(m.energy_dissipated_J), m.drift_m};
}

std::string FindLogFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return path;
  if (!fs::is_directory(path, ec))
    throw std::runtime_error("'" + path + "' is neither a session folder nor an LCM log file");
  if (fs::is_regular_file(fs::path(path) / "log.lcm", ec)) return (fs::path(path) / "log.lcm").string();
  std::vector<std::string> logs;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".lcm") logs.push_back(e.path().string());
  }
  if (logs.empty())
    throw std::runtime_error("session folder '" + path + "' holds no *.lcm log (record one with tp-log record)");
  if (logs.size() > 1)
    throw std::runtime_error("session folder '" + path + "' holds " + std::to_string(logs.size()) +
                             " *.lcm logs; name the one to evaluate");
  return logs.front();
}

namespace {

// Decodes one event of type Msg, validates it and hands it to `use`; counts the outcome.
template <class Msg>
void Decode(const lcm::LogEvent& ev, const Validator<Msg>& validate, ChannelCount* count,
            const std::function<void(const Msg&)>& use) {
  Msg m;
  const std::string reason = DecodeAndValidate(ev.data, ev.datalen, validate, &m);
  if (!reason.empty()) {
    ++count->rejected;
    count->last_reject_reason = reason;
    return;
  }
  ++count->accepted;
  use(m);
}

void ReadManifest(const std::string& folder, Session* s) {
  const fs::path manifest = fs::path(folder) / "manifest.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return;
  try {
    const YAML::Node root = YAML::LoadFile(manifest.string());
    // The manifest belongs to tp-log; read only the two keys this tool can use, if present.
    for (const char* key : {"strategy", "scenario"}) {
      const YAML::Node n = root[key];
      if (!n || !n.IsScalar()) continue;
      (std::string(key) == "strategy" ? s->manifest_strategy : s->manifest_scenario) = n.Scalar();
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(manifest.string() + ": not readable YAML: " + e.what());
  }
}

}  // namespace

namespace {

// Decodes one event of a channel this reader knows into `s` (others are skipped).
void DecodeEvent(const lcm::LogEvent& ev, Session& s) {
  static const std::string left = channels::HapticState("LEFT"), right = channels::HapticState("RIGHT");
  static const std::string wrench_left = channels::RemoteWrench("LEFT"), wrench_right = channels::RemoteWrench("RIGHT");
  static const std::string arm_left = channels::RemoteArmCommand("LEFT"), arm_right = channels::RemoteArmCommand("RIGHT");
  const int64_t t0 = s.start_utime;
  const std::string& ch = ev.channel;
  if (ch == channels::kTrackingOperator) {
    Decode<tracking_operator_t>(ev, ValidateTrackingOperator, &s.channels[ch],
        [&](const tracking_operator_t& m) { s.torso.push_back(ToSample(m, t0)); });
  } else if (ch == channels::kPlatformState) {
    Decode<platform_state_t>(ev, ValidatePlatformState, &s.channels[ch],
        [&](const platform_state_t& m) { s.platform.push_back(ToSample(m, t0)); });
  } else if (ch == channels::kPlatformTarget) {
    Decode<platform_target_t>(ev, ValidatePlatformTarget, &s.channels[ch],
        [&](const platform_target_t& m) { s.target.push_back(ToSample(m, t0)); });
  } else if (ch == left || ch == right) {
    const int arm = ch == left ? kLeft : kRight;
    Decode<haptic_state_t>(ev,
        [arm](const haptic_state_t& m) {
          std::string reason = ValidateHapticState(m);
          // A right-arm state on the left channel is a wiring error.
          if (reason.empty() && m.side != arm) reason = "side field does not match the channel";
          return reason;
        },
        &s.channels[ch], [&](const haptic_state_t& m) {
          s.handle[arm].push_back(ToSample(m, t0));
          s.operator_energy[arm].push_back(ToEnergySample(m, t0));
        });
  } else if (ch == wrench_left || ch == wrench_right) {
    const int arm = ch == wrench_left ? kLeft : kRight;
    Decode<wrench_t>(ev, ValidateWrench, &s.channels[ch],
        [&](const wrench_t& m) { s.remote_energy[arm].push_back(ToEnergySample(m, t0)); });
  } else if (ch == arm_left || ch == arm_right) {
    const int arm = ch == arm_left ? kLeft : kRight;
    Decode<remote_arm_command_t>(ev, ValidateArmCommand, &s.channels[ch],
        [&](const remote_arm_command_t& m) { s.arm_command[arm].push_back(ToSample(m, t0)); });
  } else if (ch == channels::kMasterSimTruth) {
    Decode<master_sim_truth_t>(ev, ValidateTruth, &s.channels[ch],
        [&](const master_sim_truth_t& m) { s.truth.push_back(ToSample(m, t0)); });
  } else if (ch == channels::kRemoteState) {
    Decode<remote_state_t>(ev, ValidateRemoteState, &s.channels[ch],
        [&](const remote_state_t& m) { s.remote.push_back(ToSample(m, t0)); });
  } else if (ch == channels::kHeartbeat) {
    Decode<heartbeat_t>(ev, ValidateHeartbeat, &s.channels[ch],
        [&](const heartbeat_t& m) { s.last_heartbeat[m.process] = m; });
  }
}

// Every channel this reader decodes, with zero counts until its first message.
void ListChannels(Session& s) {
  for (const char* c : {channels::kTrackingOperator, channels::kPlatformState, channels::kPlatformTarget,
                        channels::kRemoteState, channels::kHeartbeat, channels::kMasterSimTruth})
    s.channels[c];
  for (const char* side : {"LEFT", "RIGHT"}) {
    s.channels[channels::HapticState(side)];
    s.channels[channels::RemoteWrench(side)];
    s.channels[channels::RemoteArmCommand(side)];
  }
}

void SortStreams(Session& s) {
  SortByTime(&s.torso);
  SortByTime(&s.platform);
  SortByTime(&s.target);
  SortByTime(&s.remote);
  SortByTime(&s.truth);
  for (int arm : {kLeft, kRight}) {
    SortByTime(&s.arm_command[arm]);
    SortByTime(&s.handle[arm]);
    SortByTime(&s.operator_energy[arm]);
    SortByTime(&s.remote_energy[arm]);
  }
}

// Decodes every event of one log file into s; returns true when the file ends in a torn event.
bool ReadPart(const std::string& part, Session* s, int64_t* last_timestamp) {
  std::error_code ec;
  const auto file_size = fs::file_size(part, ec);
  lcm::LogFile log(part, "r");
  if (!log.good()) throw std::runtime_error("cannot open LCM log '" + part + "'");
  long end_of_last_event = 0;  // file offset after the last complete event
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (FILE* f = log.getFilePtr()) end_of_last_event = std::ftell(f);
    if (s->events == 0) s->start_utime = ev->timestamp;
    *last_timestamp = ev->timestamp;
    ++s->events;
    DecodeEvent(*ev, *s);
  }
  return !ec && end_of_last_event >= 0 && static_cast<uintmax_t>(end_of_last_event) < file_size;
}

}  // namespace

Session LoadSession(const std::string& path) {
  Session s;
  s.log_path = FindLogFile(path);
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    s.folder = path;
    ReadManifest(path, &s);
  }
  ListChannels(s);
  int64_t last_timestamp = 0;
  // A log in parts (tp-log record --split-mb) only when a session folder was given.
  const LogParts parts = fs::is_directory(path, ec) ? FindLogParts(s.log_path) : LogParts{s.log_path};
  for (const std::string& part : parts) s.truncated = ReadPart(part, &s, &last_timestamp) || s.truncated;
  if (s.events == 0) throw std::runtime_error("LCM log '" + s.log_path + "' holds no event");
  s.log_duration_s = (last_timestamp - s.start_utime) * 1e-6;
  SortStreams(s);
  return s;
}

}  // namespace tp::report
