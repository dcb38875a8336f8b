#pragma once
// The messages of an e-stop station (as tp-estop station publishes them), for tests that drive a
// node by hand: Next() is the station's next periodic state.
#include <string>

#include "tp/estop_t.hpp"

namespace tp::testutil {

class EstopStation {
 public:
  // Starts released and enabled once (what a stack's start does), unless told otherwise.
  explicit EstopStation(std::string name = "operator", bool released = true, int64_t instance = 1000)
      : name_(std::move(name)), instance_(instance), engaged_(!released),
        release_count_(released ? 1 : 0) {}
  // What a stack's start does: released, and one enable from its second state on (after the
  // processes heard the release). For rigs that test something else than the e-stop.
  static EstopStation StackStart(std::string name = "operator") {
    EstopStation s(std::move(name));
    s.enable_at_seq_ = 2;
    return s;
  }
  void Engage(std::string reason = "test") { engaged_ = true; reason_ = std::move(reason); }
  void Release() { engaged_ = false; ++release_count_; }
  void Enable() { ++enable_count_; }
  // A restart of the station: a new instance, engaged, counts from zero.
  void Restart(int64_t instance) {
    instance_ = instance;
    seq_ = 0;
    engaged_ = true;
    release_count_ = enable_count_ = 0;
  }
  estop_t Next() {
    estop_t m{};
    m.seq = ++seq_;
    if (m.seq == enable_at_seq_) ++enable_count_;
    m.instance = instance_;
    m.source = name_;
    m.kind = estop_t::STATE;
    m.engaged = engaged_;
    m.release_count = release_count_;
    m.enable_count = enable_count_;
    m.period_s = 0.05;
    m.reason = reason_;
    return m;
  }
  // An ENGAGE event from `source`, as any process may send one.
  static estop_t EngageEvent(const std::string& source, int64_t instance = 2000) {
    estop_t m{};
    m.seq = 1;
    m.instance = instance;
    m.source = source;
    m.kind = estop_t::ENGAGE;
    m.engaged = true;
    m.reason = "test";
    return m;
  }

 private:
  std::string name_;
  int64_t instance_;
  int64_t seq_ = 0;
  bool engaged_;
  int64_t release_count_;
  int64_t enable_count_ = 0;
  int64_t enable_at_seq_ = -1;
  std::string reason_;
};

}  // namespace tp::testutil
