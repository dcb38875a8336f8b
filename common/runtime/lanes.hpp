#pragma once
// The bus of an LCM URL and our options of it (stripped before LCM sees the URL):
//  - a udpm URL (`udpm://ADDRESS:PORT?ttl=0`, the default): every channel on the one port, so
//    upstream lcm-spy, lcm-logger and lcm-logplayer on the same URL see and replay everything;
//    each process receives through a socket of its own whose kernel filter admits only the
//    channels it subscribed to (UdpmBus, udpm_bus.hpp);
//  - `filter=0`: the same port received by LCM's own receive thread (LcmBus, lcm_bus.hpp): every
//    process takes every datagram of the stack (for comparison; BENCHMARKS.md);
//  - `lanes=1`: each channel of a lane list on a multicast port of its own (channel i on
//    PORT + 1000 * (i + 1)), the rest on PORT through LCM's receive thread; every process of a
//    stack must agree on the URL and on the list (the application's is channels::Lanes(),
//    channels.hpp); upstream tools on PORT then see only the channels that are not on lanes
//    (tp-spy and tp-log see all). Kept for compatibility; the filtered port beats it (README);
//  - any other URL LCM supports (memq://, file://): LCM's own bus.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/runtime/bus.hpp"

namespace tp {

// Opens the real LCM bus of `url` (above). Throws std::invalid_argument naming the URL when an
// option is malformed, a udpm port is no number, or the lanes do not fit below port 65535. When
// self_test is true, checks that a message published on the bus comes back (multicast loopback
// works) and throws std::runtime_error with one line that names the URL and
// the commands that fix it when it does not.
std::unique_ptr<Bus> MakeLcmBus(const std::string& url, const std::vector<std::string>& lane_channels,
                                bool self_test = true);

// For a lanes=1 URL, each lane's channel and the plain LCM URL of its port, in port order (what an
// upstream LCM client opens to hear that channel); empty without lanes. Throws like MakeLcmBus.
std::vector<std::pair<std::string, std::string>> LaneUrls(const std::string& url,
                                                          const std::vector<std::string>& lane_channels);

}  // namespace tp
