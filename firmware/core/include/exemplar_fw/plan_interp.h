/* The plan at any time: linear interpolation between the table's rows (table
 * rate, e.g. 100 Hz) for the loop's rate (e.g. 1 kHz); times past the end give
 * the last row. */
#ifndef EXEMPLAR_FW_PLAN_INTERP_H
#define EXEMPLAR_FW_PLAN_INTERP_H

#include <stdint.h>

#include "exemplar_fw/plan_table.h"

typedef struct {
    float q[FW_MAX_JOINTS];           /* rad, desired joint angle */
    float qd[FW_MAX_JOINTS];          /* rad/s */
    float tau_id[FW_MAX_JOINTS];      /* N m, inverse-dynamics feedforward */
    float tau_contact[FW_MAX_JOINTS]; /* N m, J^T f of the planned contact forces */
    float box_theta;                  /* rad, desired box rotation about the pivot */
    float box_thetad;                 /* rad/s */
    float hand_force[6];              /* N, world (right xyz, left xyz) */
    float box_torque;                 /* N m, planned hand torque about the pivot */
    float ratio[FW_HANDS];            /* N/(N m), |f_h| / max(|box_torque|, floor) */
    float contact_active[FW_HANDS];   /* 0..1 (interpolated like the rest) */
} fw_setpoint_t;

/* Time of the last row: (N - 1) * period, in ns. */
int64_t fw_plan_duration_ns(const fw_plan_t *plan);

/* Decoded value of slot `slot` in row `row` (< sample_count). */
float fw_plan_value(const fw_plan_t *plan, int slot, uint32_t row);

/* The setpoint at t_ns after the plan's start (t < 0 gives row 0):
 * row i = floor(t / period), a = (t - i*period) / period (float),
 * v = v_i + a * (v_{i+1} - v_i); from row N-1 on: v_{N-1}. */
void fw_plan_sample(const fw_plan_t *plan, int64_t t_ns, fw_setpoint_t *out);

#endif
