/* Standard-layout plan table writer for tests and the benchmark. */
#include "plan_builder.h"

#include <math.h>
#include <string.h>

#include "exemplar_fw/plan_crc.h"

void pb_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

void pb_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

void pb_put_f32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    pb_put_u32(p, u);
}

void pb_spec_default(pb_spec_t *s, int joints, uint32_t samples, uint32_t identity)
{
    int j;
    memset(s, 0, sizeof *s);
    s->joints = joints;
    s->samples = samples;
    s->period_us = 10000u;
    s->identity = identity;
    s->robot_name = "test_robot";
    s->box_kp = 20.0f;
    s->box_kd = 4.0f;
    s->scale = 1.0f / 1024.0f;
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        s->lower[j] = -3.0f;
        s->upper[j] = 3.0f;
        s->velocity[j] = 10.0f;
        s->effort[j] = 100.0f;
        s->kp[j] = 100.0f;
        s->kd[j] = 10.0f;
    }
}

uint32_t pb_size(const pb_spec_t *s)
{
    const uint32_t J = (uint32_t)s->joints, C = 4u * J + 13u;
    return 96u + 24u * J + 16u * C + ((2u * C * s->samples + 3u) & ~3u) + 4u;
}

static int16_t quantise(float v, float scale)
{
    float r = v / scale;
    r = r >= 0.0f ? floorf(r + 0.5f) : -floorf(-r + 0.5f);
    if (r > 32767.0f) r = 32767.0f;
    if (r < -32767.0f) r = -32767.0f;
    return (int16_t)r;
}

uint32_t pb_write(const pb_spec_t *s, const float *values, uint8_t *out, uint32_t cap)
{
    const uint32_t J = (uint32_t)s->joints, C = 4u * J + 13u, size = pb_size(s);
    const uint32_t jt = 96u, ct = jt + 24u * J, hs = ct + 16u * C;
    uint32_t j, c, k;
    if (size > cap) return 0;
    memset(out, 0, size);
    memcpy(out, "EXPL", 4);
    pb_put_u16(out + 4, 1u);
    pb_put_u32(out + 8, size);
    pb_put_u32(out + 12, hs);
    pb_put_u32(out + 16, s->identity);
    strncpy((char *)out + 20, s->robot_name, 31);
    pb_put_u32(out + 52, s->period_us);
    pb_put_u32(out + 56, s->samples);
    pb_put_u16(out + 60, (uint16_t)J);
    pb_put_u16(out + 62, (uint16_t)C);
    pb_put_u32(out + 64, jt);
    pb_put_u32(out + 68, ct);
    pb_put_u32(out + 72, 2u * C);
    pb_put_f32(out + 76, s->box_kp);
    pb_put_f32(out + 80, s->box_kd);
    for (j = 0; j < J; ++j) {
        uint8_t *p = out + jt + 24u * j;
        pb_put_f32(p, s->lower[j]);
        pb_put_f32(p + 4, s->upper[j]);
        pb_put_f32(p + 8, s->velocity[j]);
        pb_put_f32(p + 12, s->effort[j]);
        pb_put_f32(p + 16, s->kp[j]);
        pb_put_f32(p + 20, s->kd[j]);
    }
    for (c = 0; c < C; ++c) {
        static const uint16_t unit[11] = {0, 1, 2, 3, 3, 1, 2, 4, 3, 5, 0};
        uint8_t *p = out + ct + 16u * c;
        uint16_t kind, index;
        if (c < 4u * J) {
            kind = (uint16_t)(1u + c / J);
            index = (uint16_t)(c % J);
        } else {
            const uint32_t e = c - 4u * J; /* box_theta, box_thetad, hand_force x6, box_torque, ratio x2, contact x2 */
            static const uint16_t kinds[13] = {5, 6, 7, 7, 7, 7, 7, 7, 8, 9, 9, 10, 10};
            static const uint16_t indices[13] = {0, 0, 0, 1, 2, 3, 4, 5, 0, 0, 1, 0, 1};
            kind = kinds[e];
            index = indices[e];
        }
        pb_put_u16(p, kind);
        pb_put_u16(p + 2, index);
        pb_put_u16(p + 4, unit[kind]);
        pb_put_f32(p + 8, kind == 10u ? 1.0f : s->scale);
        pb_put_f32(p + 12, 0.0f);
    }
    for (k = 0; k < s->samples; ++k)
        for (c = 0; c < C; ++c) {
            const uint32_t kind_contact = c >= 4u * J + 11u;
            const float v = values[k * C + c];
            const int16_t raw = kind_contact ? (int16_t)(v != 0.0f) : quantise(v, s->scale);
            pb_put_u16(out + hs + 2u * (C * k + c), (uint16_t)raw);
        }
    pb_fix_crc(out, size);
    return size;
}

void pb_fix_crc(uint8_t *table, uint32_t size)
{
    pb_put_u32(table + size - 4u, plan_crc32(table, size - 4u));
}
