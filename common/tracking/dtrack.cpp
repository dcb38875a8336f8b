#include "common/tracking/dtrack.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include <Eigen/Geometry>

namespace tp::dtrack {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// A cursor over one line (no line terminator inside).
struct Cursor {
  const char* p;
  const char* end;
};

bool IsSpace(char c) { return c == ' ' || c == '\t'; }
bool IsDelimiter(char c) { return IsSpace(c) || c == '[' || c == ']'; }

void SkipSpaces(Cursor& c) {
  while (c.p != c.end && IsSpace(*c.p)) ++c.p;
}

bool OnlySpacesLeft(Cursor c) {
  SkipSpaces(c);
  return c.p == c.end;
}

// Reads one number of type T (after optional spaces); the number must end at a delimiter or the
// end of the line.
template <class T>
Error ReadNumber(Cursor& c, T* value) {
  SkipSpaces(c);
  if (c.p == c.end) return Error::kTruncated;
  const auto r = std::from_chars(c.p, c.end, *value);
  if (r.ec == std::errc::invalid_argument || (r.ptr != c.end && !IsDelimiter(*r.ptr))) {
    // A number cut off by the end of the line ("-", "1.", "2e") is truncated, not malformed.
    const char* q = c.p;
    while (q != c.end && *q != '\0' && std::strchr("0123456789+-.eE", *q) != nullptr) ++q;
    return q == c.end ? Error::kTruncated : Error::kMalformed;
  }
  if (r.ec == std::errc::result_out_of_range) return Error::kOutOfRange;
  c.p = r.ptr;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(*value)) return Error::kNonFinite;
  }
  return Error::kNone;
}

Error Expect(Cursor& c, char ch) {
  SkipSpaces(c);
  if (c.p == c.end) return Error::kTruncated;
  if (*c.p != ch) return Error::kMalformed;
  ++c.p;
  return Error::kNone;
}

// Reads "[v0 v1 ...]" with between min_count and max_count numbers; *count = numbers read.
Error ReadBlock(Cursor& c, double* values, int min_count, int max_count, int* count) {
  if (Error e = Expect(c, '['); e != Error::kNone) return e;
  int n = 0;
  while (true) {
    SkipSpaces(c);
    if (c.p == c.end) return Error::kTruncated;
    if (*c.p == ']') {
      ++c.p;
      break;
    }
    if (n == max_count) return Error::kMalformed;
    if (Error e = ReadNumber(c, &values[n]); e != Error::kNone) return e;
    ++n;
  }
  if (n < min_count) return Error::kMalformed;
  *count = n;
  return Error::kNone;
}

bool IsRotation(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d E = R.transpose() * R - Eigen::Matrix3d::Identity();
  return E.cwiseAbs().maxCoeff() <= kRotationTolerance && R.determinant() > 0.0;
}

// One body: [id qu][x y z (eta theta phi)][b0 .. b8]
Error ReadBody(Cursor& c, Body* body) {
  if (Error e = Expect(c, '['); e != Error::kNone) return e;
  long long id = 0;
  double quality = 0;
  if (Error e = ReadNumber(c, &id); e != Error::kNone) return e;
  if (Error e = ReadNumber(c, &quality); e != Error::kNone) return e;
  if (Error e = Expect(c, ']'); e != Error::kNone) return e;
  if (id < 0 || id > kMaxBodyId) return Error::kOutOfRange;
  if (quality > 1.0 + 1e-9 || quality < -1.0 - 1e-9) return Error::kOutOfRange;

  double pose[6];
  int n = 0;
  if (Error e = ReadBlock(c, pose, 3, 6, &n); e != Error::kNone) return e;
  if (n != 3 && n != 6) return Error::kMalformed;
  double b[9];
  int nb = 0;
  if (Error e = ReadBlock(c, b, 9, 9, &nb); e != Error::kNone) return e;

  body->id = static_cast<int>(id);
  body->quality = quality;
  body->tracked = quality >= 0.0;
  body->has_angles = n == 6;
  body->p_TB_mm = Eigen::Vector3d(pose[0], pose[1], pose[2]);
  body->angles_deg = n == 6 ? Eigen::Vector3d(pose[3], pose[4], pose[5]) : Eigen::Vector3d::Zero();
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) body->R_TB(row, col) = b[col * 3 + row];
  if (!body->tracked) return Error::kNone;  // dummy values (zeros) are not checked
  if (body->p_TB_mm.cwiseAbs().maxCoeff() > kMaxPositionMm) return Error::kOutOfRange;
  if (body->angles_deg.cwiseAbs().maxCoeff() > 360.0) return Error::kOutOfRange;
  if (!IsRotation(body->R_TB)) return Error::kNotRotation;
  return Error::kNone;
}

Error Read6d(Cursor& c, Frame* out) {
  long long n = 0;
  if (Error e = ReadNumber(c, &n); e != Error::kNone) return e;
  if (n < 0) return Error::kOutOfRange;
  if (n > kMaxBodies) return Error::kTooManyBodies;
  for (int i = 0; i < n; ++i) {
    Body& body = out->bodies[i];
    if (Error e = ReadBody(c, &body); e != Error::kNone) return e;
    for (int j = 0; j < i; ++j)
      if (out->bodies[j].id == body.id) return Error::kDuplicate;
  }
  out->num_bodies = static_cast<int>(n);
  return OnlySpacesLeft(c) ? Error::kNone : Error::kMalformed;
}

// Parses one line; `seen` holds bits for fr, ts, 6dcal, 6d.
Error ReadLine(Cursor c, Frame* out, unsigned* seen) {
  SkipSpaces(c);
  if (c.p == c.end) return Error::kNone;  // blank line
  const char* word = c.p;
  if (!((*c.p >= 'a' && *c.p <= 'z') || (*c.p >= '0' && *c.p <= '9'))) return Error::kMalformed;
  while (c.p != c.end && ((*c.p >= 'a' && *c.p <= 'z') || (*c.p >= '0' && *c.p <= '9') ||
                          *c.p == '_'))
    ++c.p;
  if (c.p != c.end && !IsSpace(*c.p)) return Error::kMalformed;
  const size_t len = static_cast<size_t>(c.p - word);
  auto is = [&](const char* w) { return len == std::strlen(w) && std::memcmp(word, w, len) == 0; };
  auto once = [&](unsigned bit) {
    if (*seen & bit) return false;
    *seen |= bit;
    return true;
  };
  if (is("fr")) {
    if (!once(1)) return Error::kDuplicate;
    if (Error e = ReadNumber(c, &out->frame); e != Error::kNone) return e;
    out->has_frame = true;
  } else if (is("ts")) {
    if (!once(2)) return Error::kDuplicate;
    if (Error e = ReadNumber(c, &out->timestamp_s); e != Error::kNone) return e;
    if (out->timestamp_s < 0.0 || out->timestamp_s >= 86401.0) return Error::kOutOfRange;
    out->has_timestamp = true;
  } else if (is("6dcal")) {
    if (!once(4)) return Error::kDuplicate;
    long long n = 0;
    if (Error e = ReadNumber(c, &n); e != Error::kNone) return e;
    if (n < 0 || n > kMaxBodyId + 1) return Error::kOutOfRange;
    out->num_calibrated = static_cast<int>(n);
  } else if (is("6d")) {
    if (!once(8)) return Error::kDuplicate;
    return Read6d(c, out);
  } else {
    ++out->skipped_lines;
    return Error::kNone;
  }
  return OnlySpacesLeft(c) ? Error::kNone : Error::kMalformed;
}

}  // namespace

const char* ErrorName(Error e) {
  switch (e) {
    case Error::kNone: return "none";
    case Error::kEmpty: return "empty";
    case Error::kOversized: return "oversized";
    case Error::kMalformed: return "malformed";
    case Error::kTruncated: return "truncated";
    case Error::kNonFinite: return "non_finite";
    case Error::kOutOfRange: return "out_of_range";
    case Error::kNotRotation: return "not_rotation";
    case Error::kTooManyBodies: return "too_many_bodies";
    case Error::kDuplicate: return "duplicate";
    case Error::kMissingFrame: return "missing_frame";
    case Error::kCount: break;
  }
  return "unknown";
}

Error Parse(const char* data, size_t size, Frame* out) {
  if (size > kMaxDatagramBytes) return Error::kOversized;
  if (data == nullptr || out == nullptr) return Error::kEmpty;
  while (size > 0 && data[size - 1] == '\0') --size;
  bool any_text = false;
  for (size_t i = 0; i < size; ++i) {
    const unsigned char ch = static_cast<unsigned char>(data[i]);
    const bool printable = ch >= 0x20 && ch <= 0x7e;
    if (!printable && ch != '\t' && ch != '\r' && ch != '\n') return Error::kMalformed;
    if (printable && ch != ' ') any_text = true;
  }
  if (!any_text) return Error::kEmpty;

  out->has_frame = false;
  out->frame = 0;
  out->has_timestamp = false;
  out->timestamp_s = 0;
  out->num_calibrated = -1;
  out->num_bodies = 0;
  out->skipped_lines = 0;
  unsigned seen = 0;
  const char* p = data;
  const char* const end = data + size;
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    const char* line_end = nl ? nl : end;
    const char* content_end = line_end;
    if (content_end > p && content_end[-1] == '\r') --content_end;
    Error e = ReadLine(Cursor{p, content_end}, out, &seen);
    // A record cut short is "truncated" only when the datagram ends there; inside the datagram
    // it is a record that does not match its own count.
    if (e == Error::kTruncated && nl != nullptr) e = Error::kMalformed;
    if (e != Error::kNone) return e;
    p = nl ? nl + 1 : end;
  }
  if (!out->has_frame) return Error::kMissingFrame;
  return Error::kNone;
}

size_t Write(const Frame& frame, char* buffer, size_t capacity) {
  size_t used = 0;
  auto put = [&](const char* fmt, auto... args) {
    if (used >= capacity) return false;
    const int n = std::snprintf(buffer + used, capacity - used, fmt, args...);
    if (n < 0 || static_cast<size_t>(n) >= capacity - used) {
      used = capacity;
      return false;
    }
    used += static_cast<size_t>(n);
    return true;
  };
  bool ok = put("fr %llu\r\n", static_cast<unsigned long long>(frame.frame));
  if (frame.has_timestamp) ok = ok && put("ts %.6f\r\n", frame.timestamp_s);
  if (frame.num_calibrated >= 0) ok = ok && put("6dcal %d\r\n", frame.num_calibrated);
  const int n = frame.num_bodies < 0 ? 0 : (frame.num_bodies > kMaxBodies ? kMaxBodies : frame.num_bodies);
  ok = ok && put("6d %d", n);
  for (int i = 0; i < n && ok; ++i) {
    const Body& b = frame.bodies[i];
    if (!b.tracked) {
      ok = put(" [%d -1.000][0.000 0.000 0.000 0.0000 0.0000 0.0000]"
               "[0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000]",
               b.id);
      continue;
    }
    const Eigen::Vector3d& p = b.p_TB_mm;
    const Eigen::Matrix3d& R = b.R_TB;
    ok = put(" [%d %.3f][%.3f %.3f %.3f %.4f %.4f %.4f]", b.id, b.quality, p.x(), p.y(), p.z(),
             b.angles_deg.x(), b.angles_deg.y(), b.angles_deg.z()) &&
         put("[%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f]", R(0, 0), R(1, 0), R(2, 0), R(0, 1),
             R(1, 1), R(2, 1), R(0, 2), R(1, 2), R(2, 2));
  }
  ok = ok && put("%s", "\r\n");
  return ok ? used : 0;
}

Eigen::Matrix3d RotationFromAnglesDeg(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a.x() * kDegToRad, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(a.y() * kDegToRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.z() * kDegToRad, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Vector3d AnglesDegFromRotation(const Eigen::Matrix3d& R) {
  // R = Rx(eta) Ry(theta) Rz(phi): R02 = s_theta, R01 = -c_theta s_phi, R00 = c_theta c_phi,
  // R12 = -s_eta c_theta, R22 = c_eta c_theta.
  const double s_theta = std::clamp(R(0, 2), -1.0, 1.0);
  const double theta = std::asin(s_theta);
  double eta, phi;
  if (std::abs(s_theta) < 1.0 - 1e-12) {
    eta = std::atan2(-R(1, 2), R(2, 2));
    phi = std::atan2(-R(0, 1), R(0, 0));
  } else {  // gimbal lock: phi = 0, R10 = s_eta s_theta, R11 = c_eta
    phi = 0.0;
    eta = std::atan2(R(1, 0) * s_theta, R(1, 1));
  }
  return Eigen::Vector3d(eta, theta, phi) / kDegToRad;
}

}  // namespace tp::dtrack
