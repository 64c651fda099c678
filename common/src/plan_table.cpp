// The plan table writer, its validating reader and `inspect`: the C++ side of the
// format defined in docs/plan-format.md (check order and reason codes as there, so
// the firmware's parser and this one refuse the same files for the same reasons).
#include "exemplar/common/plan_table.hpp"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>

namespace exemplar {

namespace {

// ---- byte order: explicit little-endian, whatever the host ----
void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void put_f32(uint8_t* p, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(p, v);
}
uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
float get_f32(const uint8_t* p) {
  const uint32_t v = get_u32(p);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}
int16_t get_i16(const uint8_t* p) { return static_cast<int16_t>(get_u16(p)); }

size_t pad4(size_t n) { return (n + 3) & ~static_cast<size_t>(3); }

// ---- fixed header offsets (docs/plan-format.md, "Fixed header") ----
enum : size_t {
  kOffMagic = 0,
  kOffVersion = 4,
  kOffFlags = 6,
  kOffTotalSize = 8,
  kOffHeaderSize = 12,
  kOffIdentity = 16,
  kOffName = 20,
  kOffPeriod = 52,
  kOffSampleCount = 56,
  kOffJointCount = 60,
  kOffChannelCount = 62,
  kOffJointTable = 64,
  kOffChannelTable = 68,
  kOffRowBytes = 72,
  kOffBoxKp = 76,
  kOffBoxKd = 80,
  kOffReserved = 84,  // 3 x u32, zero
};
static_assert(kOffReserved + 12 == kPlanFixedHeaderBytes, "fixed header is 96 bytes");

struct KindInfo {
  const char* name;
  UnitCode unit;
};
KindInfo kind_info(uint16_t kind) {
  switch (static_cast<ChannelKind>(kind)) {
    case ChannelKind::Q: return {"q", UnitCode::Rad};
    case ChannelKind::Qd: return {"qd", UnitCode::RadPerS};
    case ChannelKind::TauId: return {"tau_id", UnitCode::NewtonMetre};
    case ChannelKind::TauContact: return {"tau_contact", UnitCode::NewtonMetre};
    case ChannelKind::BoxTheta: return {"box_theta", UnitCode::Rad};
    case ChannelKind::BoxThetad: return {"box_thetad", UnitCode::RadPerS};
    case ChannelKind::HandForce: return {"hand_force", UnitCode::Newton};
    case ChannelKind::BoxTorque: return {"box_torque", UnitCode::NewtonMetre};
    case ChannelKind::ForceTorqueRatio: return {"force_torque_ratio", UnitCode::NewtonPerNewtonMetre};
    case ChannelKind::ContactActive: return {"contact_active", UnitCode::None};
  }
  return {nullptr, UnitCode::None};
}
// Indices allowed for a kind: [0, count).
size_t kind_index_count(uint16_t kind, size_t joints) {
  switch (static_cast<ChannelKind>(kind)) {
    case ChannelKind::Q:
    case ChannelKind::Qd:
    case ChannelKind::TauId:
    case ChannelKind::TauContact: return joints;
    case ChannelKind::BoxTheta:
    case ChannelKind::BoxThetad:
    case ChannelKind::BoxTorque: return 1;
    case ChannelKind::HandForce: return 6;
    case ChannelKind::ForceTorqueRatio:
    case ChannelKind::ContactActive: return 2;
  }
  return 0;
}

// The limit-check tolerance: one quantisation step plus float32 rounding of the limit.
double limit_tol(double scale, double limit) { return scale + std::ldexp(std::max(1.0, std::fabs(limit)), -20); }

std::string fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

// The validation stages, in the firmware's order (docs/plan-format.md, "Validation").
const char* const kStages[] = {
    "length >= 96 bytes",   "magic",         "format version",  "total size",
    "crc-32",               "reserved zero", "joint count",     "channel count",
    "offsets and sizes",    "robot",         "name and period", "header floats finite",
    "limits and gains",     "channel layout", "sample padding",  "values within limits",
};
constexpr int kStageCount = static_cast<int>(sizeof kStages / sizeof kStages[0]);

struct Failure {
  int stage;
  PlanReason reason;
  std::string message;
};

// Validates `data`; on success fills `out` (if given) and returns stage kStageCount.
// A failure is returned, never thrown, so that the bit-flip tests and inspect are cheap.
Failure validate(const uint8_t* d, size_t n, uint32_t expect_id, size_t expect_joints, PlanTable* out) {
  int st = 0;
  auto fail = [&](PlanReason r, std::string m) { return Failure{st, r, std::move(m)}; };
  if (n < kPlanFixedHeaderBytes)
    return fail(PlanReason::SizeMismatch, fmt("truncated: %zu bytes, the fixed header alone is 96", n));
  ++st;  // magic
  if (get_u32(d + kOffMagic) != kPlanMagic)
    return fail(PlanReason::BadMagic, fmt("magic is 0x%08x, want 0x%08x (\"EXPL\")", get_u32(d), kPlanMagic));
  ++st;  // version
  const uint16_t version = get_u16(d + kOffVersion);
  if (version != kPlanVersion)
    return fail(PlanReason::UnsupportedVersion, fmt("format version %u, this reader knows %u", version, kPlanVersion));
  ++st;  // total size
  const uint32_t total = get_u32(d + kOffTotalSize);
  if (total != n)
    return fail(PlanReason::SizeMismatch,
                fmt("total_size field says %u bytes, have %zu (%s)", total, n, n < total ? "truncated" : "trailing bytes"));
  if (total % 4 != 0) return fail(PlanReason::SizeMismatch, fmt("total_size %u is not a multiple of 4", total));
  ++st;  // crc
  const uint32_t stored = get_u32(d + n - 4), computed = plan_crc32(d, n - 4);
  if (stored != computed)
    return fail(PlanReason::CrcMismatch, fmt("stored CRC-32 0x%08x, computed 0x%08x", stored, computed));
  ++st;  // reserved
  if (get_u16(d + kOffFlags) != 0) return fail(PlanReason::BadField, "flags field is not zero");
  for (size_t i = 0; i < 3; ++i)
    if (get_u32(d + kOffReserved + 4 * i) != 0) return fail(PlanReason::BadField, fmt("reserved word %zu is not zero", i));
  ++st;  // joint count
  const size_t J = get_u16(d + kOffJointCount);
  if (J < 1 || J > kPlanMaxJoints)
    return fail(PlanReason::BadJointCount, fmt("joint_count %zu outside 1..%zu", J, kPlanMaxJoints));
  if (expect_joints && J != expect_joints)
    return fail(PlanReason::BadJointCount, fmt("joint_count %zu, this robot has %zu joints", J, expect_joints));
  ++st;  // channel count
  const size_t C = get_u16(d + kOffChannelCount);
  if (C < 1 || C > kPlanMaxChannels)
    return fail(PlanReason::BadChannelLayout, fmt("channel_count %zu outside 1..%zu", C, kPlanMaxChannels));
  ++st;  // offsets and sizes
  const size_t N = get_u32(d + kOffSampleCount);
  const size_t jt = kPlanFixedHeaderBytes, ct = jt + kPlanJointRecordBytes * J,
               hs = ct + kPlanChannelRecordBytes * C;
  if (get_u32(d + kOffJointTable) != jt)
    return fail(PlanReason::SizeMismatch, fmt("joint_table_offset %u, want %zu", get_u32(d + kOffJointTable), jt));
  if (get_u32(d + kOffChannelTable) != ct)
    return fail(PlanReason::SizeMismatch, fmt("channel_table_offset %u, want %zu", get_u32(d + kOffChannelTable), ct));
  if (get_u32(d + kOffHeaderSize) != hs)
    return fail(PlanReason::SizeMismatch, fmt("header_size %u, want %zu", get_u32(d + kOffHeaderSize), hs));
  if (get_u32(d + kOffRowBytes) != 2 * C)
    return fail(PlanReason::SizeMismatch, fmt("row_bytes %u, want %zu", get_u32(d + kOffRowBytes), 2 * C));
  if (N < 1) return fail(PlanReason::SizeMismatch, "sample_count is 0");
  if (hs + 4 > n || N > (n - hs - 4) / (2 * C) || hs + pad4(2 * C * N) + 4 != n)
    return fail(PlanReason::SizeMismatch,
                fmt("%zu samples of %zu channels need %zu bytes, total_size is %zu", N, C, plan_size(J, C, N), n));
  ++st;  // robot
  const uint32_t identity = get_u32(d + kOffIdentity);
  if (expect_id && identity != expect_id)
    return fail(PlanReason::RobotMismatch,
                fmt("plan is for robot identity 0x%08x, this robot is 0x%08x", identity, expect_id));
  ++st;  // name and period
  const char* name = reinterpret_cast<const char*>(d + kOffName);
  size_t len = 0;
  while (len < kPlanRobotNameBytes && name[len] != '\0') ++len;
  if (len == 0 || len == kPlanRobotNameBytes)
    return fail(PlanReason::BadField, len ? "robot_name has no terminating NUL" : "robot_name is empty");
  for (size_t i = 0; i < len; ++i)
    if (name[i] < 0x20 || name[i] > 0x7e)
      return fail(PlanReason::BadField, fmt("robot_name byte %zu is not printable ASCII", i));
  for (size_t i = len; i < kPlanRobotNameBytes; ++i)
    if (name[i] != '\0') return fail(PlanReason::BadField, "robot_name is not NUL-padded");
  const uint32_t period = get_u32(d + kOffPeriod);
  if (period == 0) return fail(PlanReason::BadField, "period_us is 0");
  ++st;  // header floats finite
  const float box_kp = get_f32(d + kOffBoxKp), box_kd = get_f32(d + kOffBoxKd);
  if (!std::isfinite(box_kp) || !std::isfinite(box_kd)) return fail(PlanReason::NonFinite, "box_kp or box_kd is not finite");
  static const char* const joint_fields[] = {"lower", "upper", "velocity", "effort", "kp", "kd"};
  for (size_t j = 0; j < J; ++j)
    for (size_t f = 0; f < 6; ++f)
      if (!std::isfinite(get_f32(d + jt + kPlanJointRecordBytes * j + 4 * f)))
        return fail(PlanReason::NonFinite, fmt("joint %zu %s is not finite", j, joint_fields[f]));
  for (size_t c = 0; c < C; ++c)
    for (size_t f = 0; f < 2; ++f)
      if (!std::isfinite(get_f32(d + ct + kPlanChannelRecordBytes * c + 8 + 4 * f)))
        return fail(PlanReason::NonFinite, fmt("channel %zu %s is not finite", c, f ? "offset" : "scale"));
  ++st;  // limits and gains
  if (box_kp < 0 || box_kd < 0) return fail(PlanReason::BadField, "box_kp or box_kd is negative");
  std::vector<float> lim[6];
  for (size_t f = 0; f < 6; ++f) {
    lim[f].resize(J);
    for (size_t j = 0; j < J; ++j) lim[f][j] = get_f32(d + jt + kPlanJointRecordBytes * j + 4 * f);
  }
  for (size_t j = 0; j < J; ++j) {
    if (!(lim[0][j] <= lim[1][j])) return fail(PlanReason::BadField, fmt("joint %zu lower > upper", j));
    if (!(lim[2][j] > 0) || !(lim[3][j] > 0))
      return fail(PlanReason::BadField, fmt("joint %zu velocity or effort limit is not > 0", j));
    if (lim[4][j] < 0 || lim[5][j] < 0) return fail(PlanReason::BadField, fmt("joint %zu kp or kd is negative", j));
  }
  ++st;  // channel layout
  std::vector<PlanChannel> chans(C);
  std::set<uint32_t> seen;
  for (size_t c = 0; c < C; ++c) {
    const uint8_t* r = d + ct + kPlanChannelRecordBytes * c;
    PlanChannel& ch = chans[c];
    ch.kind = get_u16(r);
    ch.index = get_u16(r + 2);
    const uint16_t unit = get_u16(r + 4), reserved = get_u16(r + 6);
    ch.scale = get_f32(r + 8);
    ch.offset = get_f32(r + 12);
    const KindInfo ki = kind_info(ch.kind);
    if (!ki.name) return fail(PlanReason::BadChannelLayout, fmt("channel %zu: unknown kind %u", c, ch.kind));
    if (ch.index >= kind_index_count(ch.kind, J))
      return fail(PlanReason::BadChannelLayout, fmt("channel %zu: %s index %u outside 0..%zu", c, ki.name, ch.index,
                                                     kind_index_count(ch.kind, J) - 1));
    if (unit != static_cast<uint16_t>(ki.unit))
      return fail(PlanReason::BadChannelLayout,
                  fmt("channel %zu (%s): unit code %u, want %u", c, channel_name(ch).c_str(), unit, unsigned(ki.unit)));
    if (reserved != 0) return fail(PlanReason::BadChannelLayout, fmt("channel %zu: reserved field not zero", c));
    if (!(ch.scale > 0)) return fail(PlanReason::BadChannelLayout, fmt("channel %zu: scale is not > 0", c));
    if (ch.kind == uint16_t(ChannelKind::ContactActive) && (ch.scale != 1.0f || ch.offset != 0.0f))
      return fail(PlanReason::BadChannelLayout, fmt("channel %zu: contact_active needs scale 1, offset 0", c));
    if (!seen.insert((uint32_t(ch.kind) << 16) | ch.index).second)
      return fail(PlanReason::BadChannelLayout, fmt("channel %zu: %s appears twice", c, channel_name(ch).c_str()));
  }
  ++st;  // sample padding
  const uint8_t* s = d + hs;
  for (size_t i = 2 * C * N; i < pad4(2 * C * N); ++i)
    if (s[i] != 0) return fail(PlanReason::BadField, "sample block padding is not zero");
  ++st;  // values within limits
  // Per channel: the allowed interval, widened by the tolerance; contact_active is 0/1.
  std::vector<double> lo(C, -HUGE_VAL), hi(C, HUGE_VAL), sc(C), of(C);
  std::vector<int> tau_id(J, -1), tau_ct(J, -1);
  for (size_t c = 0; c < C; ++c) {
    const PlanChannel& ch = chans[c];
    sc[c] = ch.scale;
    of[c] = ch.offset;
    const size_t j = ch.index;
    auto set = [&](double l, double h) {
      lo[c] = l - limit_tol(sc[c], l);
      hi[c] = h + limit_tol(sc[c], h);
    };
    switch (static_cast<ChannelKind>(ch.kind)) {
      case ChannelKind::Q: set(lim[0][j], lim[1][j]); break;
      case ChannelKind::Qd: set(-lim[2][j], lim[2][j]); break;
      case ChannelKind::TauId:
        set(-lim[3][j], lim[3][j]);
        tau_id[j] = int(c);
        break;
      case ChannelKind::TauContact:
        set(-lim[3][j], lim[3][j]);
        tau_ct[j] = int(c);
        break;
      case ChannelKind::ForceTorqueRatio: lo[c] = -limit_tol(sc[c], 0); break;
      case ChannelKind::ContactActive: lo[c] = 0, hi[c] = 1; break;  // integers: exact
      default: break;
    }
  }
  Eigen::MatrixXd values(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(C));
  for (size_t k = 0; k < N; ++k) {
    const uint8_t* row = s + 2 * C * k;
    for (size_t c = 0; c < C; ++c) {
      const int raw = get_i16(row + 2 * c);
      const double v = of[c] + sc[c] * raw;
      if (raw < -kPlanRawMax)
        return fail(PlanReason::ValueOutsideLimits,
                    fmt("sample %zu %s: raw -32768 is reserved", k, channel_name(chans[c]).c_str()));
      // The firmware decodes in float32: a value beyond the largest float32 would be inf there.
      if (!(std::fabs(v) <= double(std::numeric_limits<float>::max())))
        return fail(PlanReason::ValueOutsideLimits,
                    fmt("sample %zu %s = %.9g is beyond the float32 range", k, channel_name(chans[c]).c_str(), v));
      if (!(v >= lo[c] && v <= hi[c]))
        return fail(PlanReason::ValueOutsideLimits,
                    fmt("sample %zu %s = %.9g outside [%.9g, %.9g] (limits widened by one step)", k,
                        channel_name(chans[c]).c_str(), v, lo[c], hi[c]));
      values(Eigen::Index(k), Eigen::Index(c)) = v;
    }
    for (size_t j = 0; j < J; ++j) {
      if (tau_id[j] < 0 || tau_ct[j] < 0) continue;
      const double sum = values(Eigen::Index(k), tau_id[j]) + values(Eigen::Index(k), tau_ct[j]);
      const double e = lim[3][j], tol = sc[size_t(tau_id[j])] + limit_tol(sc[size_t(tau_ct[j])], e);
      if (std::fabs(sum) > e + tol)
        return fail(PlanReason::ValueOutsideLimits,
                    fmt("sample %zu joint %zu: tau_id + tau_contact = %.9g exceeds effort %.9g", k, j, sum, e));
    }
  }
  ++st;
  if (out) {
    out->robot_name.assign(name, len);
    out->robot_identity = identity;
    out->period_us = period;
    out->lower = lim[0];
    out->upper = lim[1];
    out->velocity = lim[2];
    out->effort = lim[3];
    out->kp = lim[4];
    out->kd = lim[5];
    out->box_kp = box_kp;
    out->box_kd = box_kd;
    out->channels = std::move(chans);
    out->samples = std::move(values);
  }
  return Failure{st, PlanReason::Ok, ""};
}

[[noreturn]] void throw_failure(const Failure& f) {
  throw PlanFormatError(f.reason, std::string("plan table refused (") + plan_reason_name(f.reason) + "): " + f.message);
}

// Chooses scale/offset for a data column so that its range maps onto [-32767, 32767].
void choose_quantisation(PlanChannel& ch, const Eigen::VectorXd& x) {
  if (ch.kind == uint16_t(ChannelKind::ContactActive)) {
    ch.scale = 1.0f;
    ch.offset = 0.0f;
    return;
  }
  const double mn = x.size() ? x.minCoeff() : 0.0, mx = x.size() ? x.maxCoeff() : 0.0;
  const float offset = static_cast<float>(mn + (mx - mn) / 2);
  const double reach = std::max(mx - double(offset), double(offset) - mn);  // >= 0
  const double need = reach / kPlanRawMax;
  float scale = static_cast<float>(need);
  if (double(scale) < need) scale = std::nextafter(scale, HUGE_VALF);
  const float floor = static_cast<float>(std::ldexp(std::max(1.0, std::fabs(double(offset))), -24));
  ch.scale = std::max(scale, floor);  // a constant channel still gets a positive step
  ch.offset = offset;
}

}  // namespace

// ---------------------------------------------------------------------------

PlanFormatError::PlanFormatError(PlanReason reason, const std::string& what)
    : std::runtime_error(what), reason_(reason) {}

const char* plan_reason_name(PlanReason r) {
  switch (r) {
    case PlanReason::Ok: return "ok";
    case PlanReason::BadMagic: return "bad_magic";
    case PlanReason::UnsupportedVersion: return "unsupported_version";
    case PlanReason::SizeMismatch: return "size_mismatch";
    case PlanReason::CrcMismatch: return "crc_mismatch";
    case PlanReason::RobotMismatch: return "robot_mismatch";
    case PlanReason::BadJointCount: return "bad_joint_count";
    case PlanReason::BadChannelLayout: return "bad_channel_layout";
    case PlanReason::NonFinite: return "non_finite";
    case PlanReason::ValueOutsideLimits: return "value_outside_limits";
    case PlanReason::BadField: return "bad_field";
  }
  return "unknown";
}

const char* channel_kind_name(uint16_t kind) { return kind_info(kind).name; }
UnitCode channel_kind_unit(uint16_t kind) { return kind_info(kind).unit; }
const char* unit_name(UnitCode unit) {
  switch (unit) {
    case UnitCode::None: return "1";
    case UnitCode::Rad: return "rad";
    case UnitCode::RadPerS: return "rad/s";
    case UnitCode::NewtonMetre: return "N m";
    case UnitCode::Newton: return "N";
    case UnitCode::NewtonPerNewtonMetre: return "N/(N m)";
  }
  return "?";
}

std::string channel_name(const PlanChannel& c) {
  const char* n = channel_kind_name(c.kind);
  return (n ? std::string(n) : "kind" + std::to_string(c.kind)) + "[" + std::to_string(c.index) + "]";
}

std::vector<PlanChannel> standard_layout(size_t joints) {
  std::vector<PlanChannel> out;
  auto add = [&](ChannelKind k, size_t count) {
    for (size_t i = 0; i < count; ++i) out.push_back({static_cast<uint16_t>(k), static_cast<uint16_t>(i)});
  };
  add(ChannelKind::Q, joints);
  add(ChannelKind::Qd, joints);
  add(ChannelKind::TauId, joints);
  add(ChannelKind::TauContact, joints);
  add(ChannelKind::BoxTheta, 1);
  add(ChannelKind::BoxThetad, 1);
  add(ChannelKind::HandForce, 6);
  add(ChannelKind::BoxTorque, 1);
  add(ChannelKind::ForceTorqueRatio, 2);
  add(ChannelKind::ContactActive, 2);
  return out;
}

size_t plan_size(size_t joints, size_t channels, size_t samples) {
  return kPlanFixedHeaderBytes + kPlanJointRecordBytes * joints + kPlanChannelRecordBytes * channels +
         pad4(2 * channels * samples) + 4;
}

uint32_t plan_crc32(const uint8_t* data, size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {  // zlib takes uInt lengths
    const uInt chunk = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = crc32(crc, data, chunk);
    data += chunk;
    size -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

std::vector<uint8_t> read_plan_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

uint32_t file_crc32(const std::string& path) {
  const std::vector<uint8_t> b = read_plan_file(path);
  return plan_crc32(b.data(), b.size());
}

void write_plan_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path + ": cannot write file");
}

std::vector<uint8_t> encode_plan(const PlanTable& p, std::vector<double>* quant_error) {
  auto refuse = [](PlanReason r, const std::string& m) {
    throw PlanFormatError(r, std::string("cannot write plan table (") + plan_reason_name(r) + "): " + m);
  };
  const size_t J = p.joint_count(), C = p.channels.size(), N = static_cast<size_t>(p.samples.rows());
  if (J < 1 || J > kPlanMaxJoints) refuse(PlanReason::BadJointCount, fmt("%zu joints, want 1..%zu", J, kPlanMaxJoints));
  for (const auto* v : {&p.upper, &p.velocity, &p.effort, &p.kp, &p.kd})
    if (v->size() != J) refuse(PlanReason::BadJointCount, "per-joint vectors (limits, kp, kd) differ in length");
  if (C < 1 || C > kPlanMaxChannels) refuse(PlanReason::BadChannelLayout, fmt("%zu channels, want 1..%zu", C, kPlanMaxChannels));
  if (static_cast<size_t>(p.samples.cols()) != C)
    refuse(PlanReason::BadChannelLayout, fmt("samples have %td columns for %zu channels", p.samples.cols(), C));
  if (N < 1) refuse(PlanReason::SizeMismatch, "no samples");
  if (p.robot_name.empty() || p.robot_name.size() >= kPlanRobotNameBytes)
    refuse(PlanReason::BadField, fmt("robot name \"%s\" must have 1..31 characters", p.robot_name.c_str()));
  const size_t total = plan_size(J, C, N);
  if (total > std::numeric_limits<uint32_t>::max()) refuse(PlanReason::SizeMismatch, "table exceeds 4 GiB");

  std::vector<PlanChannel> chans = p.channels;
  if (quant_error) quant_error->assign(C, 0.0);
  std::vector<uint8_t> b(total, 0);
  const size_t jt = kPlanFixedHeaderBytes, ct = jt + kPlanJointRecordBytes * J, hs = ct + kPlanChannelRecordBytes * C;
  for (size_t c = 0; c < C; ++c) {
    PlanChannel& ch = chans[c];
    const Eigen::VectorXd x = p.samples.col(Eigen::Index(c));
    const std::string name = channel_name(ch);
    for (size_t k = 0; k < N; ++k)
      if (!std::isfinite(x[Eigen::Index(k)])) refuse(PlanReason::NonFinite, fmt("sample %zu of %s is not finite", k, name.c_str()));
    if (ch.scale == 0.0f) choose_quantisation(ch, x);
    if (!std::isfinite(ch.scale) || !std::isfinite(ch.offset))
      refuse(PlanReason::NonFinite, fmt("%s: scale or offset is not finite", name.c_str()));
    if (!(ch.scale > 0)) refuse(PlanReason::BadChannelLayout, fmt("%s: scale is not > 0", name.c_str()));
    const double sc = ch.scale, of = ch.offset;
    double worst = 0;
    for (size_t k = 0; k < N; ++k) {
      const double y = (x[Eigen::Index(k)] - of) / sc;
      if (!(std::fabs(y) <= kPlanRawMax + 0.5))
        refuse(PlanReason::ValueOutsideLimits,
               fmt("sample %zu of %s = %.9g outside the channel's range [%.9g, %.9g]", k, name.c_str(),
                   x[Eigen::Index(k)], of - sc * kPlanRawMax, of + sc * kPlanRawMax));
      const long raw = std::clamp(std::lround(y), -long(kPlanRawMax), long(kPlanRawMax));
      const double err = std::fabs(x[Eigen::Index(k)] - (of + sc * double(raw)));
      if (ch.kind == uint16_t(ChannelKind::ContactActive) && err != 0)
        refuse(PlanReason::ValueOutsideLimits, fmt("sample %zu of %s is not 0 or 1", k, name.c_str()));
      worst = std::max(worst, err);
      put_u16(&b[hs + 2 * (C * k + c)], static_cast<uint16_t>(static_cast<int16_t>(raw)));
    }
    if (quant_error) (*quant_error)[c] = worst;
    uint8_t* r = &b[ct + kPlanChannelRecordBytes * c];
    put_u16(r, ch.kind);
    put_u16(r + 2, ch.index);
    const KindInfo ki = kind_info(ch.kind);
    put_u16(r + 4, static_cast<uint16_t>(ki.unit));  // unknown kinds are refused below
    put_f32(r + 8, ch.scale);
    put_f32(r + 12, ch.offset);
  }
  put_u32(&b[kOffMagic], kPlanMagic);
  put_u16(&b[kOffVersion], kPlanVersion);
  put_u32(&b[kOffTotalSize], static_cast<uint32_t>(total));
  put_u32(&b[kOffHeaderSize], static_cast<uint32_t>(hs));
  put_u32(&b[kOffIdentity], p.robot_identity);
  std::memcpy(&b[kOffName], p.robot_name.data(), p.robot_name.size());
  put_u32(&b[kOffPeriod], p.period_us);
  put_u32(&b[kOffSampleCount], static_cast<uint32_t>(N));
  put_u16(&b[kOffJointCount], static_cast<uint16_t>(J));
  put_u16(&b[kOffChannelCount], static_cast<uint16_t>(C));
  put_u32(&b[kOffJointTable], static_cast<uint32_t>(jt));
  put_u32(&b[kOffChannelTable], static_cast<uint32_t>(ct));
  put_u32(&b[kOffRowBytes], static_cast<uint32_t>(2 * C));
  put_f32(&b[kOffBoxKp], p.box_kp);
  put_f32(&b[kOffBoxKd], p.box_kd);
  for (size_t j = 0; j < J; ++j) {
    const float f[6] = {p.lower[j], p.upper[j], p.velocity[j], p.effort[j], p.kp[j], p.kd[j]};
    for (size_t i = 0; i < 6; ++i) put_f32(&b[jt + kPlanJointRecordBytes * j + 4 * i], f[i]);
  }
  put_u32(&b[total - 4], plan_crc32(b.data(), total - 4));
  // Whatever the reader would refuse, the writer refuses (same reason, same message).
  const Failure f = validate(b.data(), b.size(), 0, 0, nullptr);
  if (f.reason != PlanReason::Ok)
    throw PlanFormatError(f.reason, std::string("cannot write plan table (") + plan_reason_name(f.reason) + "): " + f.message);
  return b;
}

PlanTable decode_plan(const uint8_t* data, size_t size, uint32_t expected_identity, size_t expected_joints) {
  PlanTable t;
  const Failure f = validate(data, size, expected_identity, expected_joints, &t);
  if (f.reason != PlanReason::Ok) throw_failure(f);
  return t;
}

PlanTable decode_plan(const std::vector<uint8_t>& bytes, uint32_t expected_identity, size_t expected_joints) {
  return decode_plan(bytes.data(), bytes.size(), expected_identity, expected_joints);
}

PlanCheck check_plan(const std::vector<uint8_t>& bytes, uint32_t expected_identity, size_t expected_joints) {
  const Failure f = validate(bytes.data(), bytes.size(), expected_identity, expected_joints, nullptr);
  return {f.reason, f.message};
}

std::string inspect_plan(const std::vector<uint8_t>& bytes, bool csv, uint32_t expected_identity,
                         size_t expected_joints) {
  PlanTable t;
  const Failure f = validate(bytes.data(), bytes.size(), expected_identity, expected_joints, &t);
  const bool ok = f.reason == PlanReason::Ok;
  std::ostringstream o;
  if (csv) {
    if (!ok) throw_failure(f);
    o << "t_s";
    for (const auto& c : t.channels) o << ',' << channel_name(c);
    o << '\n';
    for (Eigen::Index k = 0; k < t.samples.rows(); ++k) {
      o << fmt("%.17g", double(uint64_t(k) * t.period_us) / 1e6);  // as Plan.t in Python
      for (Eigen::Index c = 0; c < t.samples.cols(); ++c) o << fmt(",%.17g", t.samples(k, c));
      o << '\n';
    }
    return o.str();
  }
  const uint8_t* d = bytes.data();
  const size_t n = bytes.size();
  o << fmt("plan table: %zu bytes (format reference: docs/plan-format.md)\n", n);
  if (n >= kPlanFixedHeaderBytes) {
    char name[kPlanRobotNameBytes + 1] = {};
    for (size_t i = 0; i < kPlanRobotNameBytes; ++i) {
      const char ch = static_cast<char>(d[kOffName + i]);
      name[i] = (ch == 0 || (ch >= 0x20 && ch <= 0x7e)) ? ch : '?';
    }
    const uint32_t period = get_u32(d + kOffPeriod), N = get_u32(d + kOffSampleCount);
    o << "header\n";
    o << fmt("  magic            %c%c%c%c (0x%08x)\n", std::isprint(d[0]) ? d[0] : '?', std::isprint(d[1]) ? d[1] : '?',
             std::isprint(d[2]) ? d[2] : '?', std::isprint(d[3]) ? d[3] : '?', get_u32(d));
    o << fmt("  format version   %u (flags 0x%04x)\n", get_u16(d + kOffVersion), get_u16(d + kOffFlags));
    o << fmt("  total size       %u bytes\n", get_u32(d + kOffTotalSize));
    o << fmt("  header size      %u bytes (joint table @%u, channel table @%u, samples @%u, row %u bytes)\n",
             get_u32(d + kOffHeaderSize), get_u32(d + kOffJointTable), get_u32(d + kOffChannelTable),
             get_u32(d + kOffHeaderSize), get_u32(d + kOffRowBytes));
    o << fmt("  robot            \"%s\", identity 0x%08x\n", name, get_u32(d + kOffIdentity));
    o << fmt("  joints           %u\n", get_u16(d + kOffJointCount));
    o << fmt("  channels         %u\n", get_u16(d + kOffChannelCount));
    o << fmt("  samples          %u every %u us", N, period);
    if (period) o << fmt(" (%.6g Hz, %.6g s)", 1e6 / period, double(N ? N - 1 : 0) * period * 1e-6);
    o << '\n';
    o << fmt("  box servo        kp %.9g, kd %.9g\n", get_f32(d + kOffBoxKp), get_f32(d + kOffBoxKd));
    o << fmt("  crc-32           0x%08x (stored in the last 4 bytes)\n", get_u32(d + n - 4));
  }
  o << "checks\n";
  for (int s = 0; s < kStageCount; ++s) {
    if (s < f.stage) o << "  ok    " << kStages[s] << '\n';
    else if (s == f.stage && !ok)
      o << "  FAIL  " << kStages[s] << ": " << plan_reason_name(f.reason) << " (" << int(f.reason) << "): " << f.message
        << '\n';
    else o << "  --    " << kStages[s] << " (not reached)\n";
  }
  o << (ok ? "result: valid\n" : fmt("result: refused, reason %d %s\n", int(f.reason), plan_reason_name(f.reason)));
  if (!ok) return o.str();
  o << "joints\n";
  o << fmt("  %3s %12s %12s %12s %12s %12s %12s\n", "j", "lower rad", "upper rad", "vel rad/s", "effort N m", "kp", "kd");
  for (size_t j = 0; j < t.joint_count(); ++j)
    o << fmt("  %3zu %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", j, t.lower[j], t.upper[j], t.velocity[j],
             t.effort[j], t.kp[j], t.kd[j]);
  o << "channels (value = offset + scale * raw; quantisation error <= scale/2)\n";
  o << fmt("  %3s %-22s %4s %-8s %13s %13s %13s %13s %13s %13s\n", "#", "name", "kind", "unit", "scale", "offset",
           "first", "min", "max", "last");
  const Eigen::Index last = t.samples.rows() - 1;
  for (size_t c = 0; c < t.channels.size(); ++c) {
    const PlanChannel& ch = t.channels[c];
    const auto col = t.samples.col(Eigen::Index(c));
    o << fmt("  %3zu %-22s %4u %-8s %13.6g %13.6g %13.6g %13.6g %13.6g %13.6g\n", c, channel_name(ch).c_str(), ch.kind,
             unit_name(channel_kind_unit(ch.kind)), ch.scale, ch.offset, col[0], col.minCoeff(), col.maxCoeff(),
             col[last]);
  }
  return o.str();
}

}  // namespace exemplar
