/* The supervisor: the state machine's command handling (idle, loaded, armed,
 * running, done, fault); each illegal command is refused with a reason. */
#include <math.h>
#include <string.h>

#include "fw_internal.h"

int fw_state_active(fw_state_t s)
{
    return s == FW_STATE_ARMED || s == FW_STATE_RUNNING || s == FW_STATE_DONE;
}

int fw_state_box(fw_state_t s) { return s == FW_STATE_RUNNING || s == FW_STATE_DONE; }

void fw_enter(fw_t *fw, fw_state_t s)
{
    fw->state = s;
    fw->entry_pending = 1;
}

void fw_enter_fault(fw_t *fw, uint32_t bits)
{
    int j;
    fw->fault_bits |= bits;
    if (fw->fault_cycle < 0) fw->fault_cycle = fw->cycles;
    if (fw->state == FW_STATE_FAULT) return;
    fw->safe_active = fw_state_active(fw->state);
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        const float q = fw->joint.q[j];
        fw->q_hold[j] = fw->have_joint && isfinite(q) ? q : fw->last_q_des[j];
        fw->tau_hold[j] = fw->safe_active ? fw->last_tau_id[j] : 0.0f;
    }
    fw_enter(fw, FW_STATE_FAULT);
}

static int cmd_load(fw_t *fw)
{
    uint8_t *old;
    if (fw->state != FW_STATE_IDLE && fw->state != FW_STATE_LOADED) return FW_REFUSE_WRONG_STATE;
    switch (fw->upload.status) {
    case FW_UPLOAD_NONE: return FW_REFUSE_NO_UPLOAD;
    case FW_UPLOAD_OK: return FW_REFUSE_UPLOAD_INCOMPLETE;
    case FW_UPLOAD_REFUSED: return fw->upload.reason;
    default: break;
    }
    /* The completed upload becomes the plan; the old plan's buffer takes the next upload. */
    old = fw->plan_buf;
    fw->plan = fw->upload.plan;
    fw->plan_buf = fw->upload.buf;
    fw_upload_init(&fw->upload, old, fw->upload.capacity);
    fw->box_kp_override = fw->box_kd_override = -1.0f;
    fw->gain_scale = 1.0f;
    fw_enter(fw, FW_STATE_LOADED);
    return FW_REFUSE_NONE;
}

static int cmd_arm(fw_t *fw)
{
    if (fw->state != FW_STATE_LOADED) return FW_REFUSE_WRONG_STATE;
    if (!fw->have_joint || fw->joint_age >= fw->cfg.joint_stale_cycles) return FW_REFUSE_NO_JOINT_STATE;
    if (fw_check_joint_state(fw, &fw->joint) != 0u) return FW_REFUSE_OUTSIDE_LIMITS;
    fw_enter(fw, FW_STATE_ARMED);
    return FW_REFUSE_NONE;
}

static int cmd_start(fw_t *fw)
{
    if (fw->state != FW_STATE_ARMED) return FW_REFUSE_WRONG_STATE;
    if (fw->entry_pending || fw->now_ns - fw->state_t0_ns < fw->cfg.approach_ns) return FW_REFUSE_APPROACH;
    if (fw->box.samples == 0 || fw->now_ns - fw->box.capture_ns > fw->cfg.box_stale_ns) return FW_REFUSE_NO_BOX_STATE;
    fw_enter(fw, FW_STATE_RUNNING);
    return FW_REFUSE_NONE;
}

static int cmd_reset(fw_t *fw)
{
    if (fw->state == FW_STATE_ARMED || fw->state == FW_STATE_RUNNING) return FW_REFUSE_WRONG_STATE;
    fw->fault_bits = 0u;
    fw->fault_cycle = -1;
    memset(&fw->plan, 0, sizeof fw->plan);
    fw->box_kp_override = fw->box_kd_override = -1.0f;
    fw->gain_scale = 1.0f;
    fw_enter(fw, FW_STATE_IDLE);
    return FW_REFUSE_NONE;
}

static int cmd_set_gains(fw_t *fw, const fw_command_t *c)
{
    if (!isfinite(c->box_kp) || !isfinite(c->box_kd) || !isfinite(c->joint_gain_scale) ||
        c->box_kp > fw->cfg.box_gain_max || c->box_kd > fw->cfg.box_gain_max ||
        c->joint_gain_scale > fw->cfg.gain_scale_max)
        return FW_REFUSE_BAD_GAINS;
    fw->box_kp_override = c->box_kp < 0.0f ? -1.0f : c->box_kp;
    fw->box_kd_override = c->box_kd < 0.0f ? -1.0f : c->box_kd;
    fw->gain_scale = c->joint_gain_scale < 0.0f ? 1.0f : c->joint_gain_scale;
    return FW_REFUSE_NONE;
}

int fw_command(fw_t *fw, const fw_command_t *cmd)
{
    int r;
    switch (cmd->command) {
    case FW_CMD_LOAD: r = cmd_load(fw); break;
    case FW_CMD_ARM: r = cmd_arm(fw); break;
    case FW_CMD_START: r = cmd_start(fw); break;
    case FW_CMD_ABORT: fw_enter_fault(fw, FW_FAULT_ABORTED); r = FW_REFUSE_NONE; break;
    case FW_CMD_RESET: r = cmd_reset(fw); break;
    case FW_CMD_SET_GAINS: r = cmd_set_gains(fw, cmd); break;
    default: r = FW_REFUSE_UNKNOWN_COMMAND; break;
    }
    fw->last_command_sequence = cmd->sequence;
    fw->last_refusal = r;
    return r;
}

float fw_box_kp(const fw_t *fw) { return fw->box_kp_override >= 0.0f ? fw->box_kp_override : fw->plan.box_kp; }
float fw_box_kd(const fw_t *fw) { return fw->box_kd_override >= 0.0f ? fw->box_kd_override : fw->plan.box_kd; }
