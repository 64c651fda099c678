/* The replay driver (replay.h): plan upload and LOAD, one recorded step, and
 * the comparison with the recording's answers. */
#include "replay.h"

#include <string.h>

void rp_config(fw_config_t *cfg, const sc_header_t *h)
{
    fw_robot_t robot;
    robot.identity = h->identity;
    robot.joints = (uint16_t)h->joints;
    fw_config_default(cfg, &robot);
    cfg->period_ns = h->period_ns;
    cfg->approach_ns = h->approach_ns;
}

int rp_load(fw_t *fw, uint32_t len, uint32_t plan_crc, rp_read_fn read, void *ctx)
{
    uint8_t chunk[FW_UPLOAD_CHUNK_MAX];
    fw_chunk_t c;
    fw_ack_t a;
    fw_command_t cmd;
    uint32_t off;
    memset(&c, 0, sizeof c);
    c.upload_id = 1;
    c.total_size = (int32_t)len;
    c.plan_crc = plan_crc;
    a.status = FW_UPLOAD_OK;
    a.reason = 0;
    for (off = 0; off < len; off += FW_UPLOAD_CHUNK_MAX) {
        const uint32_t n = len - off < FW_UPLOAD_CHUNK_MAX ? len - off : FW_UPLOAD_CHUNK_MAX;
        if (read(ctx, chunk, n) != 0) return FW_PLAN_SIZE_MISMATCH;
        c.offset = (int32_t)off;
        c.length = (int32_t)n;
        c.data = chunk;
        a = fw_upload(fw, &c);
        if (a.status == FW_UPLOAD_REFUSED) return a.reason;
    }
    if (a.status != FW_UPLOAD_COMPLETE) return FW_PLAN_SIZE_MISMATCH;
    memset(&cmd, 0, sizeof cmd);
    cmd.command = FW_CMD_LOAD;
    return fw_command(fw, &cmd);
}

int rp_read_memory(void *ctx, uint8_t *buf, uint32_t n)
{
    const uint8_t **src = (const uint8_t **)ctx;
    memcpy(buf, *src, n);
    *src += n;
    return 0;
}

void rp_command(fw_t *fw, const sc_step_t *s, sc_result_t *r)
{
    fw_command_t c;
    r->refusal = 0;
    if (s->command == 0) return;
    memset(&c, 0, sizeof c);
    c.command = s->command;
    c.sequence = (int32_t)s->now_ns;
    c.box_kp = c.box_kd = c.joint_gain_scale = -1.0f;
    r->refusal = fw_command(fw, &c);
}

void rp_inputs(const sc_step_t *s, fw_inputs_t *in)
{
    in->now_ns = s->now_ns;
    in->joint = s->has_joint ? &s->joint : NULL;
    in->box = s->has_box ? &s->box : NULL;
}

void rp_result(const fw_t *fw, const fw_outputs_t *out, uint32_t joints, sc_result_t *r)
{
    fw_snapshot_t snap;
    uint32_t j;
    fw_get_snapshot(fw, &snap);
    r->state = (int32_t)snap.state;
    r->mode = out->command.mode;
    for (j = 0; j < FW_MAX_JOINTS; ++j) r->torque[j] = j < joints ? out->command.torque[j] : 0.0f;
}

void rp_step(fw_t *fw, const sc_step_t *s, uint32_t joints, sc_result_t *r)
{
    fw_inputs_t in;
    fw_outputs_t out;
    rp_command(fw, s, r);
    rp_inputs(s, &in);
    fw_step(fw, &in, &out);
    rp_result(fw, &out, joints, r);
}

void rp_compare_init(rp_compare_t *c)
{
    memset(c, 0, sizeof *c);
    c->worst_joint = -1;
}

void rp_compare_add(rp_compare_t *c, const sc_step_t *s, const sc_result_t *got, uint32_t joints)
{
    uint32_t j;
    if (got->refusal != s->want.refusal || got->state != s->want.state || got->mode != s->want.mode) c->mismatches++;
    for (j = 0; j < joints; ++j) {
        const float d = got->torque[j] - s->want.torque[j];
        const float a = d < 0.0f ? -d : d;
        if (!(a <= c->max_abs_diff)) { /* NaN too */
            c->max_abs_diff = a <= 1e30f ? a : 1e30f;
            c->worst_step = c->steps;
            c->worst_joint = (int)j;
        }
    }
    c->steps++;
}
