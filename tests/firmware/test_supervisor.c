/* The supervisor: every state transition, and every command refused in each
 * state with its reason; ARMED's approach, RUNNING to DONE, DONE's hold; gains. */
#include <math.h>
#include <string.h>

#include "fw_test_util.h"

static fw_t fw;
static fw_joint_state_t js;
static fw_box_sample_t box;
static fw_outputs_t out;

static void loaded(void)
{
    fw_config_t cfg;
    tu_config(&cfg, TU_ID, TU_J);
    tu_init(&fw, &cfg);
    tu_build(NULL, 11, NULL);
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 1, 300).status, FW_UPLOAD_COMPLETE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
    assert_int_equal(fw.state, FW_STATE_LOADED);
}

static void test_idle(void **state)
{
    fw_config_t cfg;
    fw_command_t c;
    (void)state;
    tu_config(&cfg, TU_ID, TU_J);
    tu_init(&fw, &cfg);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    tu_step(&fw, 0, NULL, NULL, &out); /* limp, and a command every cycle */
    assert_int_equal(out.command.mode, FW_MODE_LIMP);
    assert_int_equal(out.command.step, -1);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_NO_UPLOAD);
    assert_int_equal(fw.last_refusal, FW_REFUSE_NO_UPLOAD);
    assert_int_equal(fw.last_command_sequence, 7);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, 99), FW_REFUSE_UNKNOWN_COMMAND);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), 0);
    assert_int_equal(fw.last_refusal, 0);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    memset(&c, 0, sizeof c);
    c.command = FW_CMD_SET_GAINS;
    c.box_kp = 30.0f; c.box_kd = -1.0f; c.joint_gain_scale = 0.5f;
    assert_int_equal(fw_command(&fw, &c), 0);
    /* a partial upload is never loaded */
    tu_build(NULL, 11, NULL);
    {
        fw_chunk_t ch;
        memset(&ch, 0, sizeof ch);
        ch.upload_id = 3; ch.total_size = (int32_t)tu_plan_len; ch.plan_crc = fw_rd_u32(tu_plan + tu_plan_len - 4);
        ch.length = 100; ch.data = tu_plan;
        assert_int_equal(fw_upload(&fw, &ch).status, FW_UPLOAD_OK);
        assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_UPLOAD_INCOMPLETE);
    }
    /* nor a corrupt one: the refusal is the plan's reason */
    tu_plan[500] ^= 1u;
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 4, 1024).status, FW_UPLOAD_REFUSED);
    assert_int_equal(fw.last_refusal, FW_PLAN_CRC_MISMATCH);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_PLAN_CRC_MISMATCH);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    tu_plan[500] ^= 1u;
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 5, 1024).status, FW_UPLOAD_COMPLETE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
    assert_int_equal(fw.state, FW_STATE_LOADED);
    assert_true(fw.gain_scale == 1.0f && fw.box_kp_override < 0.0f); /* LOAD restores the plan's gains */
    /* ABORT from idle: FAULT, but nothing was driven so nothing is held */
    tu_init(&fw, &cfg);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    tu_step(&fw, 0, NULL, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_int_equal(out.command.mode, FW_MODE_SAFE);
    assert_true(out.command.torque[0] == 0.0f);
}

static void test_loaded(void **state)
{
    (void)state;
    loaded();
    tu_step(&fw, 0, NULL, NULL, &out);
    assert_int_equal(out.command.mode, FW_MODE_LIMP);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_NO_JOINT_STATE); /* none yet */
    tu_joint_at_plan(&fw, &js, 0);
    tu_step(&fw, TU_MS, &js, NULL, &out);
    assert_int_equal(out.command.step, 0);
    tu_step(&fw, 2 * TU_MS, NULL, NULL, &out);
    tu_step(&fw, 3 * TU_MS, NULL, NULL, &out);
    tu_step(&fw, 4 * TU_MS, NULL, NULL, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_NO_JOINT_STATE); /* 3 cycles old */
    assert_int_equal(fw.fault_bits, 0u); /* limp states do not fault on a stale joint state */
    js.q[1] = 3.5f;                      /* outside [-3, 3] + 0.02 */
    tu_step(&fw, 5 * TU_MS, &js, NULL, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_OUTSIDE_LIMITS);
    js.q[1] = NAN;
    tu_step(&fw, 6 * TU_MS, &js, NULL, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_OUTSIDE_LIMITS);
    assert_int_equal(fw.state, FW_STATE_LOADED);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_WRONG_STATE);
    /* a new upload can replace the plan while LOADED */
    tu_build(NULL, 21, NULL);
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 9, 1024).status, FW_UPLOAD_COMPLETE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
    assert_int_equal(fw.plan.sample_count, 21);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_NO_UPLOAD); /* each LOAD takes one upload */
    /* RESET drops the plan */
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), 0);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    assert_null(fw.plan.bytes);
    loaded();
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    tu_step(&fw, 0, NULL, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(out.command.torque[0] == 0.0f); /* it was limp: safe mode holds nothing */
}

static void test_armed_approach_then_hold(void **state)
{
    int64_t t;
    int j;
    (void)state;
    loaded();
    fw.cfg.approach_ns = 1000 * TU_MS;
    tu_joint_at_plan(&fw, &js, 0);
    for (j = 0; j < TU_J; ++j) js.q[j] = 0.0f; /* start away from q(0) = 0.5, 0.75, 1.0 */
    tu_step(&fw, 0, &js, NULL, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), 0);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_APPROACH); /* the approach has not begun */
    tu_step(&fw, TU_MS, &js, NULL, &out);                             /* t0 of the approach */
    assert_int_equal(fw.state, FW_STATE_ARMED);
    assert_int_equal(out.command.mode, FW_MODE_TORQUE);
    /* s = 0: q_des = q_start = 0, qd_des = 0: only tau_id(0) = 2 + j, no contact force */
    for (j = 0; j < TU_J; ++j) assert_float_equal(out.command.torque[j], 2.0f + (float)j, 1e-5f);
    /* half way (500 of 1000 ms): h = 0.5, hd = 6 * 0.25 / 1 s = 1.5 /s */
    tu_step(&fw, 501 * TU_MS, &js, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_ARMED);
    for (j = 0; j < TU_J; ++j) {
        const float d = 0.5f + 0.25f * (float)j;
        const float tau = 100.0f * (0.5f * d) + 10.0f * (1.5f * d) + 2.0f + (float)j;
        assert_float_equal(out.terms.q_des[j], 0.5f * d, 1e-6f);
        assert_float_equal(out.command.torque[j], tau, 1e-3f);
    }
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_APPROACH);
    /* a quarter: h = 0.0625 * 2.5 = 0.15625, hd = 6 * 0.25 * 0.75 = 1.125 */
    tu_step(&fw, 251 * TU_MS, &js, NULL, &out);
    assert_float_equal(out.terms.q_des[2], 0.15625f * 1.0f, 1e-6f);
    assert_float_equal(out.command.torque[2], 100.0f * 0.15625f + 10.0f * 1.125f + 4.0f, 1e-3f);
    /* again, starting at q(0): hold there */
    loaded();
    tu_joint_at_plan(&fw, &js, 0);
    tu_step(&fw, 0, &js, NULL, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), 0);
    for (t = TU_MS; t <= 12 * TU_MS; t += TU_MS) tu_step(&fw, t, &js, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_ARMED);
    for (j = 0; j < TU_J; ++j) { /* past the approach, with no ramp (tu_config): row 0's contact term whole */
        assert_true(out.terms.q_des[j] == js.q[j]);
        assert_float_equal(out.command.torque[j], 2.0f + (float)j + 4.0f, 1e-5f);
    }
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_NO_BOX_STATE);
    box.valid = 1; box.theta = 0.1f; box.capture_ns = 12 * TU_MS - 101 * TU_MS; /* too old */
    tu_step(&fw, 13 * TU_MS, &js, &box, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_NO_BOX_STATE);
    box.capture_ns = 13 * TU_MS;
    tu_step(&fw, 14 * TU_MS, &js, &box, &out);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), 0);
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    tu_step(&fw, 15 * TU_MS, &js, NULL, &out);
    assert_float_equal(out.terms.plan_time, 0.0f, 1e-9f);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_ABORTED);
}

static void test_running_to_done_and_hold(void **state)
{
    int64_t now = 0, t0;
    int j;
    (void)state;
    tu_to_running(&fw, &now, &js, &box);
    t0 = now;
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_WRONG_STATE);
    for (; now < t0 + 100 * TU_MS; now += TU_MS) {
        box.capture_ns = now;
        tu_step(&fw, now, &js, (now - t0) % (16 * TU_MS) == 0 ? &box : NULL, &out);
        assert_int_equal(fw.state, FW_STATE_RUNNING);
        assert_int_equal(out.command.mode, FW_MODE_TORQUE);
    }
    box.capture_ns = now;
    tu_step(&fw, now, &js, &box, &out); /* t = 100 ms: the last row */
    assert_int_equal(fw.state, FW_STATE_DONE);
    assert_float_equal(out.terms.plan_time, 0.1f, 1e-7f);
    for (j = 0; j < TU_J; ++j) assert_true(out.terms.q_des[j] == 0.5f + 0.25f * (float)j + 10.0f * 0.009765625f);
    assert_true(out.terms.box_thetad_des == 0.0f);
    tu_step(&fw, now + 500 * TU_MS, &js, &box, &out); /* box too old now: DONE also servos the box */
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_BOX_STALE);
    /* DONE -> IDLE by RESET; DONE -> FAULT by ABORT */
    now = 0;
    tu_to_running(&fw, &now, &js, &box);
    for (t0 = now; now <= t0 + 100 * TU_MS; now += TU_MS) {
        box.capture_ns = now;
        tu_step(&fw, now, &js, &box, &out);
    }
    assert_int_equal(fw.state, FW_STATE_DONE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), 0);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    now = 0;
    tu_to_running(&fw, &now, &js, &box);
    for (t0 = now; now <= t0 + 100 * TU_MS; now += TU_MS) {
        box.capture_ns = now;
        tu_step(&fw, now, &js, &box, &out);
    }
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    assert_int_equal(fw.state, FW_STATE_FAULT);
}

static void test_fault_state_and_reset(void **state)
{
    int64_t now = 0;
    (void)state;
    tu_to_running(&fw, &now, &js, &box);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    tu_step(&fw, now, &js, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_int_equal(tu_cmd(&fw, FW_CMD_START), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ARM), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_WRONG_STATE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0); /* always accepted */
    tu_step(&fw, now + 500 * TU_MS, &js, NULL, &out);
    assert_true(fw.fault_bits == FW_FAULT_ABORTED); /* latched, and faults do not pile up in FAULT */
    assert_true(fw.fault_cycle >= 0);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), 0);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    assert_int_equal(fw.fault_bits, 0u);
    assert_true(fw.fault_cycle == -1);
    tu_step(&fw, now + 501 * TU_MS, &js, NULL, &out);
    assert_int_equal(out.command.mode, FW_MODE_LIMP);
}

static void test_set_gains(void **state)
{
    fw_command_t c;
    int64_t now = 0;
    (void)state;
    tu_to_running(&fw, &now, &js, &box);
    memset(&c, 0, sizeof c);
    c.command = FW_CMD_SET_GAINS;
    c.box_kp = NAN; c.box_kd = 1.0f; c.joint_gain_scale = 1.0f;
    assert_int_equal(fw_command(&fw, &c), FW_REFUSE_BAD_GAINS);
    c.box_kp = 1.0f; c.joint_gain_scale = 5.0f; /* above gain_scale_max 4 */
    assert_int_equal(fw_command(&fw, &c), FW_REFUSE_BAD_GAINS);
    c.box_kp = 1e5f; c.joint_gain_scale = 1.0f;
    assert_int_equal(fw_command(&fw, &c), FW_REFUSE_BAD_GAINS);
    assert_true(fw_box_kp(&fw) == 20.0f && fw_box_kd(&fw) == 4.0f && fw.gain_scale == 1.0f);
    c.box_kp = 40.0f; c.box_kd = -1.0f; c.joint_gain_scale = 0.0f;
    assert_int_equal(fw_command(&fw, &c), 0);
    assert_true(fw_box_kp(&fw) == 40.0f && fw_box_kd(&fw) == 4.0f && fw.gain_scale == 0.0f);
    tu_step(&fw, now, &js, NULL, &out);
    tu_step(&fw, now + TU_MS, &js, NULL, &out);
    /* no joint PD: tau = tau_id + scale * tau_contact; box servo with kp 40 */
    {
        const float theta_des = 0.099609375f, theta = 0.099609375f; /* the plan at the sample's capture: row 0 */
        const float tau_servo = 40.0f * (theta_des - theta) + 4.0f * 0.099609375f;
        const float scale = 1.0f + 0.1f * tau_servo;
        assert_float_equal(out.terms.box_tau_servo, tau_servo, 1e-6f);
        assert_float_equal(out.command.torque[1], 3.0f + scale * 4.0f, 1e-5f);
    }
    c.box_kp = -1.0f; c.box_kd = -1.0f; c.joint_gain_scale = -1.0f; /* back to the plan's */
    assert_int_equal(fw_command(&fw, &c), 0);
    assert_true(fw_box_kp(&fw) == 20.0f && fw.gain_scale == 1.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_idle),
        cmocka_unit_test(test_loaded),
        cmocka_unit_test(test_armed_approach_then_hold),
        cmocka_unit_test(test_running_to_done_and_hold),
        cmocka_unit_test(test_fault_state_and_reset),
        cmocka_unit_test(test_set_gains),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
