// parse_can_fault: the --can-fault syntax (can_faults.hpp).
#include "can_faults.hpp"

#include "can_layout.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace exemplar::sim {
namespace {

[[noreturn]] void bad(const std::string& spec, const std::string& why) {
  throw std::invalid_argument("--can-fault '" + spec + "': " + why +
                              " (drive_silent:NODE@T[+D], drive_error:NODE:BIT@T, bad_frames[:N]@T)");
}

long integer(const std::string& spec, const std::string& s, const char* what) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0') bad(spec, std::string("bad ") + what + " '" + s + "'");
  return v;
}

double seconds(const std::string& spec, const std::string& s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v) || v < 0) bad(spec, std::string("bad ") + what + " '" + s + "'");
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

CanFault parse_can_fault(const std::string& spec) {
  const size_t at = spec.find('@');
  if (at == std::string::npos) bad(spec, "no @T");
  const std::vector<std::string> head = split(spec.substr(0, at), ':');
  std::string when = spec.substr(at + 1);
  CanFault f;
  if (head[0] == "drive_silent") {
    if (head.size() != 2) bad(spec, "want drive_silent:NODE@T[+D]");
    f.kind = CanFault::Kind::DriveSilent;
    const size_t plus = when.find('+');
    if (plus != std::string::npos) {
      f.duration = seconds(spec, when.substr(plus + 1), "duration");
      when = when.substr(0, plus);
    }
  } else if (head[0] == "drive_error") {
    if (head.size() != 3) bad(spec, "want drive_error:NODE:BIT@T");
    f.kind = CanFault::Kind::DriveError;
    f.bit = static_cast<int>(integer(spec, head[2], "bit"));
    if (f.bit < 0 || f.bit > 31) bad(spec, "BIT must be 0..31");
  } else if (head[0] == "bad_frames") {
    if (head.size() > 2) bad(spec, "want bad_frames[:N]@T");
    f.kind = CanFault::Kind::BadFrames;
    if (head.size() == 2) f.count = static_cast<int>(integer(spec, head[1], "count"));
    if (f.count < 1) bad(spec, "N must be >= 1");
  } else {
    bad(spec, "unknown fault '" + head[0] + "'");
  }
  if (f.kind != CanFault::Kind::BadFrames) {
    f.node = static_cast<int>(integer(spec, head[1], "node"));
    if (can_joint_of_node(f.node) < 0)
      bad(spec, "NODE must be a joint drive's node id, 1.." + std::to_string(kCanJoints));
  }
  f.time = seconds(spec, when, "time");
  return f;
}

std::string describe(const CanFault& f) {
  std::ostringstream s;
  switch (f.kind) {
    case CanFault::Kind::DriveSilent:
      s << "drive node " << f.node << " silent from t = " << f.time << " s";
      if (f.duration >= 0) s << " for " << f.duration << " s";
      break;
    case CanFault::Kind::DriveError:
      s << "drive node " << f.node << " latches error bit " << f.bit << " at t = " << f.time << " s";
      break;
    case CanFault::Kind::BadFrames:
      s << "bad frames on every bus at t = " << f.time << " s (" << f.count << " step" << (f.count > 1 ? "s" : "") << ")";
      break;
  }
  return s.str();
}

}  // namespace exemplar::sim
