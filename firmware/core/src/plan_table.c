/* Plan table validation, in the order and with the reason codes of
 * docs/plan-format.md ("Validation"): the fields read before the CRC are only
 * those needed to find it; everything after reads CRC-verified bytes. */
#include "exemplar_fw/plan_table.h"

#include <math.h>
#include <string.h>

#include "exemplar_fw/plan_crc.h"

#define FIXED_HEADER 96u
#define JOINT_RECORD 24u
#define CHANNEL_RECORD 16u
#define NAME_BYTES 32u
#define MAGIC 0x4C505845u
#define VERSION 1u
#define RAW_MIN (-32767)
#define TWO_POW_M20 9.5367431640625e-07f /* 2^-20 */

/* Header field offsets. */
enum {
    OFF_MAGIC = 0, OFF_VERSION = 4, OFF_FLAGS = 6, OFF_TOTAL = 8, OFF_HEADER_SIZE = 12,
    OFF_IDENTITY = 16, OFF_NAME = 20, OFF_PERIOD = 52, OFF_SAMPLES = 56, OFF_JOINTS = 60,
    OFF_CHANNELS = 62, OFF_JOINT_TABLE = 64, OFF_CHANNEL_TABLE = 68, OFF_ROW_BYTES = 72,
    OFF_BOX_KP = 76, OFF_BOX_KD = 80, OFF_RESERVED = 84
};

/* Channel kinds and units. */
enum { K_Q = 1, K_QD, K_TAU_ID, K_TAU_CONTACT, K_BOX_THETA, K_BOX_THETAD, K_HAND_FORCE,
       K_BOX_TORQUE, K_RATIO, K_CONTACT, K_COUNT };
static const uint16_t k_unit[K_COUNT] = {0, 1, 2, 3, 3, 1, 2, 4, 3, 5, 0};

uint16_t fw_rd_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }

uint32_t fw_rd_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

int16_t fw_rd_i16(const uint8_t *p)
{
    const uint16_t u = fw_rd_u16(p);
    return u < 0x8000u ? (int16_t)u : (int16_t)((int32_t)u - 65536);
}

float fw_rd_f32(const uint8_t *p)
{
    const uint32_t u = fw_rd_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t index_count(uint32_t kind, uint32_t joints)
{
    switch (kind) {
    case K_Q: case K_QD: case K_TAU_ID: case K_TAU_CONTACT: return joints;
    case K_HAND_FORCE: return 6u;
    case K_RATIO: case K_CONTACT: return 2u;
    default: return 1u;
    }
}

static int slot_of(uint32_t kind, uint32_t index)
{
    const int i = (int)index;
    switch (kind) {
    case K_Q: return FW_SLOT_Q(i);
    case K_QD: return FW_SLOT_QD(i);
    case K_TAU_ID: return FW_SLOT_TAU_ID(i);
    case K_TAU_CONTACT: return FW_SLOT_TAU_CONTACT(i);
    case K_BOX_THETA: return FW_SLOT_BOX_THETA;
    case K_BOX_THETAD: return FW_SLOT_BOX_THETAD;
    case K_HAND_FORCE: return FW_SLOT_HAND_FORCE(i);
    case K_BOX_TORQUE: return FW_SLOT_BOX_TORQUE;
    case K_RATIO: return FW_SLOT_RATIO(i);
    default: return FW_SLOT_CONTACT(i);
    }
}

static float tolerance(float scale, float limit)
{
    const float a = fabsf(limit);
    return scale + (a > 1.0f ? a : 1.0f) * TWO_POW_M20;
}

/* The allowed interval of channel record r's values (docs: "value check"). */
static void value_range(const fw_plan_t *p, const uint8_t *r, float *lo, float *hi)
{
    const uint32_t kind = fw_rd_u16(r), j = fw_rd_u16(r + 2);
    const float scale = fw_rd_f32(r + 8);
    float l = -HUGE_VALF, h = HUGE_VALF;
    switch (kind) {
    case K_Q: l = p->joint[j].lower; h = p->joint[j].upper; break;
    case K_QD: l = -p->joint[j].velocity; h = p->joint[j].velocity; break;
    case K_TAU_ID: case K_TAU_CONTACT: l = -p->joint[j].effort; h = p->joint[j].effort; break;
    case K_RATIO: *lo = -tolerance(scale, 0.0f); *hi = HUGE_VALF; return;
    case K_CONTACT: *lo = 0.0f; *hi = 1.0f; return;
    default: *lo = l; *hi = h; return;
    }
    *lo = l - tolerance(scale, l);
    *hi = h + tolerance(scale, h);
}

static fw_plan_reason_t fail(fw_plan_t *out, fw_plan_reason_t r)
{
    memset(out, 0, sizeof *out);
    return r;
}

fw_plan_reason_t fw_plan_check_start(const uint8_t *d, uint32_t available)
{
    if (available < OFF_VERSION + 2u) return FW_PLAN_OK;
    if (fw_rd_u32(d + OFF_MAGIC) != MAGIC) return FW_PLAN_BAD_MAGIC;
    if (fw_rd_u16(d + OFF_VERSION) != VERSION) return FW_PLAN_UNSUPPORTED_VERSION;
    return FW_PLAN_OK;
}

fw_plan_reason_t fw_plan_parse(fw_plan_t *out, const uint8_t *d, uint32_t n, const fw_robot_t *robot,
                               const uint32_t *prefix_crc)
{
    uint32_t j, c, k, total, J, C, N, jt, ct, hs, len, padded, samples_bytes;
    uint64_t seen[K_COUNT];
    memset(out, 0, sizeof *out);

    /* 1-4: what is needed to find the CRC. */
    if (n < FIXED_HEADER) return fail(out, FW_PLAN_SIZE_MISMATCH);
    {
        const fw_plan_reason_t r = fw_plan_check_start(d, n);
        if (r != FW_PLAN_OK) return fail(out, r);
    }
    total = fw_rd_u32(d + OFF_TOTAL);
    if (total != n || total % 4u != 0u) return fail(out, FW_PLAN_SIZE_MISMATCH);
    /* 5: CRC. */
    {
        const uint32_t computed = prefix_crc ? *prefix_crc : plan_crc32(d, n - 4u);
        if (computed != fw_rd_u32(d + n - 4u)) return fail(out, FW_PLAN_CRC_MISMATCH);
        out->crc = computed;
    }
    /* 6: flags and reserved words. */
    if (fw_rd_u16(d + OFF_FLAGS) != 0u || fw_rd_u32(d + OFF_RESERVED) != 0u ||
        fw_rd_u32(d + OFF_RESERVED + 4) != 0u || fw_rd_u32(d + OFF_RESERVED + 8) != 0u)
        return fail(out, FW_PLAN_BAD_FIELD);
    /* 7: joint count, this robot's. */
    J = fw_rd_u16(d + OFF_JOINTS);
    if (J < 1u || J > FW_PLAN_MAX_TABLE_JOINTS || J != robot->joints || J > FW_MAX_JOINTS)
        return fail(out, FW_PLAN_BAD_JOINT_COUNT);
    /* 8: channel count. */
    C = fw_rd_u16(d + OFF_CHANNELS);
    if (C < 1u || C > FW_PLAN_MAX_CHANNELS) return fail(out, FW_PLAN_BAD_CHANNEL_LAYOUT);
    /* 9: offsets and sizes. */
    jt = FIXED_HEADER;
    ct = jt + JOINT_RECORD * J;
    hs = ct + CHANNEL_RECORD * C;
    N = fw_rd_u32(d + OFF_SAMPLES);
    if (fw_rd_u32(d + OFF_JOINT_TABLE) != jt || fw_rd_u32(d + OFF_CHANNEL_TABLE) != ct ||
        fw_rd_u32(d + OFF_HEADER_SIZE) != hs || fw_rd_u32(d + OFF_ROW_BYTES) != 2u * C || N < 1u)
        return fail(out, FW_PLAN_SIZE_MISMATCH);
    if (hs + 4u > n || N > (n - hs - 4u) / (2u * C)) return fail(out, FW_PLAN_SIZE_MISMATCH);
    samples_bytes = 2u * C * N;
    padded = (samples_bytes + 3u) & ~3u;
    if (hs + padded + 4u != n) return fail(out, FW_PLAN_SIZE_MISMATCH);
    /* 10: robot identity. */
    if (fw_rd_u32(d + OFF_IDENTITY) != robot->identity) return fail(out, FW_PLAN_ROBOT_MISMATCH);
    /* 11: name and period. */
    for (len = 0; len < NAME_BYTES && d[OFF_NAME + len] != 0u; ++len)
        if (d[OFF_NAME + len] < 0x20u || d[OFF_NAME + len] > 0x7Eu) return fail(out, FW_PLAN_BAD_FIELD);
    if (len == 0u || len == NAME_BYTES) return fail(out, FW_PLAN_BAD_FIELD);
    for (; len < NAME_BYTES; ++len)
        if (d[OFF_NAME + len] != 0u) return fail(out, FW_PLAN_BAD_FIELD);
    if (fw_rd_u32(d + OFF_PERIOD) == 0u) return fail(out, FW_PLAN_BAD_FIELD);
    /* 12: header floats finite. */
    out->box_kp = fw_rd_f32(d + OFF_BOX_KP);
    out->box_kd = fw_rd_f32(d + OFF_BOX_KD);
    if (!isfinite(out->box_kp) || !isfinite(out->box_kd)) return fail(out, FW_PLAN_NON_FINITE);
    for (j = 0; j < 6u * J; ++j)
        if (!isfinite(fw_rd_f32(d + jt + 4u * j))) return fail(out, FW_PLAN_NON_FINITE);
    for (c = 0; c < C; ++c)
        if (!isfinite(fw_rd_f32(d + ct + CHANNEL_RECORD * c + 8u)) ||
            !isfinite(fw_rd_f32(d + ct + CHANNEL_RECORD * c + 12u)))
            return fail(out, FW_PLAN_NON_FINITE);
    /* 13: limits and gains. */
    if (out->box_kp < 0.0f || out->box_kd < 0.0f) return fail(out, FW_PLAN_BAD_FIELD);
    for (j = 0; j < J; ++j) {
        fw_joint_record_t *r = &out->joint[j];
        const uint8_t *p = d + jt + JOINT_RECORD * j;
        r->lower = fw_rd_f32(p);
        r->upper = fw_rd_f32(p + 4);
        r->velocity = fw_rd_f32(p + 8);
        r->effort = fw_rd_f32(p + 12);
        r->kp = fw_rd_f32(p + 16);
        r->kd = fw_rd_f32(p + 20);
        if (!(r->lower <= r->upper) || !(r->velocity > 0.0f) || !(r->effort > 0.0f) || r->kp < 0.0f ||
            r->kd < 0.0f)
            return fail(out, FW_PLAN_BAD_FIELD);
    }
    /* 14: channel layout; then the channels this firmware requires. */
    memset(seen, 0, sizeof seen);
    for (c = 0; c < C; ++c) {
        const uint8_t *r = d + ct + CHANNEL_RECORD * c;
        const uint32_t kind = fw_rd_u16(r), index = fw_rd_u16(r + 2);
        const float scale = fw_rd_f32(r + 8), offset = fw_rd_f32(r + 12);
        fw_slot_t *s;
/* docs/plan-format.md: a contact channel's scale is exactly 1 and its offset
 * exactly 0 (raw 0/1 flags); the exact comparison is the rule, not a mistake. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wfloat-equal"
        if (kind < 1u || kind >= K_COUNT || index >= index_count(kind, J) || fw_rd_u16(r + 4) != k_unit[kind] ||
            fw_rd_u16(r + 6) != 0u || !(scale > 0.0f) ||
            (kind == K_CONTACT && (scale != 1.0f || offset != 0.0f)) || (seen[kind] >> index) & 1u)
            return fail(out, FW_PLAN_BAD_CHANNEL_LAYOUT);
#pragma GCC diagnostic pop
        seen[kind] |= (uint64_t)1u << index;
        s = &out->slot[slot_of(kind, index)];
        s->column = (uint16_t)c;
        s->scale = scale;
        s->offset = offset;
    }
    for (k = 1; k < K_COUNT; ++k) {
        const uint32_t count = index_count(k, J);
        const uint64_t all = count >= 64u ? ~(uint64_t)0u : (((uint64_t)1u << count) - 1u);
        if ((seen[k] & all) != all) return fail(out, FW_PLAN_BAD_CHANNEL_LAYOUT);
    }
    /* 15: sample padding. */
    for (k = hs + samples_bytes; k < hs + padded; ++k)
        if (d[k] != 0u) return fail(out, FW_PLAN_BAD_FIELD);
    /* 16: every sample, row by row; then each joint's torque sum of the row. */
    for (k = 0; k < N; ++k) {
        const uint8_t *row = d + hs + 2u * C * k;
        for (c = 0; c < C; ++c) {
            const uint8_t *r = d + ct + CHANNEL_RECORD * c;
            const int16_t raw = fw_rd_i16(row + 2u * c);
            const float v = fw_rd_f32(r + 12) + fw_rd_f32(r + 8) * (float)raw;
            float lo, hi;
            value_range(out, r, &lo, &hi);
            if (raw < RAW_MIN || !isfinite(v) || !(v >= lo && v <= hi)) return fail(out, FW_PLAN_VALUE_OUTSIDE_LIMITS);
        }
        for (j = 0; j < J; ++j) {
            const fw_slot_t *a = &out->slot[FW_SLOT_TAU_ID(j)], *b = &out->slot[FW_SLOT_TAU_CONTACT(j)];
            const float va = a->offset + a->scale * (float)fw_rd_i16(row + 2u * a->column);
            const float vb = b->offset + b->scale * (float)fw_rd_i16(row + 2u * b->column);
            const float e = out->joint[j].effort;
            if (fabsf(va + vb) > e + a->scale + tolerance(b->scale, e)) return fail(out, FW_PLAN_VALUE_OUTSIDE_LIMITS);
        }
    }
    out->bytes = d;
    out->total_size = n;
    out->identity = robot->identity;
    out->period_us = fw_rd_u32(d + OFF_PERIOD);
    out->sample_count = N;
    out->header_size = hs;
    out->row_bytes = 2u * C;
    out->joint_count = (uint16_t)J;
    out->channel_count = (uint16_t)C;
    return FW_PLAN_OK;
}

const char *fw_plan_reason_name(int reason)
{
    static const char *const names[] = {"ok", "bad_magic", "unsupported_version", "size_mismatch",
                                        "crc_mismatch", "robot_mismatch", "bad_joint_count",
                                        "bad_channel_layout", "non_finite", "value_outside_limits",
                                        "bad_field"};
    return reason >= 0 && reason <= 10 ? names[reason] : "unknown";
}
