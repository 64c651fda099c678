/* Running the core on a recorded scenario (scenario.h): the same code on every
 * target, so a difference in the answers is a difference of the build, not of
 * the driver. No stdio, no heap. */
#ifndef EXEMPLAR_FW_REPLAY_H
#define EXEMPLAR_FW_REPLAY_H

#include "scenario.h"

/* The recording's configuration (fw_config_default with its period and approach). */
void rp_config(fw_config_t *cfg, const sc_header_t *h);
/* Uploads the plan in FW_UPLOAD_CHUNK_MAX chunks and sends CMD_LOAD: 0, or
 * the refusal (a plan reason, or the LOAD command's). */
int rp_load(fw_t *fw, const uint8_t *plan, uint32_t len);
/* The record's command (if any) before its step; its refusal into r. */
void rp_command(fw_t *fw, const sc_step_t *s, sc_result_t *r);
/* The record's inputs as fw_step takes them (pointing into s). */
void rp_inputs(const sc_step_t *s, fw_inputs_t *in);
/* The step's answer into r (state after the step, mode, torques). */
void rp_result(const fw_t *fw, const fw_outputs_t *out, uint32_t joints, sc_result_t *r);
/* rp_command, fw_step, rp_result. */
void rp_step(fw_t *fw, const sc_step_t *s, uint32_t joints, sc_result_t *r);

typedef struct {
    uint32_t steps, mismatches; /* records replayed; of them, refusal, state or mode differed */
    float max_abs_diff;         /* N m, largest |torque - recorded torque| (NaN counts as infinite) */
    uint32_t worst_step;
    int worst_joint;
} rp_compare_t;

void rp_compare_init(rp_compare_t *c);
void rp_compare_add(rp_compare_t *c, const sc_step_t *s, const sc_result_t *got, uint32_t joints);

#endif
