/* Linear interpolation of the plan table; decoding is value = offset + scale*raw
 * in float32 (docs/plan-format.md allows it: about one ulp from the double). */
#include "exemplar_fw/plan_interp.h"

int64_t fw_plan_duration_ns(const fw_plan_t *plan)
{
    return (int64_t)(plan->sample_count - 1u) * (int64_t)plan->period_us * 1000;
}

float fw_plan_value(const fw_plan_t *plan, int slot, uint32_t row)
{
    const fw_slot_t *s = &plan->slot[slot];
    const uint8_t *p = plan->bytes + plan->header_size + plan->row_bytes * row + 2u * s->column;
    return s->offset + s->scale * (float)fw_rd_i16(p);
}

/* a is in [0, 1): at a row exactly (a = 0) the row's value, without reading
 * the next row (there is none after the last). */
static float lerp(const fw_plan_t *plan, int slot, uint32_t row, float a)
{
    const float v0 = fw_plan_value(plan, slot, row);
    if (!(a > 0.0f)) return v0;
    return v0 + a * (fw_plan_value(plan, slot, row + 1u) - v0);
}

void fw_plan_sample(const fw_plan_t *plan, int64_t t_ns, fw_setpoint_t *out)
{
    const int64_t period_ns = (int64_t)plan->period_us * 1000;
    uint32_t row = 0;
    float a = 0.0f;
    int j, i;
    if (t_ns > 0) {
        const int64_t r = t_ns / period_ns;
        if (r >= (int64_t)plan->sample_count - 1) {
            row = plan->sample_count - 1u;
        } else {
            row = (uint32_t)r;
            a = (float)(t_ns - r * period_ns) / (float)period_ns;
        }
    }
    for (j = 0; j < (int)plan->joint_count; ++j) {
        out->q[j] = lerp(plan, FW_SLOT_Q(j), row, a);
        out->qd[j] = lerp(plan, FW_SLOT_QD(j), row, a);
        out->tau_id[j] = lerp(plan, FW_SLOT_TAU_ID(j), row, a);
        out->tau_contact[j] = lerp(plan, FW_SLOT_TAU_CONTACT(j), row, a);
    }
    for (; j < FW_MAX_JOINTS; ++j) out->q[j] = out->qd[j] = out->tau_id[j] = out->tau_contact[j] = 0.0f;
    out->box_theta = lerp(plan, FW_SLOT_BOX_THETA, row, a);
    out->box_thetad = lerp(plan, FW_SLOT_BOX_THETAD, row, a);
    for (i = 0; i < 6; ++i) out->hand_force[i] = lerp(plan, FW_SLOT_HAND_FORCE(i), row, a);
    out->box_torque = lerp(plan, FW_SLOT_BOX_TORQUE, row, a);
    for (i = 0; i < FW_HANDS; ++i) {
        out->ratio[i] = lerp(plan, FW_SLOT_RATIO(i), row, a);
        out->contact_active[i] = lerp(plan, FW_SLOT_CONTACT(i), row, a);
    }
}
