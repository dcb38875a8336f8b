#pragma once
// The files of one LCM event log: a log recorded with `tp-log record --split-mb` is log.lcm, then
// log.001.lcm, log.002.lcm, ... in order, each a complete LCM log. Shared by every reader of logs
// (tp-log, tp-report, tp-hmd-view).
#include <string>
#include <vector>

namespace tp {

using LogParts = std::vector<std::string>;

// Part `index` of the log whose first part is `first` (0: `first` itself; 1: dir/log.001.lcm).
std::string LogPartPath(const std::string& first, int index);
// `first` and the parts after it that exist, in order (a gap ends the list).
LogParts FindLogParts(const std::string& first);

}  // namespace tp
