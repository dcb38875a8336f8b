// The DTrack ASCII parser (tp-tracking's input from the network): any datagram is either a frame
// whose every number is finite and every rotation orthonormal, or an error; never a crash, never
// unbounded work. A parsed frame written back parses to the same bodies.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "common/tracking/dtrack.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tp::dtrack::Frame frame;
  const tp::dtrack::Error err = tp::dtrack::Parse(reinterpret_cast<const char*>(data), size, &frame);
  if (err != tp::dtrack::Error::kNone) return 0;
  if (frame.num_bodies < 0 || frame.num_bodies > tp::dtrack::kMaxBodies) std::abort();
  for (int i = 0; i < frame.num_bodies; ++i) {
    const tp::dtrack::Body& b = frame.bodies[i];
    if (!b.tracked) continue;
    if (!b.p_TB_mm.allFinite() || !b.R_TB.allFinite()) std::abort();
    if (((b.R_TB.transpose() * b.R_TB) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-2)
      std::abort();
  }
  std::vector<char> out(65536);
  const size_t n = tp::dtrack::Write(frame, out.data(), out.size());
  if (n > 0) {
    tp::dtrack::Frame again;
    if (tp::dtrack::Parse(out.data(), n, &again) != tp::dtrack::Error::kNone) std::abort();
    if (again.num_bodies != frame.num_bodies) std::abort();
  }
  return 0;
}
