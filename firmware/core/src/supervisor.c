/* The supervisor: the ONE place where the core's state changes. A table of
 * events (which states each is allowed from, which state it leads to) and one
 * transition function, fw_transition(), that applies it with the target
 * state's entry actions (Crazyflie style: the commands, the step and the port's
 * fault reports ask for an event, and never write fw->state themselves).
 * The command handlers check their own preconditions (each refusal has a
 * reason) and ask the table whether the current state allows the event. */
#include <math.h>
#include <string.h>

#include "fw_internal.h"

#define S(x) (1u << (x))
#define ANY_STATE (S(FW_STATE_IDLE) | S(FW_STATE_LOADED) | S(FW_STATE_ARMED) | S(FW_STATE_RUNNING) | \
                   S(FW_STATE_DONE) | S(FW_STATE_FAULT))

typedef struct {
    unsigned from;   /* mask of the states the event is allowed from */
    fw_state_t to;
    int time_zero_now; /* 1: the new state's time zero is the current step (the step asked);
                        * 0: it is the next step (a command between steps asked) */
} fw_transition_rule_t;

/* Indexed by fw_event_t (README: "State machine"). */
static const fw_transition_rule_t k_rules[FW_EVENT_COUNT] = {
    /* FW_EVENT_LOAD     */ {S(FW_STATE_IDLE) | S(FW_STATE_LOADED), FW_STATE_LOADED, 0},
    /* FW_EVENT_ARM      */ {S(FW_STATE_LOADED), FW_STATE_ARMED, 0},
    /* FW_EVENT_START    */ {S(FW_STATE_ARMED), FW_STATE_RUNNING, 0},
    /* FW_EVENT_PLAN_END */ {S(FW_STATE_RUNNING), FW_STATE_DONE, 1},
    /* FW_EVENT_RESET    */ {S(FW_STATE_IDLE) | S(FW_STATE_LOADED) | S(FW_STATE_DONE) | S(FW_STATE_FAULT),
                             FW_STATE_IDLE, 0},
    /* FW_EVENT_FAULT    */ {ANY_STATE, FW_STATE_FAULT, 0},
};

int fw_state_active(fw_state_t s)
{
    return s == FW_STATE_ARMED || s == FW_STATE_RUNNING || s == FW_STATE_DONE;
}

int fw_state_box(fw_state_t s) { return s == FW_STATE_RUNNING || s == FW_STATE_DONE; }

void fw_supervisor_init(fw_t *fw)
{
    fw->state = FW_STATE_IDLE;
    fw->entry_pending = 0;
}

int fw_event_allowed(const fw_t *fw, fw_event_t ev)
{
    return (k_rules[ev].from & S(fw->state)) != 0u;
}

/* Entering FAULT: the hold pose and torques come from the moment of the fault. */
static void fault_entry(fw_t *fw)
{
    int j;
    fw->safe_active = fw_state_active(fw->state);
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        const float q = fw->joint.q[j];
        fw->q_hold[j] = fw->have_joint && isfinite(q) ? q : fw->last_q_des[j];
        fw->tau_hold[j] = fw->safe_active ? fw->last_tau_id[j] : 0.0f;
    }
}

int fw_transition(fw_t *fw, fw_event_t ev, uint32_t fault_bits)
{
    const fw_transition_rule_t *r = &k_rules[ev];
    if (!fw_event_allowed(fw, ev)) return FW_REFUSE_WRONG_STATE;
    if (ev == FW_EVENT_FAULT) {
        /* bits latch in any state; FAULT is entered once (its hold is not re-taken) */
        fw->fault_bits |= fault_bits;
        if (fw->fault_cycle < 0) fw->fault_cycle = fw->cycles;
        if (fw->state == FW_STATE_FAULT) return FW_REFUSE_NONE;
        fault_entry(fw);
    } else if (ev == FW_EVENT_RESET) {
        fw->fault_bits = 0u;
        fw->fault_cycle = -1;
        fw->fault_joint = -1;
    }
    fw->state = r->to;
    if (r->time_zero_now) {
        fw->state_t0_ns = fw->now_ns;
        fw->entry_pending = 0;
    } else {
        fw->entry_pending = 1; /* time zero (and ARMED's approach start) at the next step */
    }
    return FW_REFUSE_NONE;
}

static int cmd_load(fw_t *fw)
{
    uint8_t *old;
    if (!fw_event_allowed(fw, FW_EVENT_LOAD)) return FW_REFUSE_WRONG_STATE;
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
    return fw_transition(fw, FW_EVENT_LOAD, 0u);
}

static int cmd_arm(fw_t *fw)
{
    if (!fw_event_allowed(fw, FW_EVENT_ARM)) return FW_REFUSE_WRONG_STATE;
    if (!fw->have_joint || fw->joint_age >= fw->cfg.joint_stale_cycles) return FW_REFUSE_NO_JOINT_STATE;
    if (fw_check_joint_state(fw, &fw->joint) != 0u) return FW_REFUSE_OUTSIDE_LIMITS;
    return fw_transition(fw, FW_EVENT_ARM, 0u);
}

static int cmd_start(fw_t *fw)
{
    if (!fw_event_allowed(fw, FW_EVENT_START)) return FW_REFUSE_WRONG_STATE;
    if (fw->entry_pending || fw->now_ns - fw->state_t0_ns < fw->cfg.approach_ns + fw->cfg.contact_ramp_ns)
        return FW_REFUSE_APPROACH; /* the move to q(0) and the guarded close (fw.c armed_setpoint) */
    if (fw->box.samples == 0 || fw->now_ns - fw->box.capture_ns > fw->cfg.box_stale_ns) return FW_REFUSE_NO_BOX_STATE;
    return fw_transition(fw, FW_EVENT_START, 0u);
}

static int cmd_reset(fw_t *fw)
{
    if (!fw_event_allowed(fw, FW_EVENT_RESET)) return FW_REFUSE_WRONG_STATE;
    memset(&fw->plan, 0, sizeof fw->plan);
    fw->box_kp_override = fw->box_kd_override = -1.0f;
    fw->gain_scale = 1.0f;
    return fw_transition(fw, FW_EVENT_RESET, 0u);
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
    case FW_CMD_ABORT: r = fw_transition(fw, FW_EVENT_FAULT, FW_FAULT_ABORTED); break; /* always accepted */
    case FW_CMD_RESET: r = cmd_reset(fw); break;
    case FW_CMD_SET_GAINS: r = cmd_set_gains(fw, cmd); break;
    default: r = FW_REFUSE_UNKNOWN_COMMAND; break;
    }
    fw->last_command_sequence = cmd->sequence;
    fw->last_refusal = r;
    return r;
}

void fw_report_drive_fault(fw_t *fw, int joint)
{
    /* A fault already latched keeps its bits (as the step's own faults do in FAULT). */
    if (fw->state == FW_STATE_FAULT) return;
    if (fw->fault_joint < 0 && joint >= 0 && joint < (int)fw->cfg.robot.joints) fw->fault_joint = joint;
    (void)fw_transition(fw, FW_EVENT_FAULT, FW_FAULT_DRIVE);
}

void fw_report_rx_error(fw_t *fw) { fw->rx_errors++; }

float fw_box_kp(const fw_t *fw) { return fw->box_kp_override >= 0.0f ? fw->box_kp_override : fw->plan.box_kp; }
float fw_box_kd(const fw_t *fw) { return fw->box_kd_override >= 0.0f ? fw->box_kd_override : fw->plan.box_kd; }
