/* The port's side of the core: fw_report_drive_fault (FAULT with
 * FW_FAULT_DRIVE, the joint named, command bookkeeping untouched, no pile-up
 * in FAULT, cleared by RESET), fw_report_rx_error, and fw_get_snapshot as the
 * port's only view of the state and counters. */
#include <string.h>

#include "fw_test_util.h"

static fw_t fw;
static fw_joint_state_t js;
static fw_box_sample_t box;
static fw_outputs_t out;

static void test_drive_fault_from_running(void **state)
{
    fw_snapshot_t s;
    fw_command_t c;
    int64_t now = 0;
    (void)state;
    tu_to_running(&fw, &now, &js, &box);
    memset(&c, 0, sizeof c);
    c.command = FW_CMD_SET_GAINS;
    c.sequence = 41;
    c.box_kp = 1e9f; /* refused: last_refusal 109 */
    c.box_kd = 1.0f;
    c.joint_gain_scale = 1.0f;
    assert_int_equal(fw_command(&fw, &c), FW_REFUSE_BAD_GAINS);
    fw_report_drive_fault(&fw, 2);
    fw_get_snapshot(&fw, &s);
    assert_int_equal(s.state, FW_STATE_FAULT);
    assert_true(s.fault_bits == FW_FAULT_DRIVE);
    assert_int_equal(s.fault_joint, 2);
    assert_true(s.fault_cycle >= 0);
    assert_int_equal(s.last_refusal, FW_REFUSE_BAD_GAINS); /* the host's command bookkeeping is left alone */
    assert_int_equal(s.last_command_sequence, 41);
    assert_true(s.driving); /* safe mode from a torque state */
    tu_step(&fw, now, &js, NULL, &out);
    assert_int_equal(out.command.mode, FW_MODE_SAFE);
    /* in FAULT nothing piles up: another drive, or the same, changes nothing */
    fw_report_drive_fault(&fw, 0);
    fw_get_snapshot(&fw, &s);
    assert_true(s.fault_bits == FW_FAULT_DRIVE);
    assert_int_equal(s.fault_joint, 2);
    assert_int_equal(tu_cmd(&fw, FW_CMD_RESET), 0);
    fw_get_snapshot(&fw, &s);
    assert_int_equal(s.state, FW_STATE_IDLE);
    assert_true(s.fault_bits == 0u && s.fault_joint == -1 && s.fault_cycle == -1);
    assert_false(s.driving);
}

static void test_drive_fault_while_limp(void **state)
{
    fw_config_t cfg;
    fw_snapshot_t s;
    (void)state;
    tu_config(&cfg, TU_ID, TU_J);
    tu_init(&fw, &cfg);
    fw_report_drive_fault(&fw, 99); /* not a joint of this robot: faults, names none */
    fw_get_snapshot(&fw, &s);
    assert_int_equal(s.state, FW_STATE_FAULT);
    assert_true(s.fault_bits == FW_FAULT_DRIVE);
    assert_int_equal(s.fault_joint, -1);
    assert_false(s.driving); /* from IDLE: safe mode applies no torque */
    tu_step(&fw, 0, NULL, NULL, &out);
    assert_int_equal(out.command.mode, FW_MODE_SAFE);
    assert_true(out.command.torque[0] == 0.0f);
}

static void test_rx_errors_and_snapshot(void **state)
{
    fw_config_t cfg;
    fw_snapshot_t s;
    (void)state;
    tu_config(&cfg, TU_ID, TU_J);
    tu_init(&fw, &cfg);
    fw_get_snapshot(&fw, &s);
    assert_int_equal(s.state, FW_STATE_IDLE);
    assert_true(s.rx_errors == 0 && s.cycles == 0 && s.joint_state_step == -1 && !s.have_plan);
    assert_int_equal(s.upload_status, FW_UPLOAD_NONE);
    fw_report_rx_error(&fw);
    fw_report_rx_error(&fw);
    tu_step(&fw, TU_MS, NULL, NULL, &out);
    fw_get_snapshot(&fw, &s);
    assert_true(s.rx_errors == 2 && s.cycles == 1 && s.now_ns == TU_MS);
    tu_build(NULL, 11, NULL);
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 5, 300).status, FW_UPLOAD_COMPLETE);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
    fw_get_snapshot(&fw, &s);
    assert_true(s.have_plan && s.plan_samples == 11u && s.plan_period_us == 10000u);
    assert_true(s.plan_crc == fw_rd_u32(tu_plan + tu_plan_len - 4));
    assert_int_equal(s.state, FW_STATE_LOADED);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drive_fault_from_running),
        cmocka_unit_test(test_drive_fault_while_limp),
        cmocka_unit_test(test_rx_errors_and_snapshot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
