#pragma once
// LCM URLs with lanes: `udpm://ADDRESS:PORT?ttl=0&lanes=1` carries each channel of a lane list on
// a multicast port of its own (channel i on PORT + 1000 * (i + 1)) and the rest on PORT, so a
// process only receives the high-rate streams it subscribes to. Every process of a stack must
// agree on the URL and on the list (the application's is channels::Lanes(), channels.hpp);
// upstream lcm-spy and lcm-logger on PORT then see only the channels that are not on lanes
// (tp-spy and tp-log see all). A lane is received without LCM's receive thread: the bus reads the
// lane's multicast socket itself, on the thread that calls Handle(), and parses LCM's datagrams
// (short and fragmented, lcm_datagram.hpp); publishing goes through LCM.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/runtime/bus.hpp"

namespace tp {

// Opens a real LCM bus on `url` (without `lanes=1`: the plain LcmBus of lcm_bus.hpp). Throws
// std::invalid_argument naming the URL when the lanes option is malformed or the lanes do not fit
// below port 65535. When self_test is true, checks that a message published on the bus comes back
// (multicast loopback works) and throws std::runtime_error with one line that names the URL and
// the commands that fix it when it does not.
std::unique_ptr<Bus> MakeLcmBus(const std::string& url, const std::vector<std::string>& lane_channels,
                                bool self_test = true);

// For a lanes=1 URL, each lane's channel and the plain LCM URL of its port, in port order (what an
// upstream LCM client opens to hear that channel); empty without lanes. Throws like MakeLcmBus.
std::vector<std::pair<std::string, std::string>> LaneUrls(const std::string& url,
                                                          const std::vector<std::string>& lane_channels);

}  // namespace tp
