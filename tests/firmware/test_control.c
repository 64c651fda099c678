/* The Fig 11 law on hand-computed cases: interpolation of the table, the box
 * rate estimate, the box servo's force scale, the joint PD + feedforward with
 * its limit, and one whole RUNNING step. */
#include <math.h>
#include <string.h>

#include "fw_test_util.h"
#include "exemplar_fw/controller.h"

static fw_plan_t g_plan;

static void load_synthetic(uint32_t samples)
{
    fw_robot_t r;
    r.identity = TU_ID;
    r.joints = TU_J;
    tu_build(NULL, samples, NULL);
    assert_int_equal(fw_plan_parse(&g_plan, tu_plan, tu_plan_len, &r, NULL), FW_PLAN_OK);
}

static void test_interpolation(void **state)
{
    fw_setpoint_t sp;
    (void)state;
    load_synthetic(11); /* q_0 = 0.5 + k * 10/1024, 10 ms rows */
    fw_plan_sample(&g_plan, 0, &sp);
    assert_true(sp.q[0] == 0.5f);
    fw_plan_sample(&g_plan, -5 * TU_MS, &sp); /* before the start: row 0 */
    assert_true(sp.q[0] == 0.5f);
    fw_plan_sample(&g_plan, 10 * TU_MS, &sp);
    assert_true(sp.q[0] == 0.5f + 0.009765625f);
    fw_plan_sample(&g_plan, 12500000, &sp); /* a quarter into row 1 */
    assert_float_equal(sp.q[0], 0.5f + 0.009765625f * 1.25f, 1e-7f);
    assert_float_equal(sp.box_theta, 0.099609375f + 0.0009765625f * 1.25f, 1e-7f);
    assert_true(sp.qd[2] == 1.0f && sp.tau_id[2] == 4.0f && sp.tau_contact[1] == 4.0f);
    assert_true(sp.hand_force[0] == 3.0f && sp.hand_force[1] == 4.0f && sp.ratio[0] == 0.5f);
    assert_true(sp.box_torque == 10.0f && sp.contact_active[0] == 1.0f && sp.contact_active[1] == 0.0f);
    fw_plan_sample(&g_plan, 100 * TU_MS, &sp); /* the last row */
    assert_true(sp.q[0] == 0.5f + 10.0f * 0.009765625f);
    fw_plan_sample(&g_plan, 250 * TU_MS, &sp); /* past the end: the last row */
    assert_true(sp.q[0] == 0.5f + 10.0f * 0.009765625f);
    assert_int_equal(fw_plan_duration_ns(&g_plan), 100 * TU_MS);
    /* 1 kHz steps between 100 Hz rows: nine intermediate values, linear */
    {
        int i;
        for (i = 0; i <= 10; ++i) {
            fw_plan_sample(&g_plan, 30 * TU_MS + i * TU_MS, &sp);
            assert_float_equal(sp.q[1], 0.75f + 0.009765625f * (3.0f + 0.1f * (float)i), 2e-7f);
        }
    }
}

static void test_interpolation_of_the_real_plan_matches_its_rows(void **state)
{
    fw_plan_t p;
    fw_setpoint_t sp;
    fw_robot_t r;
    uint32_t k;
    (void)state;
    tu_read_real_plan();
    r.identity = tu_real_identity();
    r.joints = 17;
    assert_int_equal(fw_plan_parse(&p, tu_plan, tu_plan_len, &r, NULL), FW_PLAN_OK);
    for (k = 0; k < p.sample_count; k += 50) {
        fw_plan_sample(&p, (int64_t)k * 10 * TU_MS, &sp);
        assert_true(sp.q[16] == fw_plan_value(&p, FW_SLOT_Q(16), k));
        assert_true(sp.tau_contact[3] == fw_plan_value(&p, FW_SLOT_TAU_CONTACT(3), k));
    }
    /* half way between rows 100 and 101 */
    fw_plan_sample(&p, 1005 * TU_MS, &sp);
    assert_float_equal(sp.q[4], 0.5f * (fw_plan_value(&p, FW_SLOT_Q(4), 100) + fw_plan_value(&p, FW_SLOT_Q(4), 101)),
                       1e-6f);
}

static void test_box_estimator(void **state)
{
    fw_box_estimate_t e;
    fw_box_sample_t s;
    (void)state;
    fw_box_reset(&e);
    s.valid = 1; s.theta = 0.0f; s.capture_ns = 0;
    assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 1);
    assert_true(e.theta == 0.0f && e.thetad == 0.0f && e.samples == 1);
    s.theta = 0.01f; s.capture_ns = 10 * TU_MS; /* two points: rate 1 rad/s */
    assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 1);
    assert_float_equal(e.thetad, 1.0f, 1e-5f);
    assert_true(e.theta == 0.01f);
    s.theta = 0.03f; s.capture_ns = 20 * TU_MS; /* predicted 0.02, residual 0.01 */
    assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 1);
    assert_float_equal(e.theta, 0.02f + 0.4f * 0.01f, 1e-6f);
    assert_float_equal(e.thetad, 1.0f + 0.1f / 0.01f * 0.01f, 1e-5f);
    assert_true(e.capture_ns == 20 * TU_MS);
    s.valid = 0; s.theta = 5.0f; s.capture_ns = 30 * TU_MS; /* the tracker lost it */
    assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 0);
    s.valid = 1; s.theta = NAN;
    assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 0);
    s.theta = 1.0f; s.capture_ns = 20 * TU_MS; /* not newer */
    assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 0);
    assert_float_equal(e.theta, 0.024f, 1e-6f);
}

static void test_box_estimator_tracks_a_ramp_and_cuts_noise(void **state)
{
    /* A 1 rad/s ramp sampled at 60 Hz: the tracker has no lag on it; with
     * +-0.0087 rad (0.5 deg) alternating noise its rate stays within 0.1 rad/s. */
    fw_box_estimate_t e;
    fw_box_sample_t s;
    int k;
    float worst = 0.0f;
    (void)state;
    fw_box_reset(&e);
    s.valid = 1;
    for (k = 0; k < 120; ++k) {
        const float t = (float)k / 60.0f;
        s.capture_ns = (int64_t)k * 1000000000 / 60;
        s.theta = t + ((k % 2) ? 0.0087f : -0.0087f);
        assert_int_equal(fw_box_update(&e, &s, 0.4f, 0.1f), 1);
        if (k >= 30 && fabsf(e.thetad - 1.0f) > worst) worst = fabsf(e.thetad - 1.0f);
    }
    assert_true(worst < 0.1f);
}

static fw_setpoint_t servo_setpoint(float box_torque, float ratio0)
{
    fw_setpoint_t sp;
    memset(&sp, 0, sizeof sp);
    sp.hand_force[0] = 3.0f; sp.hand_force[1] = 4.0f; /* |f_0| = 5 N */
    sp.ratio[0] = ratio0;
    sp.box_torque = box_torque;
    sp.box_theta = 0.2f;
    sp.box_thetad = 0.0f;
    return sp;
}

static void test_box_servo(void **state)
{
    fw_setpoint_t sp;
    fw_box_servo_t s;
    (void)state;
    /* tau_servo = 20 (0.2 - 0.1) + 4 (0 - 0.05) = 1.8 N m; |box_torque| 10 above the floor (5 / 0.5) */
    sp = servo_setpoint(10.0f, 0.5f);
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.tau_servo, 1.8f, 1e-6f);
    assert_float_equal(s.scale, 1.18f, 1e-6f);               /* = 1 + 1.8 / 10: the hands now give 11.8 N m */
    sp = servo_setpoint(-10.0f, 0.5f);                       /* planned torque the other way */
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.scale, 0.82f, 1e-6f);               /* -10 * 0.82 = -8.2 = -10 + 1.8 */
    sp = servo_setpoint(1.0f, 0.5f);                         /* below the floor: 1 / 10 of the full sign */
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.scale, 1.0f + 0.1f * 0.1f * 1.8f, 1e-6f);
    sp = servo_setpoint(0.0f, 0.5f);                         /* through zero: continuous, no servo */
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.scale, 1.0f, 1e-7f);
    sp = servo_setpoint(10.0f, 0.5f);
    sp.hand_force[0] = sp.hand_force[1] = 0.0f;              /* no planned force: nothing to scale */
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.scale, 1.0f, 1e-7f);
    sp = servo_setpoint(10.0f, -1e-7f);                      /* a ratio just below 0 counts as 0 */
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.scale, 1.0f, 1e-7f);
    sp = servo_setpoint(10.0f, 0.5f);                        /* bounded */
    s = fw_box_servo(&sp, -10.0f, 0.0f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_true(s.scale == 2.0f);
    s = fw_box_servo(&sp, 10.0f, 0.0f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_true(s.scale == 0.0f);
    /* two hands: |f| 5 and 10 N, ratios 0.5 and 1.0 (|box_torque| 10): the same scale for both */
    sp = servo_setpoint(10.0f, 0.5f);
    sp.hand_force[3] = 6.0f; sp.hand_force[4] = 8.0f; sp.ratio[1] = 1.0f;
    s = fw_box_servo(&sp, 0.1f, 0.05f, 20.0f, 4.0f, 0.0f, 2.0f);
    assert_float_equal(s.scale, 1.18f, 1e-6f);
}

static void test_joint_control(void **state)
{
    fw_plan_t p;
    fw_setpoint_t sp;
    fw_joint_out_t o;
    float q[FW_MAX_JOINTS] = {0}, qd[FW_MAX_JOINTS] = {0};
    (void)state;
    memset(&p, 0, sizeof p);
    memset(&sp, 0, sizeof sp);
    p.joint_count = 2;
    p.joint[0].kp = 100.0f; p.joint[0].kd = 10.0f; p.joint[0].effort = 100.0f;
    p.joint[1].kp = 100.0f; p.joint[1].kd = 10.0f; p.joint[1].effort = 30.0f;
    sp.q[0] = 0.5f; q[0] = 0.25f; sp.qd[0] = 1.0f; qd[0] = 0.5f; sp.tau_id[0] = 2.0f; sp.tau_contact[0] = 4.0f;
    sp.q[1] = -0.5f; q[1] = -0.25f; sp.qd[1] = -1.0f; qd[1] = -0.5f; sp.tau_id[1] = -2.0f; sp.tau_contact[1] = -4.0f;
    /* joint 0: PD 100 * 0.25 + 10 * 0.5 = 30; ff 2 + 1.5 * 4 = 8; 38 within 100 */
    fw_joint_control(&p, &sp, q, qd, 1.0f, 1.5f, &o);
    assert_float_equal(o.tau_pd[0], 30.0f, 1e-5f);
    assert_float_equal(o.tau_ff[0], 8.0f, 1e-6f);
    assert_float_equal(o.tau_cmd[0], 38.0f, 1e-5f);
    /* joint 1: -38 beyond its effort 30: clamped, and reported */
    assert_float_equal(o.tau[1], -38.0f, 1e-5f);
    assert_true(o.tau_cmd[1] == -30.0f);
    assert_int_equal(o.over_limit, 1);
    assert_true(o.tau_cmd[2] == 0.0f); /* unused joints: 0 */
    /* the joint gain scale multiplies kp and kd only */
    fw_joint_control(&p, &sp, q, qd, 0.5f, 1.0f, &o);
    assert_float_equal(o.tau_cmd[0], 15.0f + 6.0f, 1e-5f);
    assert_float_equal(o.tau_cmd[1], -21.0f, 1e-5f);
    assert_int_equal(o.over_limit, 0);
    /* a NaN measurement gives a NaN torque: reported, never sent */
    q[0] = NAN;
    fw_joint_control(&p, &sp, q, qd, 1.0f, 1.0f, &o);
    assert_int_equal(o.non_finite, 1);
    assert_true(o.tau_cmd[0] == 0.0f);
}

/* One RUNNING step of the whole firmware, computed by hand. */
static void test_running_step_by_hand(void **state)
{
    fw_t fw;
    fw_joint_state_t js;
    fw_box_sample_t box;
    fw_outputs_t out;
    int64_t now = 5 * TU_MS;
    (void)state;
    tu_to_running(&fw, &now, &js, &box); /* box estimate: theta = box_theta(0), rate 0 */
    /* 2.5 ms into the plan: q_des_0 = 0.5 + 0.25 * 10/1024, qd_des 1, tau_id_0 2, tau_contact 4 */
    js.q[0] = 0.5f; js.qd[0] = 0.25f;
    tu_step(&fw, now, &js, NULL, &out); /* plan time 0 */
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    tu_step(&fw, now + 2500000, &js, NULL, &out);
    {
        const float qdes = 0.5f + 0.25f * 0.009765625f;
        /* the servo compares the vision sample with the plan at the sample's
         * capture time, here 1 ms before the start: row 0 */
        const float theta_des = 0.099609375f, theta = 0.099609375f;
        const float tau_servo = 20.0f * (theta_des - theta) + 4.0f * (0.099609375f - 0.0f);
        const float scale = 1.0f + 1.0f * 0.1f * tau_servo; /* |box_torque| 10 >= floor 5/0.5 */
        const float tau = 100.0f * (qdes - 0.5f) + 10.0f * (1.0f - 0.25f) + 2.0f + scale * 4.0f;
        assert_int_equal(out.command.mode, FW_MODE_TORQUE);
        assert_float_equal(out.terms.plan_time, 0.0025f, 1e-7f);
        assert_float_equal(out.terms.box_tau_servo, tau_servo, 1e-6f);
        assert_float_equal(out.terms.force_scale, scale, 1e-6f);
        assert_float_equal(out.command.torque[0], tau, 1e-4f);
        assert_float_equal(out.terms.tau_pd[0] + out.terms.tau_ff[0], tau, 1e-4f);
        assert_int_equal(out.command.num_joints, TU_J);
    }
}

static void test_box_servo_compares_the_sample_with_the_plan_at_its_capture_time(void **state)
{
    fw_t fw;
    fw_joint_state_t js;
    fw_box_sample_t box;
    fw_outputs_t out;
    int64_t now = 5 * TU_MS;
    (void)state;
    tu_to_running(&fw, &now, &js, &box);
    tu_step(&fw, now, &js, NULL, &out); /* plan time 0 */
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    /* a sample captured 2 ms into the plan, seen 6 ms into it: the servo uses
     * the plan's box setpoint at 2 ms (theta = row0 + 0.2 * step), not at 6 ms */
    box.theta = 0.099609375f;
    box.capture_ns = now + 2 * TU_MS;
    tu_step(&fw, now + 6 * TU_MS, &js, &box, &out);
    {
        const float theta_des = 0.099609375f + 0.2f * 0.0009765625f, theta = 0.099609375f;
        const float tau_servo = 20.0f * (theta_des - theta) + 4.0f * (0.099609375f - 0.0f); /* same theta: rate 0 */
        assert_float_equal(out.terms.plan_time, 0.006f, 1e-7f);
        assert_float_equal(out.terms.box_tau_servo, tau_servo, 1e-6f);
    }
}

static void test_guarded_close_in_armed(void **state)
{
    /* ARMED with a 10 ms approach and a 10 ms guarded close: no contact term
     * during the move, then row 0's tau_contact (4) along a smoothstep (half at
     * 5 ms: 2), START refused until the close is over, and RUNNING takes the
     * contact term whole (scale * tau_contact) from its first step. */
    fw_t fw;
    fw_config_t cfg;
    fw_joint_state_t js;
    fw_box_sample_t box;
    fw_outputs_t out;
    int j;
    (void)state;
    tu_config(&cfg, TU_ID, TU_J);
    cfg.contact_ramp_ns = 10 * TU_MS;
    tu_init(&fw, &cfg);
    tu_build(NULL, 11, NULL);
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 1, 1024).status, FW_UPLOAD_COMPLETE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
    tu_joint_at_plan(&fw, &js, 0); /* at q(0): no PD term */
    box.valid = 1;
    box.theta = fw_plan_value(&fw.plan, FW_SLOT_BOX_THETA, 0);
    box.capture_ns = 0;
    tu_step(&fw, 0, &js, &box, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), 0);
    tu_step(&fw, TU_MS, &js, NULL, &out);      /* t_armed */
    tu_step(&fw, 6 * TU_MS, &js, NULL, &out);  /* mid move */
    for (j = 0; j < TU_J; ++j) assert_float_equal(out.terms.tau_ff[j], 2.0f + (float)j, 1e-5f);
    tu_step(&fw, 11 * TU_MS, &js, NULL, &out); /* the move is over: the close begins */
    for (j = 0; j < TU_J; ++j) assert_float_equal(out.terms.tau_ff[j], 2.0f + (float)j, 1e-5f);
    box.capture_ns = 16 * TU_MS;
    tu_step(&fw, 16 * TU_MS, &js, &box, &out); /* half way: smoothstep(0.5) = 0.5 */
    for (j = 0; j < TU_J; ++j) assert_float_equal(out.terms.tau_ff[j], 2.0f + (float)j + 2.0f, 1e-4f);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_APPROACH);
    box.capture_ns = 21 * TU_MS;
    tu_step(&fw, 21 * TU_MS, &js, &box, &out); /* closed */
    for (j = 0; j < TU_J; ++j) assert_float_equal(out.terms.tau_ff[j], 2.0f + (float)j + 4.0f, 1e-5f);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), 0);
    tu_step(&fw, 22 * TU_MS, &js, NULL, &out); /* RUNNING, plan time 0: whole, no second ramp */
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    assert_float_equal(out.terms.tau_ff[0], 2.0f + out.terms.force_scale * 4.0f, 1e-4f);
    assert_float_equal(fw_armed_contact(&cfg, 0), 0.0f, 0.0f);
    assert_float_equal(fw_armed_contact(&cfg, 10 * TU_MS + 2500000), 0.15625f, 1e-6f); /* s = 1/4 */
    assert_float_equal(fw_armed_contact(&cfg, 30 * TU_MS), 1.0f, 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_interpolation),
        cmocka_unit_test(test_interpolation_of_the_real_plan_matches_its_rows),
        cmocka_unit_test(test_box_estimator),
        cmocka_unit_test(test_box_estimator_tracks_a_ramp_and_cuts_noise),
        cmocka_unit_test(test_box_servo),
        cmocka_unit_test(test_joint_control),
        cmocka_unit_test(test_running_step_by_hand),
        cmocka_unit_test(test_box_servo_compares_the_sample_with_the_plan_at_its_capture_time),
        cmocka_unit_test(test_guarded_close_in_armed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
