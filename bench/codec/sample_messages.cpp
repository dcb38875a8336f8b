#include "bench/codec/sample_messages.hpp"

#include <cmath>
#include <random>

namespace tp::bench {
namespace {

// Deterministic source of plausible values.
class Values {
 public:
  explicit Values(uint64_t seed) : rng_(seed) {}
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int32_t Int(int32_t lo, int32_t hi) { return std::uniform_int_distribution<int32_t>(lo, hi)(rng_); }
  template <size_t N>
  void Fill(double (&a)[N], double lo, double hi) {
    for (auto& v : a) v = Uniform(lo, hi);
  }
  // Unit quaternion (w, x, y, z).
  void Quaternion(double (&q)[4]) {
    double n = 0;
    for (auto& v : q) {
      v = Uniform(-1, 1);
      n += v * v;
    }
    n = std::sqrt(n);
    for (auto& v : q) v /= n;
  }
  // A planar pose in the 5 m x 5 m room, and a walking-speed planar velocity.
  void Pose2(double* x, double* y, double* psi) {
    *x = Uniform(-2.5, 2.5);
    *y = Uniform(-2.5, 2.5);
    *psi = Uniform(-M_PI, M_PI);
  }
  void Twist2(double* vx, double* vy, double* psi_dot) {
    *vx = Uniform(-0.5, 0.5);
    *vy = Uniform(-0.5, 0.5);
    *psi_dot = Uniform(-0.5, 0.5);
  }
  void Stamp(int64_t* utime, int64_t* seq) {
    *utime = 1700000000000000 + Int(0, 1000000);
    *seq = Int(0, 1000000);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace

void FillRealistic(can_frame_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->id = 0x181 + v.Int(0, 3);  // a wheel module's status frame
  m->extended = false;
  m->rtr = false;
  m->dlc = 8;
  for (auto& b : m->data) b = static_cast<uint8_t>(v.Int(0, 255));
}

void FillRealistic(estop_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->instance = m->utime - 1000;
  m->source = "operator";
  m->kind = estop_t::STATE;
  m->engaged = false;
  m->release_count = 1;
  m->enable_count = 1;
  m->period_s = 0.05;
  m->reason = "operator request";
}

void FillRealistic(haptic_command_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Fill(m->q_ref, -1.5, 1.5);
  v.Fill(m->qd_ref, -0.5, 0.5);
  m->enable = true;
}

void FillRealistic(haptic_sensor_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  for (auto& e : m->encoder) e = v.Int(-200000, 200000);
  v.Fill(m->q, -1.5, 1.5);
  v.Fill(m->qd, -0.5, 0.5);
  v.Fill(m->ft_force, -20, 20);
  v.Fill(m->ft_torque, -2, 2);
  m->grip = v.Uniform(0, 1);
  m->ft_saturated = false;
  m->fault = 0;
}

void FillRealistic(haptic_state_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->side = haptic_state_t::RIGHT;
  v.Fill(m->q, -1.5, 1.5);
  v.Fill(m->p_NE_N, -0.6, 0.6);
  v.Fill(m->euler_NE, -1, 1);
  v.Fill(m->v_NE_N, -0.5, 0.5);
  v.Fill(m->p_WE_W, -2.5, 2.5);
  v.Quaternion(m->quat_WE);
  v.Fill(m->v_WE_W, -0.5, 0.5);
  v.Fill(m->w_WE_W, -1, 1);
  v.Fill(m->p_WE_ref_W, -2.5, 2.5);
  v.Fill(m->f_operator_W, -20, 20);
  v.Fill(m->f_environment_W, -20, 20);
  m->manipulability = v.Uniform(0.1, 1.0);
  m->q2 = v.Uniform(-1.5, 1.5);
  m->q3 = v.Uniform(-1.5, 1.5);
  m->r_opt = 0.42;
  m->p_PN_P[0] = 0.6;
  m->p_PN_P[1] = 0.25;
  m->p_PN_P[2] = 1.0;
  v.Fill(m->p_PE_P, -0.6, 0.6);
  m->grip = v.Uniform(0, 1);
  m->flags = 0;
}

void FillRealistic(heartbeat_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->process = "tp-haptic-arm-left";
  m->state = heartbeat_t::RUNNING;
  m->status = "";
  m->period_target_s = 0.001;
  m->period_p50_s = 0.001 + v.Uniform(-2e-6, 2e-6);
  m->period_p99_s = 0.001 + v.Uniform(2e-5, 6e-5);
  m->period_p999_s = 0.001 + v.Uniform(6e-5, 2e-4);
  m->period_max_s = 0.001 + v.Uniform(2e-4, 8e-4);
  m->jitter_p99_s = v.Uniform(2e-5, 6e-5);
  m->compute_p50_s = v.Uniform(5e-6, 2e-5);
  m->compute_max_s = v.Uniform(5e-5, 2e-4);
  m->cycles = v.Int(0, 1000000000);
  m->overruns = v.Int(0, 10);
  m->consecutive_overruns = 0;
  m->rx_messages = v.Int(0, 1000000000);
  m->rx_rejected = v.Int(0, 10);
  m->rx_lost = v.Int(0, 100);
  m->rx_stale_events = v.Int(0, 3);
  m->flags = 0;
}

void FillRealistic(platform_state_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Pose2(&m->x, &m->y, &m->psi);
  v.Twist2(&m->vx, &m->vy, &m->psi_dot);
  v.Twist2(&m->cmd_vx, &m->cmd_vy, &m->cmd_psi_dot);
  v.Fill(m->wheel_angle, -M_PI, M_PI);
  v.Fill(m->wheel_speed, -0.8, 0.8);
  v.Fill(m->wheel_angle_cmd, -M_PI, M_PI);
  v.Fill(m->wheel_speed_cmd, -0.8, 0.8);
  m->tracking_fused = true;
  m->flags = 0;
}

void FillRealistic(platform_target_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->x_rel = v.Uniform(-0.2, 0.2);
  m->y_rel = v.Uniform(-0.2, 0.2);
  m->psi_rel = v.Uniform(-0.3, 0.3);
  v.Pose2(&m->x, &m->y, &m->psi);
  v.Fill(m->p_PL_eff, -0.6, 0.6);
  v.Fill(m->p_PR_eff, -0.6, 0.6);
  m->n_opt = v.Uniform(0.3, 0.6);
  m->strategy = platform_target_t::MANIPULABILITY;
  m->flags = 0;
}

void FillRealistic(remote_arm_command_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Fill(m->q, -1.5, 1.5);
  v.Fill(m->qd, -0.5, 0.5);
  m->grip = v.Uniform(0, 1);
  m->enable = true;
}

void FillRealistic(remote_base_command_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Twist2(&m->vx, &m->vy, &m->psi_dot);
  v.Pose2(&m->x_ref, &m->y_ref, &m->psi_ref);
  m->enable = true;
}

void FillRealistic(remote_state_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->sim_time_s = v.Uniform(0, 600);
  v.Pose2(&m->base_x, &m->base_y, &m->base_psi);
  v.Twist2(&m->base_vx, &m->base_vy, &m->base_psi_dot);
  v.Fill(m->q_left, -1.5, 1.5);
  v.Fill(m->qd_left, -0.5, 0.5);
  v.Fill(m->q_right, -1.5, 1.5);
  v.Fill(m->qd_right, -0.5, 0.5);
  v.Fill(m->p_WH_left, -2.5, 2.5);
  v.Fill(m->p_WH_right, -2.5, 2.5);
  v.Fill(m->wrench_left, -20, 20);
  v.Fill(m->wrench_right, -20, 20);
  m->grasp_left = false;
  m->grasp_right = true;
  static const char* const kNames[kRemoteObjects] = {"table", "box_red", "box_blue",
                                                     "cylinder", "shelf", "door"};
  m->num_objects = kRemoteObjects;
  m->objects.resize(kRemoteObjects);
  for (int i = 0; i < kRemoteObjects; ++i) {
    m->objects[i].name = kNames[i];
    v.Fill(m->objects[i].p, -2.5, 2.5);
    v.Quaternion(m->objects[i].quat);
  }
  m->flags = 0;
}

void FillRealistic(tracking_bodies_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  m->frame = v.Int(0, 1000000);
  m->tracker_time_s = v.Uniform(0, 86400);
  static const char* const kRoles[kTrackedBodies] = {"operator_torso", "operator_head", "platform"};
  m->num_bodies = kTrackedBodies;
  m->bodies.resize(kTrackedBodies);
  for (int i = 0; i < kTrackedBodies; ++i) {
    auto& b = m->bodies[i];
    b.id = i;
    b.role = kRoles[i];
    b.quality = v.Uniform(0.8, 1.0);
    v.Fill(b.p_WB, -2.5, 2.5);
    v.Quaternion(b.quat_WB);
    v.Fill(b.v_WB, -0.5, 0.5);
    b.age_s = v.Uniform(0, 0.02);
    b.stale = false;
  }
}

void FillRealistic(tracking_operator_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Fill(m->p_WT, -2.5, 2.5);
  m->p_WT[2] = 1.3;
  v.Quaternion(m->quat_WT);
  m->yaw = v.Uniform(-M_PI, M_PI);
  v.Fill(m->v_WT, -0.5, 0.5);
  v.Fill(m->p_WSl, -2.5, 2.5);
  v.Fill(m->p_WSr, -2.5, 2.5);
  m->head_valid = true;
  v.Fill(m->p_WHead, -2.5, 2.5);
  m->age_s = v.Uniform(0, 0.02);
  m->stale = false;
}

void FillRealistic(tracking_platform_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Pose2(&m->x, &m->y, &m->psi);
  v.Twist2(&m->vx, &m->vy, &m->psi_dot);
  m->age_s = v.Uniform(0, 0.02);
  m->stale = false;
}

void FillRealistic(wrench_t* m, uint64_t seed) {
  Values v(seed);
  v.Stamp(&m->utime, &m->seq);
  v.Fill(m->force, -20, 20);
  v.Fill(m->torque, -2, 2);
  m->valid = true;
}

}  // namespace tp::bench
