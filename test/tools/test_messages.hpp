#pragma once
// Messages whose every field is a known function of seq, so a test on the other side of a bus, a
// log or a CSV file can check each value (tp-test-publisher sends them; test_messages.py mirrors
// these formulas for the Python-binding test).
#include <cstdint>
#include <string>

#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::testing {

inline void FillHapticState(int64_t seq, tp::haptic_state_t* m) {
  m->side = static_cast<int8_t>(seq % 2);
  for (int i = 0; i < 7; ++i) m->q[i] = 0.001 * static_cast<double>(seq) + 0.1 * i;
  m->p_WE_W[0] = 1e-3 * static_cast<double>(seq);
  m->p_WE_W[1] = -2e-3 * static_cast<double>(seq);
  m->p_WE_W[2] = 1.0;
  m->quat_WE[0] = 1.0;
  m->manipulability = 0.5 + 1e-4 * static_cast<double>(seq % 100);
  m->flags = static_cast<int32_t>(seq % 8);
}

inline void FillPlatformState(int64_t seq, tp::platform_state_t* m) {
  m->x = 0.01 * static_cast<double>(seq);
  m->y = -0.02 * static_cast<double>(seq);
  m->psi = 0.001 * static_cast<double>(seq);
  for (int i = 0; i < 4; ++i) m->wheel_angle[i] = 0.1 * i + 1e-3 * static_cast<double>(seq);
  m->tracking_fused = seq % 2 == 0;
  m->flags = static_cast<int32_t>(seq % 3);
}

inline int32_t RemoteObjectCount(int64_t seq) { return static_cast<int32_t>(seq % 3 + 1); }

inline void FillRemoteState(int64_t seq, tp::remote_state_t* m) {
  m->sim_time_s = 0.1 * static_cast<double>(seq);
  m->base_x = 0.25 * static_cast<double>(seq);
  m->num_objects = RemoteObjectCount(seq);
  m->objects.resize(m->num_objects);
  for (int k = 0; k < m->num_objects; ++k) {
    m->objects[k].name = "obj" + std::to_string(k);
    m->objects[k].p[0] = k;
    m->objects[k].p[1] = 0.5 * static_cast<double>(seq);
    m->objects[k].p[2] = -1.0;
    m->objects[k].quat[0] = 1.0;
  }
  m->grasp_left = seq % 2 == 1;
}

inline void FillHeartbeat(int64_t seq, tp::heartbeat_t* m) {
  m->process = "tp-test-publisher";
  m->state = tp::heartbeat_t::RUNNING;
  m->status = "seq " + std::to_string(seq) + ", ok";
  m->cycles = seq;
  m->period_target_s = 0.1;
}

inline void FillWrench(int64_t seq, tp::wrench_t* m) {
  m->force[0] = static_cast<double>(seq);
  m->force[1] = -0.5 * static_cast<double>(seq);
  m->torque[2] = 0.125;
  m->valid = true;
}

}  // namespace tp::testing
