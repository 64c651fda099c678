/* The plan table parser: the real plan and a synthetic one are accepted; every
 * check of docs/plan-format.md refuses with its reason code, in the document's
 * order; bit flips and truncations of the real plan are refused. */
#include <math.h>
#include <string.h>

#include "fw_test_util.h"
#include "exemplar_fw/plan_interp.h"

static fw_robot_t robot(uint32_t id, int joints)
{
    fw_robot_t r;
    r.identity = id;
    r.joints = (uint16_t)joints;
    return r;
}

static int parse(const uint8_t *p, uint32_t n, uint32_t id, int joints)
{
    fw_plan_t plan;
    const fw_robot_t r = robot(id, joints);
    return fw_plan_parse(&plan, p, n, &r, NULL);
}

/* Synthetic plan, then the caller edits it and the CRC is recomputed. */
static uint32_t fresh(uint32_t samples)
{
    return tu_build(NULL, samples, NULL);
}
static int parse_fixed(void)
{
    pb_fix_crc(tu_plan, tu_plan_len);
    return parse(tu_plan, tu_plan_len, TU_ID, TU_J);
}

#define J TU_J
#define C PB_CHANNELS(TU_J)
#define JT 96u
#define CT (96u + 24u * J)
#define HS (CT + 16u * C)
static uint8_t *joint_field(int j, int f) { return tu_plan + JT + 24u * (uint32_t)j + 4u * (uint32_t)f; }
static uint8_t *chan(int c) { return tu_plan + CT + 16u * (uint32_t)c; }
static uint8_t *sample(uint32_t k, int c) { return tu_plan + HS + 2u * (C * k + (uint32_t)c); }

static void test_crc32_check_value(void **state)
{
    (void)state;
    assert_int_equal(plan_crc32((const uint8_t *)"123456789", 9), 0xCBF43926u);
}

static void test_real_plan_is_accepted(void **state)
{
    fw_plan_t p;
    fw_robot_t r;
    (void)state;
    tu_read_real_plan();
    r = robot(tu_real_identity(), 17);
    assert_int_equal(fw_plan_parse(&p, tu_plan, tu_plan_len, &r, NULL), FW_PLAN_OK);
    assert_int_equal(p.joint_count, 17);
    assert_int_equal(p.channel_count, 81);
    assert_int_equal(p.sample_count, 351); /* 3 s of demonstration and the 0.5 s post-roll at 100 Hz */
    assert_int_equal(p.period_us, 10000);
    assert_int_equal(p.crc, fw_rd_u32(tu_plan + tu_plan_len - 4));
    assert_true(p.box_kp > 0.0f && p.box_kd > 0.0f);
    assert_int_equal(fw_plan_duration_ns(&p), 3500000000LL);
    /* the real plan is for the humanoid, not for another robot */
    assert_int_equal(parse(tu_plan, tu_plan_len, r.identity ^ 1u, 17), FW_PLAN_ROBOT_MISMATCH);
    assert_int_equal(parse(tu_plan, tu_plan_len, r.identity, 16), FW_PLAN_BAD_JOINT_COUNT);
}

static void test_synthetic_plan_decodes_exactly(void **state)
{
    fw_plan_t p;
    const fw_robot_t r = robot(TU_ID, TU_J);
    (void)state;
    fresh(11);
    assert_int_equal(fw_plan_parse(&p, tu_plan, tu_plan_len, &r, NULL), FW_PLAN_OK);
    assert_true(fw_plan_value(&p, FW_SLOT_Q(1), 4) == 0.75f + 4.0f * 0.009765625f);
    assert_true(fw_plan_value(&p, FW_SLOT_TAU_ID(2), 0) == 4.0f);
    assert_true(fw_plan_value(&p, FW_SLOT_HAND_FORCE(1), 3) == 4.0f);
    assert_true(fw_plan_value(&p, FW_SLOT_CONTACT(0), 3) == 1.0f);
    assert_true(p.joint[0].effort == 100.0f && p.joint[0].kp == 100.0f);
}

/* 1-4: the fields needed to find the CRC. */
static void test_size_magic_version_total(void **state)
{
    (void)state;
    fresh(11);
    assert_int_equal(parse(tu_plan, 95, TU_ID, J), FW_PLAN_SIZE_MISMATCH);
    assert_int_equal(parse(tu_plan, 0, TU_ID, J), FW_PLAN_SIZE_MISMATCH);
    tu_plan[1] ^= 0x01u;
    assert_int_equal(parse(tu_plan, tu_plan_len, TU_ID, J), FW_PLAN_BAD_MAGIC);
    fresh(11);
    pb_put_u16(tu_plan + 4, 2);
    assert_int_equal(parse(tu_plan, tu_plan_len, TU_ID, J), FW_PLAN_UNSUPPORTED_VERSION);
    fresh(11);
    assert_int_equal(parse(tu_plan, tu_plan_len - 4, TU_ID, J), FW_PLAN_SIZE_MISMATCH);      /* truncated */
    assert_int_equal(parse(tu_plan, tu_plan_len + 4, TU_ID, J), FW_PLAN_SIZE_MISMATCH);      /* trailing */
    pb_put_u32(tu_plan + 8, tu_plan_len - 2);
    assert_int_equal(parse(tu_plan, tu_plan_len - 2, TU_ID, J), FW_PLAN_SIZE_MISMATCH);      /* not % 4 */
}

static void test_crc_is_checked_before_the_fields(void **state)
{
    (void)state;
    fresh(11);
    *sample(3, 2) ^= 0x10u;
    assert_int_equal(parse(tu_plan, tu_plan_len, TU_ID, J), FW_PLAN_CRC_MISMATCH);
    fresh(11);
    pb_put_u16(tu_plan + 6, 1); /* bad flags, but the CRC fails first */
    assert_int_equal(parse(tu_plan, tu_plan_len, TU_ID, J), FW_PLAN_CRC_MISMATCH);
    assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);
    fresh(11);
    tu_plan[tu_plan_len - 1] ^= 0x80u;
    assert_int_equal(parse(tu_plan, tu_plan_len, TU_ID, J), FW_PLAN_CRC_MISMATCH);
    /* a caller-computed prefix CRC is trusted as given */
    {
        fw_plan_t p;
        const fw_robot_t r = robot(TU_ID, J);
        uint32_t wrong = 1u;
        fresh(11);
        assert_int_equal(fw_plan_parse(&p, tu_plan, tu_plan_len, &r, &wrong), FW_PLAN_CRC_MISMATCH);
        assert_null(p.bytes);
    }
}

/* 6-11 (CRC-valid tables). */
static void test_header_fields(void **state)
{
    (void)state;
    fresh(11); pb_put_u32(tu_plan + 88, 1); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);  /* reserved */
    fresh(11); pb_put_u16(tu_plan + 60, 0); assert_int_equal(parse_fixed(), FW_PLAN_BAD_JOINT_COUNT);
    fresh(11); pb_put_u16(tu_plan + 60, 65); assert_int_equal(parse_fixed(), FW_PLAN_BAD_JOINT_COUNT);
    fresh(11); assert_int_equal(parse(tu_plan, tu_plan_len, TU_ID, 4), FW_PLAN_BAD_JOINT_COUNT); /* not ours */
    fresh(11); pb_put_u16(tu_plan + 62, 0); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_u16(tu_plan + 62, 513); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_u32(tu_plan + 64, 100); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 68, CT + 4); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 12, HS + 4); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 72, 2 * C + 2); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 56, 0); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 56, 12); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 56, 0x7FFFFFFFu); assert_int_equal(parse_fixed(), FW_PLAN_SIZE_MISMATCH);
    fresh(11); pb_put_u32(tu_plan + 16, TU_ID + 1); assert_int_equal(parse_fixed(), FW_PLAN_ROBOT_MISMATCH);
    fresh(11); memset(tu_plan + 20, 0, 32); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);   /* empty name */
    fresh(11); memset(tu_plan + 20, 'a', 32); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD); /* no NUL */
    fresh(11); tu_plan[21] = 0x07; assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);            /* not printable */
    fresh(11); tu_plan[50] = 'x'; assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);             /* not NUL-padded */
    fresh(11); pb_put_u32(tu_plan + 52, 0); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);   /* period 0 */
}

/* 12-13: floats finite, then limits and gains. */
static void test_floats_limits_gains(void **state)
{
    (void)state;
    fresh(11); pb_put_f32(tu_plan + 76, NAN); assert_int_equal(parse_fixed(), FW_PLAN_NON_FINITE);
    fresh(11); pb_put_f32(tu_plan + 80, INFINITY); assert_int_equal(parse_fixed(), FW_PLAN_NON_FINITE);
    fresh(11); pb_put_f32(joint_field(2, 3), NAN); assert_int_equal(parse_fixed(), FW_PLAN_NON_FINITE);
    fresh(11); pb_put_f32(chan(5) + 8, INFINITY); assert_int_equal(parse_fixed(), FW_PLAN_NON_FINITE);
    fresh(11); pb_put_f32(chan(C - 1) + 12, NAN); assert_int_equal(parse_fixed(), FW_PLAN_NON_FINITE);
    /* non-finite beats a negative gain: step 12 before 13 */
    fresh(11); pb_put_f32(tu_plan + 76, -1.0f); pb_put_f32(joint_field(0, 0), NAN);
    assert_int_equal(parse_fixed(), FW_PLAN_NON_FINITE);
    fresh(11); pb_put_f32(tu_plan + 76, -1.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);
    fresh(11); pb_put_f32(tu_plan + 80, -0.5f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);
    fresh(11); pb_put_f32(joint_field(1, 0), 4.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD); /* lower>upper */
    fresh(11); pb_put_f32(joint_field(1, 2), 0.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD); /* velocity */
    fresh(11); pb_put_f32(joint_field(1, 3), -1.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD); /* effort */
    fresh(11); pb_put_f32(joint_field(1, 4), -1.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD); /* kp */
    fresh(11); pb_put_f32(joint_field(1, 5), -1.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD); /* kd */
    /* equal limits are allowed (a locked joint) */
    fresh(11); pb_put_f32(joint_field(1, 0), 3.0f); pb_put_f32(joint_field(1, 1), 3.0f);
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS); /* ... its q samples are not at 3 */
}

/* Removes channel `drop` from the table in tu_plan (a table without it). */
static void drop_channel(int drop)
{
    static uint8_t out[FW_PLAN_BUFFER_BYTES];
    const uint32_t N = fw_rd_u32(tu_plan + 56), C0 = fw_rd_u16(tu_plan + 62), C1 = C0 - 1u;
    const uint32_t hs1 = CT + 16u * C1, size = hs1 + ((2u * C1 * N + 3u) & ~3u) + 4u;
    uint32_t k, c, o = 0;
    memset(out, 0, sizeof out);
    memcpy(out, tu_plan, CT);
    for (c = 0; c < C0; ++c)
        if ((int)c != drop) memcpy(out + CT + 16u * o++, tu_plan + CT + 16u * c, 16);
    for (k = 0; k < N; ++k)
        for (c = 0, o = 0; c < C0; ++c)
            if ((int)c != drop) memcpy(out + hs1 + 2u * (C1 * k + o++), tu_plan + HS + 2u * (C0 * k + c), 2);
    pb_put_u32(out + 8, size);
    pb_put_u32(out + 12, hs1);
    pb_put_u16(out + 62, (uint16_t)C1);
    pb_put_u32(out + 72, 2u * C1);
    memcpy(tu_plan, out, size);
    tu_plan_len = size;
}

/* 14: channel records, and the channels the firmware requires. */
static void test_channel_layout(void **state)
{
    (void)state;
    fresh(11); pb_put_u16(chan(0), 11); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT); /* unknown */
    fresh(11); pb_put_u16(chan(0), 0); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_u16(chan(0) + 2, J); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT); /* index */
    fresh(11); pb_put_u16(chan(PB_HAND_FORCE(J, 0)) + 2, 6); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_u16(chan(0) + 4, 2); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT); /* unit */
    fresh(11); pb_put_u16(chan(0) + 6, 1); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT); /* reserved */
    fresh(11); pb_put_f32(chan(0) + 8, 0.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_f32(chan(0) + 8, -0.5f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_f32(chan(PB_CONTACT(J, 0)) + 8, 0.5f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_f32(chan(PB_CONTACT(J, 0)) + 12, 1.0f); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); pb_put_u16(chan(1) + 2, 0); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT); /* q[0] twice */
    /* channels in any order are fine: swap the records of q[0] and box_torque (and their columns) */
    {
        uint8_t rec[16];
        uint32_t k;
        fresh(11);
        memcpy(rec, chan(0), 16);
        memcpy(chan(0), chan(PB_BOX_TORQUE(J)), 16);
        memcpy(chan(PB_BOX_TORQUE(J)), rec, 16);
        for (k = 0; k < 11; ++k) {
            uint8_t t[2];
            memcpy(t, sample(k, 0), 2);
            memcpy(sample(k, 0), sample(k, PB_BOX_TORQUE(J)), 2);
            memcpy(sample(k, PB_BOX_TORQUE(J)), t, 2);
        }
        assert_int_equal(parse_fixed(), FW_PLAN_OK);
    }
    /* a valid table without a channel the controller needs */
    fresh(11); drop_channel(PB_CONTACT(J, 1)); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
    fresh(11); drop_channel(PB_QD(J, 2)); assert_int_equal(parse_fixed(), FW_PLAN_BAD_CHANNEL_LAYOUT);
}

/* 15-16: padding, then every value. */
static void test_padding_and_values(void **state)
{
    (void)state;
    /* 25 channels x 11 samples: odd, so 2 bytes of padding */
    fresh(11); tu_plan[tu_plan_len - 5] = 1; assert_int_equal(parse_fixed(), FW_PLAN_BAD_FIELD);
    fresh(11); pb_put_u16(sample(5, 7), 0x8000u); assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_u16(sample(5, PB_Q(J, 1)), (uint16_t)(3.5f * 1024)); /* q above upper (3 rad) */
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_u16(sample(5, PB_Q(J, 1)), (uint16_t)(3 * 1024 + 1)); /* one step above: tolerated */
    assert_int_equal(parse_fixed(), FW_PLAN_OK);
    fresh(11); pb_put_u16(sample(5, PB_Q(J, 1)), (uint16_t)(3 * 1024 + 3)); /* three steps above: not */
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_u16(sample(0, PB_QD(J, 0)), (uint16_t)(int16_t)(-11 * 1024)); /* |qd| > 10 */
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_f32(joint_field(2, 3), 5.0f); /* effort 5 < tau_id 4 + tau_contact 4, each within */
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_f32(joint_field(2, 3), 3.5f); /* tau_id 4 > effort */
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_u16(sample(2, PB_RATIO(J, 0)), (uint16_t)(int16_t)-3); /* ratio < 0 beyond a step */
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_u16(sample(2, PB_RATIO(J, 0)), (uint16_t)(int16_t)-1); /* one step below 0: tolerated */
    assert_int_equal(parse_fixed(), FW_PLAN_OK);
    fresh(11); pb_put_u16(sample(2, PB_CONTACT(J, 1)), 2); assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    fresh(11); pb_put_u16(sample(2, PB_CONTACT(J, 1)), (uint16_t)(int16_t)-1);
    assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
    /* a float32 overflow (scale 1e38 x raw 10) is refused, not decoded to inf */
    fresh(11); pb_put_f32(chan(PB_BOX_TORQUE(J)) + 8, 1e38f); assert_int_equal(parse_fixed(), FW_PLAN_VALUE_OUTSIDE_LIMITS);
}

/* Every single-bit flip of the real plan is refused; the reason is that of the
 * field it hits before the CRC, else crc_mismatch. */
static void test_bit_flips_of_the_real_plan(void **state)
{
    const uint32_t id = tu_real_identity();
    uint32_t n, pos, flips = 0;
    (void)state;
    n = tu_read_real_plan();
    assert_int_equal(parse(tu_plan, n, id, 17), FW_PLAN_OK);
    for (pos = 0; pos < n; pos += pos < 200 ? 1u : 97u) {
        const int bit = (int)(pos % 8u);
        int want = FW_PLAN_CRC_MISMATCH;
        if (pos < 4) want = FW_PLAN_BAD_MAGIC;
        else if (pos < 6) want = FW_PLAN_UNSUPPORTED_VERSION;
        else if (pos >= 8 && pos < 12) want = FW_PLAN_SIZE_MISMATCH;
        tu_plan[pos] ^= (uint8_t)(1u << bit);
        assert_int_equal(parse(tu_plan, n, id, 17), want);
        tu_plan[pos] ^= (uint8_t)(1u << bit);
        ++flips;
    }
    for (pos = n - 4; pos < n; ++pos) { /* the CRC itself */
        tu_plan[pos] ^= 0x04u;
        assert_int_equal(parse(tu_plan, n, id, 17), FW_PLAN_CRC_MISMATCH);
        tu_plan[pos] ^= 0x04u;
    }
    assert_true(flips > 600);
    assert_int_equal(parse(tu_plan, n, id, 17), FW_PLAN_OK);
}

static void test_truncations_of_the_real_plan(void **state)
{
    const uint32_t id = tu_real_identity();
    uint32_t n, len;
    (void)state;
    n = tu_read_real_plan();
    for (len = 0; len < n; len += len < 100 ? 1u : 1009u)
        assert_int_equal(parse(tu_plan, len, id, 17), FW_PLAN_SIZE_MISMATCH);
    assert_int_equal(parse(tu_plan, n - 1, id, 17), FW_PLAN_SIZE_MISMATCH);
    assert_int_equal(parse(tu_plan, n / 2, id, 17), FW_PLAN_SIZE_MISMATCH);
}

static void test_reason_names(void **state)
{
    (void)state;
    assert_string_equal(fw_plan_reason_name(0), "ok");
    assert_string_equal(fw_plan_reason_name(4), "crc_mismatch");
    assert_string_equal(fw_plan_reason_name(10), "bad_field");
    assert_string_equal(fw_plan_reason_name(11), "unknown");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_check_value),
        cmocka_unit_test(test_real_plan_is_accepted),
        cmocka_unit_test(test_synthetic_plan_decodes_exactly),
        cmocka_unit_test(test_size_magic_version_total),
        cmocka_unit_test(test_crc_is_checked_before_the_fields),
        cmocka_unit_test(test_header_fields),
        cmocka_unit_test(test_floats_limits_gains),
        cmocka_unit_test(test_channel_layout),
        cmocka_unit_test(test_padding_and_values),
        cmocka_unit_test(test_bit_flips_of_the_real_plan),
        cmocka_unit_test(test_truncations_of_the_real_plan),
        cmocka_unit_test(test_reason_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
