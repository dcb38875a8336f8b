#include "common/runtime/bus.hpp"

#include "common/runtime/loop.hpp"

#include <atomic>
#include <cstdlib>
#include <thread>

namespace tp {

std::string DefaultLcmUrl() {
  const char* env = std::getenv("TP_LCM_URL");
  if (env != nullptr && env[0] != '\0') return env;
  return "udpm://239.255.76.67:7667?ttl=0";
}

struct BusThread::Impl {
  Bus& bus;
  std::atomic<bool> stop{false};
  std::thread thread;
  Impl(Bus& b, int rt_priority) : bus(b) {
    thread = std::thread([this, rt_priority] {
      if (rt_priority > 0) TryEnableRealtime(rt_priority, false);
      while (!stop.load()) {
        if (bus.Handle(50) < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
};

BusThread::BusThread(Bus& bus, int rt_priority) : impl_(std::make_unique<Impl>(bus, rt_priority)) {}
BusThread::~BusThread() { Stop(); }
void BusThread::Stop() {
  if (!impl_) return;
  impl_->stop.store(true);
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace tp
