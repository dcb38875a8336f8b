#pragma once
#include <cstdint>

namespace tp {
// Wall-clock time in microseconds since the Unix epoch (the `utime` of every message).
int64_t NowUtime();
// Monotonic time in seconds (CLOCK_MONOTONIC), for ages, timeouts and loop deadlines.
double MonotonicSeconds();
}  // namespace tp
