#pragma once
// ART DTrack ASCII measurement datagrams (one UDP datagram per tracker frame): parser and writer.
//
//   fr 21753\r\n
//   ts 39596.024713\r\n
//   6dcal 3\r\n
//   6d 2 [0 1.000][326.848 -187.216 109.503 -160.4704 -3.6963 -7.0913][b0 b1 ... b8] [2 1.000][...][...]\r\n
//
// Positions in millimetres in the tracker frame T, angles (eta, theta, phi) in degrees with
// R_TB = Rx(eta) * Ry(theta) * Rz(phi), the rotation matrix b0..b8 column by column
// (b0 b1 b2 = first column). Newer DTrack versions send only [x y z] in the second block; both forms
// are accepted. A body with quality < 0 is reported but not tracked. Other line types are skipped.
//
// The parser is a pure function over a byte buffer: no global state, no allocation, one pass over at
// most kMaxDatagramBytes bytes. It is meant to be fuzzed.
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

namespace tp::dtrack {

inline constexpr size_t kMaxDatagramBytes = 16384;  // longer datagrams are rejected as oversized
inline constexpr int kMaxBodies = 64;               // bodies per 6d line
inline constexpr int kMaxBodyId = 9999;             // ids are 0-based on the wire
inline constexpr double kMaxPositionMm = 1.0e6;     // |x|, |y|, |z| beyond 1 km are out of range
inline constexpr double kRotationTolerance = 2e-3;  // max |R^T R - I| entry (6 printed decimals)

struct Body {
  int id = 0;                 // body id as sent (0-based)
  double quality = 0;         // 0..1; < 0: not tracked this frame
  bool tracked = false;       // quality >= 0; pose fields are valid only when true
  bool has_angles = false;    // the second block carried (eta, theta, phi)
  Eigen::Vector3d p_TB_mm = Eigen::Vector3d::Zero();     // position of B in T [mm]
  Eigen::Vector3d angles_deg = Eigen::Vector3d::Zero();  // (eta, theta, phi) [deg]
  Eigen::Matrix3d R_TB = Eigen::Matrix3d::Identity();    // orientation of B in T
};

struct Frame {
  bool has_frame = false;
  uint64_t frame = 0;           // tracker frame counter
  bool has_timestamp = false;
  double timestamp_s = 0;       // seconds since midnight (tracker clock)
  int num_calibrated = -1;      // 6dcal value; -1 when the line is absent
  int num_bodies = 0;           // entries used in `bodies` (from the 6d line)
  int skipped_lines = 0;        // lines of other types
  Body bodies[kMaxBodies];
};

// Why a datagram was rejected. kNone = accepted.
enum class Error : uint8_t {
  kNone = 0,
  kEmpty,          // no bytes, or only whitespace
  kOversized,      // more than kMaxDatagramBytes
  kMalformed,      // unexpected character, bad number syntax, non-text byte
  kTruncated,      // the datagram ends inside a record (missing bodies or brackets)
  kNonFinite,      // nan, inf or a number that overflows a double
  kOutOfRange,     // id, quality, position, angle, timestamp or count outside its range
  kNotRotation,    // b0..b8 is not a rotation matrix
  kTooManyBodies,  // a 6d line announces more than kMaxBodies bodies
  kDuplicate,      // a repeated fr/ts/6dcal/6d line or a repeated body id
  kMissingFrame,   // no fr line
  kCount
};
inline constexpr int kNumErrors = static_cast<int>(Error::kCount);

// Short snake_case name of an error ("malformed", ...), for counters and logs.
const char* ErrorName(Error e);

// Parses one datagram. On kNone *out holds the frame; on an error *out is unspecified.
// Never throws, never allocates, reads at most `size` bytes of `data` (which need not be
// NUL-terminated). Trailing NUL bytes are ignored (some senders include the C string terminator).
Error Parse(const char* data, size_t size, Frame* out);

// Writes `frame` in DTrack's format (fr, ts if has_timestamp, 6dcal if num_calibrated >= 0, 6d),
// lines terminated by CR LF. Untracked bodies are written with quality -1 and zeros. Positions with
// 3 decimals, angles with 4, matrix entries with 6, as DTrack prints them. Returns the number of
// bytes written (no terminator), or 0 if the datagram does not fit into `capacity`. No allocation.
size_t Write(const Frame& frame, char* buffer, size_t capacity);

// R = Rx(eta) Ry(theta) Rz(phi), angles in degrees (DTrack's convention).
Eigen::Matrix3d RotationFromAnglesDeg(const Eigen::Vector3d& angles_deg);
// Inverse of RotationFromAnglesDeg; theta in [-90, 90] deg. At theta = +-90 deg phi is set to 0.
Eigen::Vector3d AnglesDegFromRotation(const Eigen::Matrix3d& R);

}  // namespace tp::dtrack
