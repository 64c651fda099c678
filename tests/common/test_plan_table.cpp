// Plan table (docs/plan-format.md): exact round trips, the stated quantisation error,
// every single-bit flip and every truncation refused, each reason code reachable, and
// (when EXEMPLAR_PLAN_FIXTURE_DIR is set) fixture files for tests/python/test_plan_table.py.
#include "exemplar/common/plan_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

using namespace exemplar;

namespace {

constexpr uint32_t kIdentity = 0x5A17C0DEu;

uint16_t u16(ChannelKind k) { return static_cast<uint16_t>(k); }

// A plan shaped like the shipped demonstration: `joints` joints, `n` samples at 100 Hz,
// every channel kind of the standard layout with realistic ranges (docs, "Quantisation
// error"): q spans ~5 rad and touches joint 0's limits exactly, one q is constant.
PlanTable synthetic_plan(size_t joints, size_t n, std::vector<PlanChannel> layout = {}) {
  PlanTable p;
  p.robot_name = "sarcos-db-upper";
  p.robot_identity = kIdentity;
  p.period_us = 10000;
  for (size_t j = 0; j < joints; ++j) {
    p.lower.push_back(-2.5f - 0.01f * float(j));
    p.upper.push_back(2.5f + 0.01f * float(j));
    p.velocity.push_back(6.0f);
    p.effort.push_back(150.0f);
    p.kp.push_back(40.0f + float(j));
    p.kd.push_back(2.0f);
  }
  p.box_kp = 25.0f;
  p.box_kd = 3.5f;
  p.channels = layout.empty() ? standard_layout(joints) : layout;
  p.samples.resize(Eigen::Index(n), Eigen::Index(p.channels.size()));
  for (size_t k = 0; k < n; ++k) {
    const double s = double(k) / double(std::max<size_t>(n - 1, 1));  // 0..1
    for (size_t c = 0; c < p.channels.size(); ++c) {
      const PlanChannel& ch = p.channels[c];
      const double i = ch.index, ph = 2 * M_PI * s + 0.3 * i;
      double v = 0;
      switch (static_cast<ChannelKind>(ch.kind)) {
        case ChannelKind::Q:
          v = ch.index == 0 ? (s < 0.5 ? double(p.lower[0]) + (2.5 - double(p.lower[0])) * 2 * s
                                       : 2.5 + (double(p.upper[0]) - 2.5) * (2 * s - 1))  // lower .. upper
              : ch.index == 1 ? 0.3  // constant
                              : 2.4 * std::sin(ph);
          break;
        case ChannelKind::Qd: v = 5.0 * std::cos(ph); break;
        case ChannelKind::TauId: v = 60.0 * std::sin(ph + 1); break;
        case ChannelKind::TauContact: v = 40.0 * std::cos(ph + 2); break;
        case ChannelKind::BoxTheta: v = M_PI / 2 * (3 * s * s - 2 * s * s * s); break;
        case ChannelKind::BoxThetad: v = M_PI / 2 * (6 * s - 6 * s * s) * 0.333; break;
        case ChannelKind::HandForce: v = 100.0 * std::sin(ph + i); break;
        case ChannelKind::BoxTorque: v = 25.0 * std::sin(M_PI * s); break;
        case ChannelKind::ForceTorqueRatio: v = 20.0 * (1 + std::sin(ph)); break;
        case ChannelKind::ContactActive: v = (s > 0.05 && s < 0.95) ? 1 : 0; break;
      }
      p.samples(Eigen::Index(k), Eigen::Index(c)) = v;
    }
  }
  return p;
}

PlanReason reason_of(const std::vector<uint8_t>& b, uint32_t id = 0) {
  return check_plan(b, id).reason;
}
PlanReason reason_of(const uint8_t* d, size_t n) {
  try {
    decode_plan(d, n);
  } catch (const PlanFormatError& e) {
    return e.reason();
  }
  return PlanReason::Ok;
}

// Patches a little-endian field and recomputes the trailing CRC, so the defect is what
// the later checks see.
void patch_u32(std::vector<uint8_t>& b, size_t off, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[off + size_t(i)] = uint8_t(v >> (8 * i));
}
void patch_u16(std::vector<uint8_t>& b, size_t off, uint16_t v) {
  b[off] = uint8_t(v);
  b[off + 1] = uint8_t(v >> 8);
}
void patch_f32(std::vector<uint8_t>& b, size_t off, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  patch_u32(b, off, v);
}
void fix_crc(std::vector<uint8_t>& b) { patch_u32(b, b.size() - 4, plan_crc32(b.data(), b.size() - 4)); }

// The reason each single-bit flip must give: the fields read before the CRC name
// their own defect, every other byte is caught by the CRC.
PlanReason flip_reason(size_t byte) {
  if (byte < 4) return PlanReason::BadMagic;
  if (byte < 6) return PlanReason::UnsupportedVersion;
  if (byte >= 8 && byte < 12) return PlanReason::SizeMismatch;
  return PlanReason::CrcMismatch;
}

std::string fmt_hex(uint8_t v) {
  static const char* d = "0123456789abcdef";
  return {d[v >> 4], d[v & 15]};
}

}  // namespace

TEST(PlanTable, CrcIsZlibsIeeeCrc32) {
  const char* s = "123456789";
  EXPECT_EQ(plan_crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(PlanTable, StandardLayoutAndShippedSizeFitIn64KiB) {
  const auto layout = standard_layout(17);
  ASSERT_EQ(layout.size(), 81u);
  EXPECT_EQ(channel_name(layout[0]), "q[0]");
  EXPECT_EQ(channel_name(layout[68]), "box_theta[0]");
  EXPECT_EQ(channel_name(layout[80]), "contact_active[1]");
  EXPECT_EQ(plan_size(17, 81, 301), 50568u);  // docs/plan-format.md, "Worked size example"
  EXPECT_LE(plan_size(17, 81, 393), 65536u);  // the most samples under 64 KiB
  EXPECT_GT(plan_size(17, 81, 394), 65536u);
  const auto bytes = encode_plan(synthetic_plan(17, 301));
  EXPECT_EQ(bytes.size(), 50568u);
  EXPECT_EQ(bytes.size() % 4, 0u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "EXPL");
}

TEST(PlanTable, FixedHeaderMatchesTheDocumentsTestVector) {
  // docs/plan-format.md, "Test vector": the 96-byte fixed header of synthetic_plan(3, 9).
  const std::string want =
      "4558504c010000000004000038020000dec0175a736172636f732d64622d7570"
      "7065720000000000000000000000000000000000102700000900000003001900"
      "60000000a8000000320000000000c84100006040000000000000000000000000";
  const auto b = encode_plan(synthetic_plan(3, 9));
  std::string got;
  for (size_t i = 0; i < kPlanFixedHeaderBytes; ++i) got += fmt_hex(b[i]);
  EXPECT_EQ(got, want);
}

TEST(PlanTable, RoundTripIsExactQuantisationWithinStatedError) {
  const PlanTable x = synthetic_plan(17, 301);
  std::vector<double> qe;
  const auto bytes = encode_plan(x, &qe);
  const PlanTable t = decode_plan(bytes, kIdentity, 17);
  EXPECT_EQ(t.robot_name, x.robot_name);
  EXPECT_EQ(t.robot_identity, x.robot_identity);
  EXPECT_EQ(t.period_us, x.period_us);
  EXPECT_EQ(t.lower, x.lower);
  EXPECT_EQ(t.upper, x.upper);
  EXPECT_EQ(t.velocity, x.velocity);
  EXPECT_EQ(t.effort, x.effort);
  EXPECT_EQ(t.kp, x.kp);
  EXPECT_EQ(t.kd, x.kd);
  EXPECT_EQ(t.box_kp, x.box_kp);
  EXPECT_EQ(t.box_kd, x.box_kd);
  ASSERT_EQ(t.channels.size(), x.channels.size());
  ASSERT_EQ(t.samples.rows(), x.samples.rows());
  ASSERT_EQ(qe.size(), x.channels.size());
  for (size_t c = 0; c < t.channels.size(); ++c) {
    const PlanChannel& ch = t.channels[c];
    EXPECT_EQ(ch.kind, x.channels[c].kind);
    EXPECT_EQ(ch.index, x.channels[c].index);
    const double sc = ch.scale, of = ch.offset;
    double worst = 0;
    for (Eigen::Index k = 0; k < t.samples.rows(); ++k) {
      const double xv = x.samples(k, Eigen::Index(c)), tv = t.samples(k, Eigen::Index(c));
      // decode(encode(x)) is exactly the quantised x, within scale/2 of x.
      const double q = of + sc * std::round((xv - of) / sc);
      ASSERT_EQ(tv, q) << channel_name(ch) << " sample " << k;
      ASSERT_LE(std::fabs(tv - xv), 0.5 * sc * (1 + 1e-12) + 1e-300) << channel_name(ch);
      worst = std::max(worst, std::fabs(tv - xv));
    }
    EXPECT_EQ(qe[c], worst) << channel_name(ch);
    if (ch.kind == u16(ChannelKind::ContactActive)) {
      EXPECT_EQ(qe[c], 0.0);
    } else if (ch.kind != u16(ChannelKind::Q) || ch.index != 1) {  // ranged: the int16 range is used
      const auto col = x.samples.col(Eigen::Index(c));
      const double range = col.maxCoeff() - col.minCoeff();
      EXPECT_LE(sc, range / 65534 * (1 + 1e-6)) << channel_name(ch);
      EXPECT_GE(sc, range / 65534 * (1 - 1e-6)) << channel_name(ch);
    }
  }
}

TEST(PlanTable, ReencodingADecodedTableGivesTheSameBytes) {
  const auto bytes = encode_plan(synthetic_plan(17, 301));
  EXPECT_EQ(encode_plan(decode_plan(bytes)), bytes);
  const auto small = encode_plan(synthetic_plan(3, 7));
  EXPECT_EQ(encode_plan(decode_plan(small)), small);
}

TEST(PlanTable, QuantisationErrorPerKindForRealisticRanges) {
  // The numbers quoted in docs/plan-format.md ("Quantisation error"): max |x - decoded|
  // for each kind over the ranges of make_plan; each is scale/2 = range/131068.
  const PlanTable x = synthetic_plan(17, 301);
  std::vector<double> qe;
  const auto bytes = encode_plan(x, &qe);
  const PlanTable t = decode_plan(bytes);
  std::map<uint16_t, double> worst, range;
  for (size_t c = 0; c < x.channels.size(); ++c) {
    const uint16_t k = x.channels[c].kind;
    const auto col = x.samples.col(Eigen::Index(c));
    worst[k] = std::max(worst[k], qe[c]);
    range[k] = std::max(range[k], col.maxCoeff() - col.minCoeff());
    EXPECT_LE(qe[c], 0.5 * t.channels[c].scale * (1 + 1e-12));
  }
  for (const auto& [k, w] : worst) {
    std::printf("  %-20s range %10.4g %-8s max error %.3g (bound range/131068 = %.3g)\n", channel_kind_name(k),
                range[k], unit_name(channel_kind_unit(k)), w, range[k] / 131068);
    EXPECT_LE(w, range[k] / 131068 * (1 + 1e-6) + 1e-300);
  }
}

TEST(PlanTable, EverySingleBitFlipOfASmallTableIsRefused) {
  // Exhaustive: all 8 x size flips of a table with every channel kind (~1.5 KB).
  auto b = encode_plan(synthetic_plan(3, 9));
  ASSERT_EQ(b.size(), plan_size(3, 25, 9));
  for (size_t i = 0; i < b.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      b[i] ^= uint8_t(1u << bit);
      ASSERT_EQ(reason_of(b.data(), b.size()), flip_reason(i)) << "byte " << i << " bit " << bit;
      b[i] ^= uint8_t(1u << bit);
    }
  EXPECT_EQ(reason_of(b.data(), b.size()), PlanReason::Ok);
}

TEST(PlanTable, EverySingleBitFlipOfTheShippedSizeHeaderAndAStrideOfSamplesIsRefused) {
  // All 405k flips of a 50.6 KB table would cost ~7 s of CRC (each decode re-reads the
  // file); CRC-32 detects every single-bit error by construction, and the exhaustive
  // test above exercises every code path. Here: every bit of the header (all fields,
  // joint and channel tables), every bit of the CRC, and one bit of every 5th sample
  // byte, cycling through the bit positions (~14k + 32 + 10k decodes, ~0.3 s).
  auto b = encode_plan(synthetic_plan(17, 301));
  const size_t hs = plan_size(17, 81, 0) - 4;
  auto flip = [&](size_t i, int bit) {
    b[i] ^= uint8_t(1u << bit);
    ASSERT_EQ(reason_of(b.data(), b.size()), flip_reason(i)) << "byte " << i << " bit " << bit;
    b[i] ^= uint8_t(1u << bit);
  };
  for (size_t i = 0; i < hs; ++i)
    for (int bit = 0; bit < 8; ++bit) flip(i, bit);
  for (size_t i = b.size() - 4; i < b.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) flip(i, bit);
  for (size_t i = hs; i < b.size() - 4; i += 5) flip(i, int(i % 8));
  EXPECT_EQ(reason_of(b.data(), b.size()), PlanReason::Ok);
}

TEST(PlanTable, EveryTruncationAndAnyTrailingByteIsRefused) {
  auto b = encode_plan(synthetic_plan(17, 301));
  for (size_t len = 0; len < b.size(); ++len)
    ASSERT_EQ(reason_of(b.data(), len), PlanReason::SizeMismatch) << "length " << len;
  for (int extra = 1; extra <= 8; ++extra) {
    auto longer = b;
    longer.resize(b.size() + size_t(extra), 0);
    EXPECT_EQ(reason_of(longer), PlanReason::SizeMismatch);
  }
}

TEST(PlanTable, RobotAndJointCountMismatchRefused) {
  const auto b = encode_plan(synthetic_plan(17, 20));
  EXPECT_EQ(reason_of(b, kIdentity), PlanReason::Ok);
  EXPECT_EQ(reason_of(b, kIdentity + 1), PlanReason::RobotMismatch);
  EXPECT_EQ(check_plan(b, 0, 16).reason, PlanReason::BadJointCount);
  try {
    decode_plan(b, 0x12345678u);
    FAIL() << "robot mismatch accepted";
  } catch (const PlanFormatError& e) {
    EXPECT_EQ(e.reason(), PlanReason::RobotMismatch);
    EXPECT_NE(std::string(e.what()).find("0x5a17c0de"), std::string::npos) << e.what();
  }
}

TEST(PlanTable, NonFiniteRefusedByWriterAndReader) {
  PlanTable p = synthetic_plan(4, 10);
  p.samples(3, 5) = std::nan("");
  try {
    encode_plan(p);
    FAIL() << "NaN sample accepted";
  } catch (const PlanFormatError& e) {
    EXPECT_EQ(e.reason(), PlanReason::NonFinite);
    EXPECT_NE(std::string(e.what()).find("qd[1]"), std::string::npos) << e.what();
  }
  p = synthetic_plan(4, 10);
  p.kp[2] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(encode_plan(p), PlanFormatError);
  p = synthetic_plan(4, 10);
  p.box_kd = std::nanf("");
  EXPECT_THROW(encode_plan(p), PlanFormatError);
  // In a file whose CRC is right: NaN in each kind of header float.
  const auto good = encode_plan(synthetic_plan(4, 10));
  const size_t jt = kPlanFixedHeaderBytes, ct = jt + 4 * kPlanJointRecordBytes;
  for (size_t off : {size_t(76), size_t(80), jt, jt + 4, jt + 3 * 24 + 20, ct + 8, ct + 16 * 5 + 12}) {
    auto b = good;
    patch_f32(b, off, std::nanf(""));
    fix_crc(b);
    EXPECT_EQ(reason_of(b), PlanReason::NonFinite) << "offset " << off;
    patch_f32(b, off, -std::numeric_limits<float>::infinity());
    fix_crc(b);
    EXPECT_EQ(reason_of(b), PlanReason::NonFinite) << "offset " << off;
  }
}

TEST(PlanTable, EachDefectBehindAGoodCrcGetsItsReason) {
  const auto good = encode_plan(synthetic_plan(4, 10));
  const size_t J = 4, C = 29, jt = 96, ct = jt + 24 * J, hs = ct + 16 * C;
  auto with = [&](const std::function<void(std::vector<uint8_t>&)>& edit) {
    auto b = good;
    edit(b);
    fix_crc(b);
    return reason_of(b);
  };
  EXPECT_EQ(with([](auto&) {}), PlanReason::Ok);
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 4, 2); }), PlanReason::UnsupportedVersion);
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 6, 1); }), PlanReason::BadField);      // flags
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 88, 1); }), PlanReason::BadField);     // reserved
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 60, 0); }), PlanReason::BadJointCount);
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 60, 65); }), PlanReason::BadJointCount);
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 60, 5); }), PlanReason::SizeMismatch);  // offsets disagree
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 62, 0); }), PlanReason::BadChannelLayout);
  EXPECT_EQ(with([](auto& b) { patch_u16(b, 62, 28); }), PlanReason::SizeMismatch);
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 12, 0); }), PlanReason::SizeMismatch);  // header_size
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 64, 100); }), PlanReason::SizeMismatch);
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 72, 60); }), PlanReason::SizeMismatch);  // row_bytes
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 56, 9); }), PlanReason::SizeMismatch);   // sample_count
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 56, 0); }), PlanReason::SizeMismatch);
  EXPECT_EQ(with([](auto& b) { patch_u32(b, 52, 0); }), PlanReason::BadField);  // period
  EXPECT_EQ(with([](auto& b) { std::memset(&b[20], 'a', 32); }), PlanReason::BadField);
  EXPECT_EQ(with([](auto& b) { b[20] = 0; }), PlanReason::BadField);   // empty name
  EXPECT_EQ(with([](auto& b) { b[40] = 'x'; }), PlanReason::BadField);  // junk after the NUL
  EXPECT_EQ(with([](auto& b) { b[21] = 0x07; }), PlanReason::BadField);
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, jt, 3.0f); }), PlanReason::BadField);  // lower > upper
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, jt + 8, 0.0f); }), PlanReason::BadField);  // velocity 0
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, jt + 16, -1.0f); }), PlanReason::BadField);  // kp < 0
  EXPECT_EQ(with([](auto& b) { patch_f32(b, 76, -1.0f); }), PlanReason::BadField);  // box_kp < 0
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, ct, 99); }), PlanReason::BadChannelLayout);  // unknown kind
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, ct, 0); }), PlanReason::BadChannelLayout);
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, ct + 2, 4); }), PlanReason::BadChannelLayout);  // q[4] of 4 joints
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, ct + 2, 1); }), PlanReason::BadChannelLayout);  // q[1] twice
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, ct + 4, 2); }), PlanReason::BadChannelLayout);  // unit
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, ct + 6, 1); }), PlanReason::BadChannelLayout);  // reserved
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, ct + 8, 0.0f); }), PlanReason::BadChannelLayout);
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, ct + 8, -1e-4f); }), PlanReason::BadChannelLayout);
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, ct + 16 * (C - 1) + 12, 0.5f); }), PlanReason::BadChannelLayout);
  // Values: q[0] of sample 0 is at the lower limit; lift the limit well above it.
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, jt, -2.0f); }), PlanReason::ValueOutsideLimits);
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, hs + 2 * 3, 0x8000); }), PlanReason::ValueOutsideLimits);  // raw -32768
  EXPECT_EQ(with([&](auto& b) { patch_u16(b, hs + 2 * (C - 1), 2); }), PlanReason::ValueOutsideLimits);  // contact 2
  EXPECT_EQ(with([&](auto& b) { patch_f32(b, jt + 12, 1.0f); }), PlanReason::ValueOutsideLimits);  // effort 1 N m
}

TEST(PlanTable, NonZeroSamplePaddingRefused) {
  // 3 channels x 3 samples = 18 bytes of samples, 2 of padding.
  const std::vector<PlanChannel> layout = {{u16(ChannelKind::Q), 0}, {u16(ChannelKind::BoxTheta), 0},
                                           {u16(ChannelKind::ContactActive), 0}};
  auto b = encode_plan(synthetic_plan(1, 3, layout));
  ASSERT_EQ(b.size(), 96u + 24 + 48 + 20 + 4);
  EXPECT_EQ(reason_of(b), PlanReason::Ok);
  b[b.size() - 5] = 1;
  fix_crc(b);
  EXPECT_EQ(reason_of(b), PlanReason::BadField);
}

TEST(PlanTable, WriterRefusesWhatTheReaderWould) {
  auto reason_enc = [](const PlanTable& p) {
    try {
      encode_plan(p);
    } catch (const PlanFormatError& e) {
      return e.reason();
    }
    return PlanReason::Ok;
  };
  PlanTable p = synthetic_plan(4, 10);
  p.samples(4, 2) = 2.6;  // q[2] beyond its upper limit 2.52
  EXPECT_EQ(reason_enc(p), PlanReason::ValueOutsideLimits);
  p = synthetic_plan(4, 10);
  p.samples(4, 4 + 1) = 6.01;  // qd[1] beyond 6 rad/s
  EXPECT_EQ(reason_enc(p), PlanReason::ValueOutsideLimits);
  p = synthetic_plan(4, 10);
  // 4 joints: q 0-3, qd 4-7, tau_id 8-11, tau_contact 12-15, box_theta 16, box_thetad 17,
  // hand_force 18-23, box_torque 24, force_torque_ratio 25-26, contact_active 27-28.
  for (Eigen::Index k = 0; k < 10; ++k) {  // each within 150 N m, their sum is not
    p.samples(k, 8) = 100;
    p.samples(k, 12) = 100;
  }
  EXPECT_EQ(reason_enc(p), PlanReason::ValueOutsideLimits);
  p = synthetic_plan(4, 10);
  p.samples(5, Eigen::Index(p.channels.size()) - 1) = 0.5;
  EXPECT_EQ(reason_enc(p), PlanReason::ValueOutsideLimits);
  p = synthetic_plan(4, 10);
  p.samples(5, 16) = -0.1;  // box_theta may be negative
  EXPECT_EQ(reason_enc(p), PlanReason::Ok);
  p.samples(5, 25) = -0.1;  // force_torque_ratio[0] may not
  EXPECT_EQ(reason_enc(p), PlanReason::ValueOutsideLimits);
  p = synthetic_plan(4, 10);
  p.robot_name = std::string(32, 'r');
  EXPECT_EQ(reason_enc(p), PlanReason::BadField);
  p = synthetic_plan(4, 10);
  p.kd.pop_back();
  EXPECT_EQ(reason_enc(p), PlanReason::BadJointCount);
  p = synthetic_plan(4, 10);
  p.channels[3].kind = 77;
  EXPECT_EQ(reason_enc(p), PlanReason::BadChannelLayout);
  p = synthetic_plan(4, 10);
  p.channels[2].scale = 1e-6f;  // given scale too fine for the data
  p.channels[2].offset = 0.0f;
  EXPECT_EQ(reason_enc(p), PlanReason::ValueOutsideLimits);
}

TEST(PlanTable, InspectShowsHeaderChecksAndDump) {
  const auto b = encode_plan(synthetic_plan(17, 301));
  const std::string text = inspect_plan(b, false);
  for (const char* s : {"sarcos-db-upper", "0x5a17c0de", "301 every 10000 us", "result: valid", "box_theta[0]",
                        "contact_active[1]", "ok    crc-32"})
    EXPECT_NE(text.find(s), std::string::npos) << s << "\n" << text;
  const std::string csv = inspect_plan(b, true);
  std::istringstream in(csv);
  std::string line;
  size_t lines = 0;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t_s,q[0],q[1],", 0), 0u);
  EXPECT_EQ(std::count(line.begin(), line.end(), ','), 81);
  ++lines;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 302u);

  auto bad = b;
  bad[5000] ^= 4;
  const std::string broken = inspect_plan(bad, false);
  EXPECT_NE(broken.find("FAIL  crc-32: crc_mismatch (4)"), std::string::npos) << broken;
  EXPECT_NE(broken.find("result: refused"), std::string::npos);
  EXPECT_THROW(inspect_plan(bad, true), PlanFormatError);
  EXPECT_NE(inspect_plan(std::vector<uint8_t>(b.begin(), b.begin() + 10), false).find("size_mismatch"),
            std::string::npos);
  EXPECT_NE(inspect_plan(b, false, 1).find("robot_mismatch"), std::string::npos);
}

// Not a check: writes the fixtures of tests/python/test_plan_table.py when asked.
TEST(PlanTableFixture, WriteFilesForPython) {
  const char* dir = std::getenv("EXEMPLAR_PLAN_FIXTURE_DIR");
  if (!dir || !*dir) GTEST_SKIP() << "EXEMPLAR_PLAN_FIXTURE_DIR not set";
  const std::string d(dir);
  for (const auto& [name, plan] : {std::pair<std::string, PlanTable>{"shipped", synthetic_plan(17, 301)},
                                   std::pair<std::string, PlanTable>{"small", synthetic_plan(3, 9)}}) {
    std::vector<double> qe;
    const auto bytes = encode_plan(plan, &qe);
    write_plan_file(d + "/" + name + ".bin", bytes);
    std::ofstream dec(d + "/" + name + "_decoded.csv");
    dec << inspect_plan(bytes, true);  // the C++ reader's numbers, %.17g
    std::ofstream src(d + "/" + name + "_input.csv");
    src.precision(17);
    for (Eigen::Index k = 0; k < plan.samples.rows(); ++k)
      for (Eigen::Index c = 0; c < plan.samples.cols(); ++c)
        src << plan.samples(k, c) << (c + 1 < plan.samples.cols() ? ',' : '\n');
    std::ofstream err(d + "/" + name + "_quant_error.txt");
    err.precision(17);
    for (double e : qe) err << e << '\n';
    ASSERT_TRUE(dec && src && err);
  }
  std::ofstream meta(d + "/meta.txt");
  meta << "robot_name=sarcos-db-upper\nrobot_identity=" << kIdentity << "\nperiod_us=10000\n";
}
