/* Safety: every fault bit (stale joint state within 3 cycles, stale box state
 * after 100 ms, torque limit, position and velocity limits, NaN anywhere,
 * abort), the latch until RESET, and the safe-mode command (hold with
 * damping, holding torques ramped down) computed by hand. */
#include <math.h>
#include <string.h>

#include "fw_test_util.h"

static fw_t fw;
static fw_joint_state_t js;
static fw_box_sample_t box;
static fw_outputs_t out;
static int64_t now;

static void running(void)
{
    now = 0;
    tu_to_running(&fw, &now, &js, &box);
    tu_step(&fw, now, &js, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_RUNNING);
}

static void step(const fw_joint_state_t *j, const fw_box_sample_t *b)
{
    now += TU_MS;
    tu_step(&fw, now, j, b, &out);
}

static void test_joint_state_stale_within_3_cycles(void **state)
{
    (void)state;
    running();
    step(NULL, NULL);
    step(NULL, NULL);
    assert_int_equal(fw.state, FW_STATE_RUNNING); /* 2 cycles without a new state: still running */
    assert_int_equal(out.command.mode, FW_MODE_TORQUE);
    step(NULL, NULL);                             /* the 3rd: fault */
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_JOINT_STALE);
    assert_int_equal(out.command.mode, FW_MODE_SAFE); /* and the commands go on */
    assert_int_equal(fw.stale_joint_states, 3);
    step(&js, NULL); /* the state comes back: still FAULT until RESET */
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_JOINT_STALE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), 0);
    assert_int_equal(fw.fault_bits, 0u);
    /* a joint state with the wrong joint count is no joint state (and an rx error) */
    running();
    js.num_joints = TU_J + 1;
    step(&js, NULL);
    step(&js, NULL);
    step(&js, NULL);
    assert_true(fw.fault_bits == FW_FAULT_JOINT_STALE);
    assert_int_equal(fw.rx_errors, 3);
    js.num_joints = TU_J;
}

static void test_box_state_stale_after_100_ms(void **state)
{
    int64_t captured;
    (void)state;
    running();
    captured = box.capture_ns;
    while (now + TU_MS - captured <= 100 * TU_MS) {
        step(&js, NULL);
        assert_int_equal(fw.state, FW_STATE_RUNNING);
    }
    assert_int_equal(now - captured, 100 * TU_MS); /* exactly 100 ms old: still fine */
    step(&js, NULL);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_BOX_STALE);
    assert_int_equal(fw.stale_box_states, 1);
    /* an invalid sample (tracker lost the box) does not refresh it */
    running();
    box.valid = 0;
    for (captured = box.capture_ns; now - captured < 120 * TU_MS;) {
        box.capture_ns = now;
        step(&js, &box);
    }
    assert_true(fw.fault_bits == FW_FAULT_BOX_STALE);
    box.valid = 1;
}

static void test_torque_limit(void **state)
{
    float limit;
    (void)state;
    running();
    js.q[0] -= 0.5f; /* kp 100 * 0.5 = 50 N m of PD: within 100 */
    step(&js, NULL);
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    js.q[0] -= 0.5f; /* 100 N m of PD plus the feedforward: beyond */
    step(&js, NULL);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_TORQUE_LIMIT);
    limit = fw.plan.joint[0].effort;
    assert_true(fabsf(out.command.torque[0]) <= limit); /* what is sent never exceeds it */
}

static void test_position_and_velocity_limits(void **state)
{
    (void)state;
    running();
    js.q[2] = 3.0f + 0.019f; /* within the 0.02 rad margin (and within torque) */
    fw.gain_scale = 0.0f;
    step(&js, NULL);
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    js.q[2] = 3.0f + 0.021f;
    step(&js, NULL);
    assert_int_equal(fw.state, FW_STATE_FAULT);
    assert_true(fw.fault_bits == FW_FAULT_POSITION_LIMIT);
    running();
    js.q[1] = -3.05f;
    fw.gain_scale = 0.0f;
    step(&js, NULL);
    assert_true(fw.fault_bits == FW_FAULT_POSITION_LIMIT);
    running();
    fw.gain_scale = 0.0f;
    js.qd[1] = -14.9f; /* velocity limit 10, factor 1.5 */
    step(&js, NULL);
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    js.qd[1] = -15.1f;
    step(&js, NULL);
    assert_true(fw.fault_bits == FW_FAULT_VELOCITY_LIMIT);
    js.qd[1] = 0.0f;
}

static void test_nan_anywhere(void **state)
{
    (void)state;
    running();
    js.q[1] = NAN;
    step(&js, NULL);
    assert_true(fw.fault_bits == FW_FAULT_NON_FINITE);
    assert_int_equal(out.command.mode, FW_MODE_SAFE);
    assert_true(isfinite(out.command.torque[1]));
    running();
    js.qd[0] = INFINITY;
    step(&js, NULL);
    assert_true(fw.fault_bits == FW_FAULT_NON_FINITE);
    js.qd[0] = 0.0f;
    running();
    js.tau[2] = NAN; /* even the measured torque */
    step(&js, NULL);
    assert_true(fw.fault_bits == FW_FAULT_NON_FINITE);
    js.tau[2] = 0.0f;
    running();
    box.theta = NAN; /* a "valid" box sample with a NaN */
    step(&js, &box);
    assert_true(fw.fault_bits == FW_FAULT_NON_FINITE);
    /* ... which only counts as an rx error while the box servo is off */
    tu_cmd(&fw, FW_CMD_RESET);
    step(&js, &box);
    assert_int_equal(fw.state, FW_STATE_IDLE);
    assert_int_equal(fw.rx_errors, 1);
    box.theta = 0.0f;
}

static void test_safe_mode_command_by_hand(void **state)
{
    int64_t t_fault;
    float q_hold0, tau_id0, r;
    (void)state;
    running();
    q_hold0 = js.q[0];
    step(&js, NULL);
    tau_id0 = out.terms.tau_ff[0] - out.terms.force_scale * 4.0f; /* tau_id of the last torque cycle (2) */
    assert_float_equal(tau_id0, 2.0f, 1e-5f);
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    js.q[0] = q_hold0 - 0.1f; /* the arm sags 0.1 rad, moving at -0.5 rad/s */
    js.qd[0] = -0.5f;
    step(&js, NULL);          /* t0 of the safe mode */
    t_fault = now;
    /* r = 1: 100 * 0.1 + 2 - 10 * (-0.5) = 17 */
    assert_int_equal(out.command.mode, FW_MODE_SAFE);
    assert_float_equal(out.command.torque[0], 100.0f * 0.1f + 2.0f + 5.0f, 1e-4f);
    /* a quarter into the 100 ms ramp: r = 0.75 */
    now = t_fault + 25 * TU_MS - TU_MS;
    step(&js, NULL);
    r = 0.75f;
    assert_float_equal(out.command.torque[0], r * (10.0f + 2.0f) + 5.0f, 1e-4f);
    /* after the ramp: damping only */
    now = t_fault + 150 * TU_MS - TU_MS;
    step(&js, NULL);
    assert_float_equal(out.command.torque[0], 5.0f, 1e-5f);
    js.qd[0] = 20.0f; /* damping is clamped to the effort limit too */
    step(&js, NULL);
    assert_true(out.command.torque[0] == -100.0f);
    /* with the joint state gone stale: neither PD nor damping (no measurement to act on) */
    js.qd[0] = -0.5f;
    now = t_fault;
    step(NULL, NULL);
    step(NULL, NULL);
    step(NULL, NULL);
    assert_float_equal(out.command.torque[0], (1.0f - 3.0f / 100.0f) * 2.0f, 1e-4f);
}

/* Found by fuzz/fw_lcm.c: a finite but absurd joint state after the ramp (r = 0)
 * made the PD term inf and 0 * inf a NaN torque; such a term is dropped. */
static void test_safe_mode_absurd_measurement_is_finite(void **state)
{
    int64_t t_fault;
    int j;
    (void)state;
    running();
    assert_int_equal(tu_cmd(&fw, FW_CMD_ABORT), 0);
    step(&js, NULL);
    t_fault = now;
    now = t_fault + 150 * TU_MS; /* past the ramp: r = 0 */
    js.q[0] = 1.6e38f;
    js.qd[1] = -3.0e38f;
    step(&js, NULL);
    assert_int_equal(out.command.mode, FW_MODE_SAFE);
    for (j = 0; j < FW_MAX_JOINTS; ++j) assert_true(isfinite(out.command.torque[j]));
    assert_true(out.command.torque[0] == 0.0f); /* no PD after the ramp, and qd[0] is still 0 */
    assert_true(out.command.torque[1] == 0.0f); /* the overflowing damping dropped */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_joint_state_stale_within_3_cycles),
        cmocka_unit_test(test_box_state_stale_after_100_ms),
        cmocka_unit_test(test_torque_limit),
        cmocka_unit_test(test_position_and_velocity_limits),
        cmocka_unit_test(test_nan_anywhere),
        cmocka_unit_test(test_safe_mode_command_by_hand),
        cmocka_unit_test(test_safe_mode_absurd_measurement_is_finite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
