/* The port's read-only view of the core: fw_get_snapshot() copies the state,
 * the fault latch and the counters out, so no port code touches fw_t's fields. */
#include "fw_internal.h"

void fw_get_snapshot(const fw_t *fw, fw_snapshot_t *s)
{
    const int have_plan = fw->plan.bytes != 0;
    s->state = fw->state;
    s->fault_bits = fw->fault_bits;
    s->fault_cycle = fw->fault_cycle;
    s->fault_joint = fw->fault_joint;
    s->last_refusal = fw->last_refusal;
    s->last_command_sequence = fw->last_command_sequence;
    s->cycles = fw->cycles;
    s->stale_joint_states = fw->stale_joint_states;
    s->stale_box_states = fw->stale_box_states;
    s->rx_errors = fw->rx_errors;
    s->plan_time = fw->plan_time;
    s->now_ns = fw->now_ns;
    s->joint_state_step = fw->have_joint ? fw->joint.step : -1;
    s->driving = fw_state_active(fw->state) || (fw->state == FW_STATE_FAULT && fw->safe_active);
    s->have_plan = have_plan;
    s->plan_crc = have_plan ? fw->plan.crc : 0u;
    s->plan_samples = have_plan ? fw->plan.sample_count : 0u;
    s->plan_period_us = have_plan ? fw->plan.period_us : 0u;
    s->upload_id = fw->upload.upload_id;
    s->upload_next_offset = (int32_t)fw->upload.next;
    s->upload_status = fw->upload.status;
}
