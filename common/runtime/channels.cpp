#include "common/runtime/channels.hpp"

#include "common/runtime/lanes.hpp"

namespace tp {

const std::vector<std::string>& channels::Lanes() {
  static const std::vector<std::string> lanes{
      HapticSensor("LEFT"),      HapticSensor("RIGHT"),     HapticCommand("LEFT"),
      HapticCommand("RIGHT"),    HapticState("LEFT"),       HapticState("RIGHT"),
      RemoteArmCommand("LEFT"),  RemoteArmCommand("RIGHT"), RemoteWrench("LEFT"),
      RemoteWrench("RIGHT"),     kRemoteState,              kPlatformState,
      kCanTx,                    kCanRx};
  return lanes;
}

std::unique_ptr<Bus> MakeLcmBus(const std::string& url, bool self_test) {
  return MakeLcmBus(url, channels::Lanes(), self_test);
}

std::vector<std::pair<std::string, std::string>> LaneUrls(const std::string& url) {
  return LaneUrls(url, channels::Lanes());
}

}  // namespace tp
