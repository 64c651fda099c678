/* One control cycle: take the sensors, run the state's entry actions, check
 * safety, compute the state's setpoint and the Fig 11 law, latch faults, and
 * produce the command (never skipped: every cycle has one). */
#include <math.h>
#include <string.h>

#include "fw_internal.h"

void fw_config_default(fw_config_t *c, const fw_robot_t *robot)
{
    c->robot = *robot;
    c->period_ns = 1000000;
    c->joint_stale_cycles = 3;
    c->box_stale_ns = 100000000;
    c->approach_ns = 1000000000;
    c->contact_ramp_ns = 300000000;
    c->safe_ramp_ns = 1000000000;
    c->position_margin = 0.02f;
    c->velocity_factor = 1.5f;
    c->box_alpha = 0.4f;
    c->box_beta = 0.1f;
    c->scale_min = 0.0f;
    c->scale_max = 2.0f;
    c->gain_scale_max = 4.0f;
    c->box_gain_max = 1e4f;
}

void fw_init(fw_t *fw, const fw_config_t *cfg, uint8_t *buf_a, uint8_t *buf_b, uint32_t capacity)
{
    memset(fw, 0, sizeof *fw);
    fw->cfg = *cfg;
    fw_supervisor_init(fw);
    fw->fault_cycle = -1;
    fw->fault_joint = -1;
    fw->plan_buf = buf_a;
    fw_upload_init(&fw->upload, buf_b, capacity);
    fw->box_kp_override = fw->box_kd_override = -1.0f;
    fw->gain_scale = 1.0f;
    fw->joint.step = -1;
    fw->joint_age = cfg->joint_stale_cycles;
    fw_box_reset(&fw->box);
}

fw_ack_t fw_upload(fw_t *fw, const fw_chunk_t *chunk)
{
    const fw_ack_t a = fw_upload_chunk(&fw->upload, chunk, &fw->cfg.robot);
    if (a.malformed) fw_report_rx_error(fw);
    if (a.status == FW_UPLOAD_REFUSED) fw->last_refusal = a.reason;
    return a;
}

/* Sensors of the cycle; returns 1 if a new, well-formed joint state arrived. */
static int take_joint(fw_t *fw, const fw_joint_state_t *js)
{
    int j;
    if (js && js->num_joints == (int)fw->cfg.robot.joints) {
        fw->joint = *js;
        for (j = js->num_joints; j < FW_MAX_JOINTS; ++j) fw->joint.q[j] = fw->joint.qd[j] = fw->joint.tau[j] = 0.0f;
        fw->have_joint = 1;
        fw->joint_age = 0;
        return 1;
    }
    if (js) fw_report_rx_error(fw);
    if (fw->joint_age < 1000000) fw->joint_age++;
    return 0;
}

/* Returns fault bits of the box sample (NaN while the box servo runs). */
static uint32_t take_box(fw_t *fw, const fw_box_sample_t *b)
{
    if (!b) return 0u;
    if (b->valid && !isfinite(b->theta)) {
        if (fw_state_box(fw->state)) return FW_FAULT_NON_FINITE;
        fw_report_rx_error(fw);
        return 0u;
    }
    (void)fw_box_update(&fw->box, b, fw->cfg.box_alpha, fw->cfg.box_beta);
    return 0u;
}

static void entry_actions(fw_t *fw, int64_t now)
{
    int j;
    if (!fw->entry_pending) return;
    fw->entry_pending = 0;
    fw->state_t0_ns = now;
    if (fw->state == FW_STATE_ARMED)
        for (j = 0; j < FW_MAX_JOINTS; ++j) fw->q_start[j] = fw->joint.q[j];
}

/* ARMED: a smoothstep from q_start to q(0) over approach_ns, then hold q(0);
 * inverse-dynamics feedforward of row 0. The contact feedforward of row 0
 * (the contacts active at the plan's start) is 0 during the move and then
 * rises over contact_ramp_ns along a smoothstep (fw_armed_contact): a guarded
 * close. The hands end the move a few mm off the box (the hold's static error
 * and the box pose as seen) and a force stepped in at START drove one across
 * that gap into the box at 0.15 m/s (111 N for 1 ms on a 4.73 kg box against
 * a 70 N bound); under a slowly rising force it closes at F'/k (mm/s) and
 * START finds it pressing the plan's first forces, the box at rest. */
static void armed_setpoint(const fw_t *fw, int64_t now, fw_setpoint_t *sp)
{
    const float T = (float)fw->cfg.approach_ns * 1e-9f;
    float s = 1.0f, h, hd;
    int j;
    fw_plan_sample(&fw->plan, 0, sp);
    if (fw->cfg.approach_ns > 0) s = fw_clampf((float)(now - fw->state_t0_ns) / (float)fw->cfg.approach_ns, 0.0f, 1.0f);
    h = s * s * (3.0f - 2.0f * s);
    hd = fw->cfg.approach_ns > 0 ? 6.0f * s * (1.0f - s) / T : 0.0f;
    for (j = 0; j < (int)fw->plan.joint_count; ++j) {
        const float d = sp->q[j] - fw->q_start[j];
        sp->q[j] = fw->q_start[j] + d * h;
        sp->qd[j] = d * hd;
    }
}

float fw_armed_contact(const fw_config_t *cfg, int64_t since_arm_ns)
{
    const int64_t t = since_arm_ns - cfg->approach_ns;
    float s;
    if (t <= 0) return 0.0f;
    if (cfg->contact_ramp_ns <= 0 || t >= cfg->contact_ramp_ns) return 1.0f;
    s = (float)t / (float)cfg->contact_ramp_ns;
    return s * s * (3.0f - 2.0f * s);
}

void fw_step(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out)
{
    const int64_t now = in->now_ns;
    fw_setpoint_t sp;
    fw_joint_out_t jo;
    fw_box_servo_t bs;
    uint32_t faults;
    int fresh, j;

    fw->now_ns = now;
    fw->cycles++;
    fresh = take_joint(fw, in->joint);
    faults = take_box(fw, in->box);
    entry_actions(fw, now);
    memset(out, 0, sizeof *out);
    out->command.step = fw->have_joint ? fw->joint.step : -1;
    out->command.num_joints = (int)fw->cfg.robot.joints;
    for (j = 0; j < FW_MAX_JOINTS; ++j) out->terms.q[j] = fw->joint.q[j];
    out->terms.box_theta = fw->box.theta;
    out->terms.box_thetad = fw->box.thetad;
    out->terms.force_scale = 1.0f;

    if (fw_state_active(fw->state)) {
        if (!fresh) fw->stale_joint_states++;
        if (fw->joint_age >= fw->cfg.joint_stale_cycles) faults |= FW_FAULT_JOINT_STALE;
        if (fresh) faults |= fw_check_joint_state(fw, &fw->joint);
        if (fw_state_box(fw->state) &&
            (fw->box.samples == 0 || now - fw->box.capture_ns > fw->cfg.box_stale_ns)) {
            fw->stale_box_states++;
            faults |= FW_FAULT_BOX_STALE;
        }
    } else {
        faults &= ~FW_FAULT_NON_FINITE; /* NaN box samples only matter to the box servo */
    }

    if (fw_state_active(fw->state) && faults == 0u) {
        bs.tau_servo = 0.0f;
        bs.scale = 1.0f;
        if (fw->state == FW_STATE_ARMED) {
            armed_setpoint(fw, now, &sp);
            fw->plan_time = 0.0f;
        } else {
            const int64_t end = fw_plan_duration_ns(&fw->plan);
            if (fw->state == FW_STATE_RUNNING && now - fw->state_t0_ns >= end)
                (void)fw_transition(fw, FW_EVENT_PLAN_END, 0u); /* the last row is reached: hold it */
            if (fw->state == FW_STATE_RUNNING) {
                fw_plan_sample(&fw->plan, now - fw->state_t0_ns, &sp);
                fw->plan_time = (float)(now - fw->state_t0_ns) * 1e-9f;
            } else {
                fw_plan_sample(&fw->plan, end, &sp);
                for (j = 0; j < FW_MAX_JOINTS; ++j) sp.qd[j] = 0.0f;
                sp.box_thetad = 0.0f;
                fw->plan_time = (float)end * 1e-9f;
            }
            {
                /* The vision sample is compared with the plan at its capture
                 * time, not now: 20 ms of latency and a 60 Hz sample hold at
                 * 1 rad/s read as a 1.3-1.8 deg error the box does not have,
                 * and at the critical point (where 1/|box_torque| is largest)
                 * that drove the force scale to 0 for 90 ms in closed loop. */
                fw_setpoint_t at_capture = sp;
                const int64_t run_t0 = fw->state == FW_STATE_RUNNING ? fw->state_t0_ns : fw->state_t0_ns - end;
                const int64_t t_capture = fw->box.capture_ns - run_t0;
                fw_setpoint_t ref;
                fw_plan_sample(&fw->plan, t_capture < end ? t_capture : end, &ref);
                at_capture.box_theta = ref.box_theta;
                at_capture.box_thetad = t_capture < end ? ref.box_thetad : 0.0f;
                bs = fw_box_servo(&at_capture, fw->box.theta, fw->box.thetad, fw_box_kp(fw), fw_box_kd(fw),
                                  fw->cfg.scale_min, fw->cfg.scale_max);
            }
        }
        {
            /* ARMED: the guarded close (armed_setpoint); RUNNING and DONE: the
             * contact feedforward whole, scaled by the box servo. */
            const float contact = fw->state == FW_STATE_ARMED ? fw_armed_contact(&fw->cfg, now - fw->state_t0_ns) : bs.scale;
            fw_joint_control(&fw->plan, &sp, fw->joint.q, fw->joint.qd, fw->gain_scale, contact, &jo);
        }
        if (jo.over_limit) faults |= FW_FAULT_TORQUE_LIMIT;
        if (jo.non_finite || !isfinite(bs.scale)) faults |= FW_FAULT_NON_FINITE;
        for (j = 0; j < FW_MAX_JOINTS; ++j) {
            fw->last_tau_id[j] = sp.tau_id[j];
            fw->last_q_des[j] = sp.q[j];
        }
        if (faults == 0u) {
            out->command.mode = FW_MODE_TORQUE;
            for (j = 0; j < FW_MAX_JOINTS; ++j) {
                out->command.torque[j] = jo.tau_cmd[j];
                out->terms.q_des[j] = sp.q[j];
                out->terms.tau_pd[j] = jo.tau_pd[j];
                out->terms.tau_ff[j] = jo.tau_ff[j];
                out->terms.tau_cmd[j] = jo.tau_cmd[j];
            }
            out->terms.box_theta_des = sp.box_theta;
            out->terms.box_thetad_des = sp.box_thetad;
            out->terms.box_tau_servo = bs.tau_servo;
            out->terms.force_scale = bs.scale;
        }
    }
    if (faults != 0u && fw->state != FW_STATE_FAULT) { /* in FAULT, faults do not pile up */
        (void)fw_transition(fw, FW_EVENT_FAULT, faults);
        entry_actions(fw, now);
    }
    out->terms.plan_time = fw->plan_time;
    if (fw->state == FW_STATE_FAULT) fw_safe_command(fw, now, out);
    else if (!fw_state_active(fw->state)) out->command.mode = FW_MODE_LIMP;
}
