// The CAN backends `can.backend` can name (config/platform.yaml, config/master_sim.yaml).
#include <stdexcept>

#include "common/can/can_bus.hpp"
#include "common/runtime/channels.hpp"

namespace tp {
namespace {

// Every CanBus implementation, by its `can.backend` name. A new adapter (a vendor's USB-CAN
// library, say): its CanBus class in one new file, and one line here. tx/rx are the LCM
// channels of this end of the bus; `interface` names the device.
struct CanBackendEntry {
  const char* backend;
  std::unique_ptr<CanBus> (*make)(const std::string& interface, Bus& bus, const char* tx, const char* rx);
};
constexpr CanBackendEntry kCanBackends[] = {
    {"lcm", [](const std::string&, Bus& bus, const char* tx, const char* rx) -> std::unique_ptr<CanBus> {
       return std::make_unique<LcmCanBus>(bus, tx, rx);
     }},
    {"socketcan", [](const std::string& interface, Bus&, const char*, const char*) -> std::unique_ptr<CanBus> {
       return std::make_unique<SocketCanBus>(interface);
     }},
};

std::unique_ptr<CanBus> MakeCanBus(const std::string& backend, const std::string& interface,
                                   Bus& bus, const char* tx, const char* rx) {
  for (const CanBackendEntry& e : kCanBackends)
    if (backend == e.backend) return e.make(interface, bus, tx, rx);
  std::string allowed;
  for (const std::string& n : CanBackends()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::runtime_error("can.backend: value '" + backend + "' is not one of: " + allowed);
}

}  // namespace

std::vector<std::string> CanBackends() {
  std::vector<std::string> names;
  for (const CanBackendEntry& e : kCanBackends) names.emplace_back(e.backend);
  return names;
}

std::unique_ptr<CanBus> MakeControllerCanBus(const std::string& backend,
                                             const std::string& interface, Bus& bus) {
  return MakeCanBus(backend, interface, bus, channels::kCanTx, channels::kCanRx);
}

std::unique_ptr<CanBus> MakeModuleCanBus(const std::string& backend, const std::string& interface,
                                         Bus& bus) {
  return MakeCanBus(backend, interface, bus, channels::kCanRx, channels::kCanTx);
}

}  // namespace tp
