/* Fig 11: the box servo (force-magnitude scaling through the force/torque
 * ratio) and the joint PD with inverse-dynamics and contact feedforward. The
 * exact formulas are in controller.h and firmware/README.md. */
#include "exemplar_fw/controller.h"

#include <math.h>

float fw_clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

fw_box_servo_t fw_box_servo(const fw_setpoint_t *sp, float theta, float thetad, float box_kp, float box_kd,
                            float scale_min, float scale_max)
{
    fw_box_servo_t r;
    const float *f = sp->hand_force;
    const float F = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) + sqrtf(f[3] * f[3] + f[4] * f[4] + f[5] * f[5]);
    const float R = (sp->ratio[0] > 0.0f ? sp->ratio[0] : 0.0f) + (sp->ratio[1] > 0.0f ? sp->ratio[1] : 0.0f);
    const float inv = F > FW_FORCE_MIN ? R / F : 0.0f;
    const float u = fw_clampf(sp->box_torque * inv, -1.0f, 1.0f);
    r.tau_servo = box_kp * (sp->box_theta - theta) + box_kd * (sp->box_thetad - thetad);
    r.scale = fw_clampf(1.0f + u * inv * r.tau_servo, scale_min, scale_max);
    return r;
}

void fw_joint_control(const fw_plan_t *plan, const fw_setpoint_t *sp, const float *q, const float *qd,
                      float gain_scale, float contact_scale, fw_joint_out_t *out)
{
    int j;
    out->over_limit = 0;
    out->non_finite = 0;
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        float e, t;
        if (j >= (int)plan->joint_count) {
            out->tau_pd[j] = out->tau_ff[j] = out->tau[j] = out->tau_cmd[j] = 0.0f;
            continue;
        }
        e = plan->joint[j].effort;
        out->tau_pd[j] = gain_scale * plan->joint[j].kp * (sp->q[j] - q[j]) +
                         gain_scale * plan->joint[j].kd * (sp->qd[j] - qd[j]);
        out->tau_ff[j] = sp->tau_id[j] + contact_scale * sp->tau_contact[j];
        t = out->tau_pd[j] + out->tau_ff[j];
        out->tau[j] = t;
        if (!isfinite(t)) {
            out->non_finite = 1;
            out->tau_cmd[j] = 0.0f;
            continue;
        }
        if (fabsf(t) > e) out->over_limit = 1;
        out->tau_cmd[j] = fw_clampf(t, -e, e);
    }
}
