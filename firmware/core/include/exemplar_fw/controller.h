/* The controller of Fig 11, as pure functions.
 *
 * Box servo (a PD on the box rotation about the pivot that changes the
 * MAGNITUDE of the feedforward contact forces, so the box feels a torsional
 * spring and damper):
 *   tau_servo = box_kp (theta_des - theta) + box_kd (thetad_des - thetad)
 *   F   = |f_0| + |f_1|                  (planned hand force magnitudes, N)
 *   R   = max(ratio_0, 0) + max(ratio_1, 0)
 *   inv = R / F if F > FW_FORCE_MIN else 0   (= 1 / max(|box_torque|, floor))
 *   u   = clamp(box_torque * inv, -1, 1)     (a smooth sign of the planned torque)
 *   scale = clamp(1 + u * inv * tau_servo, scale_min, scale_max)
 * so each |f_h| changes by u * ratio_h * tau_servo, and where |box_torque| is
 * above the floor the hands' torque about the pivot becomes box_torque + tau_servo.
 *
 * Joint servo + feedforward, per joint j (g = joint gain scale):
 *   tau_j = g kp_j (q_des_j - q_j) + g kd_j (qd_des_j - qd_j) + tau_id_j + scale tau_contact_j
 * The command sent is tau_j clamped to +-effort_j; over_limit reports whether
 * any |tau_j| > effort_j (the supervisor makes that a fault). */
#ifndef EXEMPLAR_FW_CONTROLLER_H
#define EXEMPLAR_FW_CONTROLLER_H

#include "exemplar_fw/box_estimator.h"
#include "exemplar_fw/plan_interp.h"

#define FW_FORCE_MIN 1e-3f /* N: below this total planned force the box servo is off */

typedef struct {
    float tau_servo; /* N m */
    float scale;     /* multiplier on tau_contact */
} fw_box_servo_t;

fw_box_servo_t fw_box_servo(const fw_setpoint_t *sp, float theta, float thetad, float box_kp, float box_kd,
                            float scale_min, float scale_max);

typedef struct {
    float tau_pd[FW_MAX_JOINTS];  /* N m, joint PD */
    float tau_ff[FW_MAX_JOINTS];  /* N m, tau_id + scale * tau_contact */
    float tau[FW_MAX_JOINTS];     /* N m, tau_pd + tau_ff before the limit */
    float tau_cmd[FW_MAX_JOINTS]; /* N m, clamped to +-effort */
    int over_limit;               /* some |tau| > effort */
    int non_finite;               /* some tau is NaN/inf (tau_cmd is then 0) */
} fw_joint_out_t;

void fw_joint_control(const fw_plan_t *plan, const fw_setpoint_t *sp, const float *q, const float *qd,
                      float gain_scale, float contact_scale, fw_joint_out_t *out);

float fw_clampf(float x, float lo, float hi);

#endif
