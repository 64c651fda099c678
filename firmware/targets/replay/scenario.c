/* The scenario file's byte layout (scenario.h): little-endian fields written
 * and read one by one. */
#include "scenario.h"

#include <string.h>

static uint8_t *put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
    return p + 4;
}

static uint8_t *put_i64(uint8_t *p, int64_t v)
{
    const uint64_t u = (uint64_t)v;
    p = put_u32(p, (uint32_t)(u & 0xFFFFFFFFu));
    return put_u32(p, (uint32_t)(u >> 32));
}

static uint8_t *put_f32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    return put_u32(p, u);
}

static const uint8_t *get_u32(const uint8_t *p, uint32_t *v)
{
    *v = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
    return p + 4;
}

static const uint8_t *get_i32(const uint8_t *p, int32_t *v)
{
    uint32_t u;
    p = get_u32(p, &u);
    *v = (int32_t)u;
    return p;
}

static const uint8_t *get_i64(const uint8_t *p, int64_t *v)
{
    uint32_t lo, hi;
    p = get_u32(p, &lo);
    p = get_u32(p, &hi);
    *v = (int64_t)(((uint64_t)hi << 32) | lo);
    return p;
}

static const uint8_t *get_f32(const uint8_t *p, float *v)
{
    uint32_t u;
    p = get_u32(p, &u);
    memcpy(v, &u, sizeof *v);
    return p;
}

size_t sc_step_bytes(uint32_t joints) { return 52u + 16u * (size_t)joints; }

void sc_put_header(uint8_t *p, const sc_header_t *h)
{
    p = put_u32(p, SC_MAGIC);
    p = put_u32(p, SC_VERSION);
    p = put_u32(p, h->joints);
    p = put_u32(p, h->identity);
    p = put_u32(p, h->plan_bytes);
    p = put_u32(p, h->plan_crc);
    p = put_u32(p, h->steps);
    p = put_i64(p, h->period_ns);
    (void)put_i64(p, h->approach_ns);
}

int sc_get_header(const uint8_t *p, sc_header_t *h)
{
    uint32_t magic, version;
    p = get_u32(p, &magic);
    p = get_u32(p, &version);
    p = get_u32(p, &h->joints);
    p = get_u32(p, &h->identity);
    p = get_u32(p, &h->plan_bytes);
    p = get_u32(p, &h->plan_crc);
    p = get_u32(p, &h->steps);
    p = get_i64(p, &h->period_ns);
    (void)get_i64(p, &h->approach_ns);
    return magic == SC_MAGIC && version == SC_VERSION && h->joints >= 1u && h->joints <= FW_MAX_JOINTS ? 0 : -1;
}

void sc_put_step(uint8_t *p, const sc_step_t *s, uint32_t joints)
{
    uint32_t j;
    p = put_u32(p, (uint32_t)s->command);
    p = put_i64(p, s->now_ns);
    p = put_u32(p, (uint32_t)(s->has_joint ? 1 : 0) | (uint32_t)(s->has_box ? 2 : 0));
    p = put_i64(p, s->joint.step);
    for (j = 0; j < joints; ++j) {
        p = put_f32(p, s->joint.q[j]);
        p = put_f32(p, s->joint.qd[j]);
        p = put_f32(p, s->joint.tau[j]);
    }
    p = put_u32(p, (uint32_t)s->box.valid);
    p = put_f32(p, s->box.theta);
    p = put_i64(p, s->box.capture_ns);
    p = put_u32(p, (uint32_t)s->want.refusal);
    p = put_u32(p, (uint32_t)s->want.state);
    p = put_u32(p, (uint32_t)s->want.mode);
    for (j = 0; j < joints; ++j) p = put_f32(p, s->want.torque[j]);
}

void sc_get_step(const uint8_t *p, sc_step_t *s, uint32_t joints)
{
    uint32_t j, flags, valid;
    memset(s, 0, sizeof *s);
    p = get_i32(p, &s->command);
    p = get_i64(p, &s->now_ns);
    p = get_u32(p, &flags);
    s->has_joint = (flags & 1u) != 0u;
    s->has_box = (flags & 2u) != 0u;
    p = get_i64(p, &s->joint.step);
    s->joint.num_joints = (int)joints;
    for (j = 0; j < joints; ++j) {
        p = get_f32(p, &s->joint.q[j]);
        p = get_f32(p, &s->joint.qd[j]);
        p = get_f32(p, &s->joint.tau[j]);
    }
    p = get_u32(p, &valid);
    s->box.valid = (int)valid;
    p = get_f32(p, &s->box.theta);
    p = get_i64(p, &s->box.capture_ns);
    p = get_i32(p, &s->want.refusal);
    p = get_i32(p, &s->want.state);
    p = get_i32(p, &s->want.mode);
    for (j = 0; j < joints; ++j) p = get_f32(p, &s->want.torque[j]);
}
