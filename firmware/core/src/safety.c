/* Safety: the joint-state checks (NaN, position and velocity limits) and the
 * safe-mode command: hold where the fault happened with damping, the holding
 * torques ramped down to zero; damping stays. */
#include <math.h>

#include "fw_internal.h"

uint32_t fw_check_joint_state(const fw_t *fw, const fw_joint_state_t *js)
{
    uint32_t bits = 0u;
    int j;
    for (j = 0; j < (int)fw->plan.joint_count; ++j) {
        const fw_joint_record_t *r = &fw->plan.joint[j];
        const float q = js->q[j], qd = js->qd[j];
        if (!isfinite(q) || !isfinite(qd) || !isfinite(js->tau[j])) {
            bits |= FW_FAULT_NON_FINITE;
            continue;
        }
        if (q < r->lower - fw->cfg.position_margin || q > r->upper + fw->cfg.position_margin)
            bits |= FW_FAULT_POSITION_LIMIT;
        if (fabsf(qd) > fw->cfg.velocity_factor * r->velocity) bits |= FW_FAULT_VELOCITY_LIMIT;
    }
    return bits;
}

void fw_safe_command(const fw_t *fw, int64_t now_ns, fw_outputs_t *out)
{
    const int64_t since = now_ns - fw->state_t0_ns;
    const int fresh = fw->have_joint && fw->joint_age < fw->cfg.joint_stale_cycles;
    float r = 0.0f;
    int j;
    if (fw->cfg.safe_ramp_ns > 0 && since < fw->cfg.safe_ramp_ns)
        r = 1.0f - (float)(since > 0 ? since : 0) / (float)fw->cfg.safe_ramp_ns;
    out->command.mode = FW_MODE_SAFE;
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        float pd = 0.0f, damp = 0.0f, t;
        out->command.torque[j] = 0.0f;
        out->terms.tau_pd[j] = out->terms.tau_ff[j] = out->terms.tau_cmd[j] = 0.0f;
        out->terms.q_des[j] = 0.0f;
        if (!fw->safe_active || fw->plan.bytes == 0 || j >= (int)fw->plan.joint_count) continue;
        {
            const fw_joint_record_t *rec = &fw->plan.joint[j];
            const float q = fw->joint.q[j], qd = fw->joint.qd[j];
            if (fresh && isfinite(q) && isfinite(fw->q_hold[j])) pd = rec->kp * (fw->q_hold[j] - q);
            if (fresh && isfinite(qd)) damp = -rec->kd * qd;
            /* A finite but absurd measurement (q = 1.6e38 rad) overflows a term to inf,
             * and r = 0 (the ramp's end) times inf sent a NaN torque in SAFE mode (found
             * by fuzz/fw_lcm.c): such a term is dropped, as a NaN measurement's is. */
            if (!isfinite(pd)) pd = 0.0f;
            if (!isfinite(damp)) damp = 0.0f;
            t = r * (pd + fw->tau_hold[j]) + damp;
            t = fw_clampf(t, -rec->effort, rec->effort);
            out->command.torque[j] = t;
            out->terms.q_des[j] = fw->q_hold[j];
            out->terms.tau_pd[j] = r * pd + damp;
            out->terms.tau_ff[j] = r * fw->tau_hold[j];
            out->terms.tau_cmd[j] = t;
        }
    }
}
