/* Helpers of the firmware unit tests (see the header). */
#include "fw_test_util.h"

#include <stdio.h>
#include <string.h>

uint8_t tu_plan[FW_PLAN_BUFFER_BYTES];
uint32_t tu_plan_len;
static uint32_t g_a[FW_PLAN_BUFFER_BYTES / 4], g_b[FW_PLAN_BUFFER_BYTES / 4];
static float g_values[64 * 1024];

float tu_fill_default(uint32_t k, int c)
{
    const int J = TU_J;
    if (c < J) return 0.5f + 0.25f * (float)c + 0.009765625f * (float)k; /* 0.01 -> 10/1024 */
    if (c < 2 * J) return 1.0f;
    if (c < 3 * J) return 2.0f + (float)(c - 2 * J);
    if (c < 4 * J) return 4.0f;
    if (c == PB_BOX_THETA(J)) return 0.099609375f + 0.0009765625f * (float)k; /* 102/1024 + k/1024 */
    if (c == PB_BOX_THETAD(J)) return 0.099609375f;
    if (c == PB_HAND_FORCE(J, 0)) return 3.0f;
    if (c == PB_HAND_FORCE(J, 1)) return 4.0f;
    if (c >= PB_HAND_FORCE(J, 2) && c <= PB_HAND_FORCE(J, 5)) return 0.0f;
    if (c == PB_BOX_TORQUE(J)) return 10.0f;
    if (c == PB_RATIO(J, 0)) return 0.5f;
    if (c == PB_RATIO(J, 1)) return 0.0f;
    if (c == PB_CONTACT(J, 0)) return 1.0f;
    return 0.0f;
}

uint32_t tu_build(pb_spec_t *spec, uint32_t samples, tu_fill_fn fill)
{
    pb_spec_t s;
    uint32_t k;
    int c, C;
    if (!spec) {
        pb_spec_default(&s, TU_J, samples, TU_ID);
        spec = &s;
    }
    spec->samples = samples;
    C = PB_CHANNELS(spec->joints);
    for (k = 0; k < samples; ++k)
        for (c = 0; c < C; ++c) g_values[k * (uint32_t)C + (uint32_t)c] = (fill ? fill : tu_fill_default)(k, c);
    tu_plan_len = pb_write(spec, g_values, tu_plan, sizeof tu_plan);
    return tu_plan_len;
}

uint32_t tu_read_real_plan(void)
{
    FILE *f = fopen(FW_TEST_PLAN, "rb");
    if (!f) fail_msg("cannot open %s (built by exemplar-plan)", FW_TEST_PLAN);
    tu_plan_len = (uint32_t)fread(tu_plan, 1, sizeof tu_plan, f);
    fclose(f);
    return tu_plan_len;
}

uint32_t tu_real_identity(void)
{
    static uint8_t buf[1 << 20];
    size_t n;
    FILE *f = fopen(FW_TEST_URDF, "rb");
    if (!f) fail_msg("cannot open %s", FW_TEST_URDF);
    n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    return plan_crc32(buf, n);
}

void tu_config(fw_config_t *cfg, uint32_t identity, int joints)
{
    fw_robot_t r;
    r.identity = identity;
    r.joints = (uint16_t)joints;
    fw_config_default(cfg, &r);
    cfg->approach_ns = 10 * TU_MS;
    cfg->safe_ramp_ns = 100 * TU_MS;
    cfg->contact_ramp_ns = 0; /* the control-law tests take the contact feedforward whole; test_control checks the soft start */
}

void tu_init(fw_t *fw, const fw_config_t *cfg)
{
    fw_init(fw, cfg, (uint8_t *)g_a, (uint8_t *)g_b, FW_PLAN_BUFFER_BYTES);
}

fw_ack_t tu_upload(fw_t *fw, const uint8_t *plan, uint32_t len, int32_t id, int chunk)
{
    fw_chunk_t c;
    fw_ack_t a;
    uint32_t off = 0;
    memset(&c, 0, sizeof c);
    memset(&a, 0, sizeof a);
    c.upload_id = id;
    c.total_size = (int32_t)len;
    c.plan_crc = fw_rd_u32(plan + len - 4);
    do {
        c.offset = (int32_t)off;
        c.length = (int32_t)(len - off < (uint32_t)chunk ? len - off : (uint32_t)chunk);
        c.data = plan + off;
        a = fw_upload(fw, &c);
        off += (uint32_t)c.length;
    } while (off < len && a.status == FW_UPLOAD_OK);
    return a;
}

int tu_cmd(fw_t *fw, int command)
{
    fw_command_t c;
    memset(&c, 0, sizeof c);
    c.command = command;
    c.sequence = 7;
    return fw_command(fw, &c);
}

void tu_joint_at_plan(const fw_t *fw, fw_joint_state_t *js, int64_t k)
{
    int j;
    memset(js, 0, sizeof *js);
    js->step = k;
    js->num_joints = (int)fw->cfg.robot.joints;
    for (j = 0; j < js->num_joints; ++j)
        js->q[j] = fw->plan.bytes ? fw_plan_value(&fw->plan, FW_SLOT_Q(j), 0) : 0.0f;
}

void tu_step(fw_t *fw, int64_t now, const fw_joint_state_t *js, const fw_box_sample_t *box, fw_outputs_t *out)
{
    fw_inputs_t in;
    in.now_ns = now;
    in.joint = js;
    in.box = box;
    fw_step(fw, &in, out);
}

void tu_to_running(fw_t *fw, int64_t *now, fw_joint_state_t *js, fw_box_sample_t *box)
{
    fw_config_t cfg;
    fw_outputs_t out;
    tu_config(&cfg, TU_ID, TU_J);
    tu_init(fw, &cfg);
    tu_build(NULL, 11, NULL);
    assert_int_equal(tu_upload(fw, tu_plan, tu_plan_len, 1, 1024).status, FW_UPLOAD_COMPLETE);
    assert_int_equal(tu_cmd(fw, FW_CMD_LOAD), 0);
    tu_joint_at_plan(fw, js, 0);
    box->valid = 1;
    box->theta = fw_plan_value(&fw->plan, FW_SLOT_BOX_THETA, 0);
    box->capture_ns = *now;
    tu_step(fw, *now, js, box, &out);
    assert_int_equal(tu_cmd(fw, FW_CMD_ARM), 0);
    *now += TU_MS;
    tu_step(fw, *now, js, NULL, &out); /* approach starts */
    *now += fw->cfg.approach_ns;
    tu_step(fw, *now, js, NULL, &out); /* approach ends */
    assert_int_equal(fw->state, FW_STATE_ARMED);
    box->capture_ns = *now;
    tu_step(fw, *now, js, box, &out);
    assert_int_equal(tu_cmd(fw, FW_CMD_START), 0);
    *now += TU_MS;
}
