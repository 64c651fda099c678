/* Running the core on a recorded scenario (scenario.h): the same code on every
 * target, so a difference in the answers is a difference of the build, not of
 * the driver. No stdio, no heap. */
#ifndef EXEMPLAR_FW_REPLAY_H
#define EXEMPLAR_FW_REPLAY_H

#include "scenario.h"

/* The recording's configuration (fw_config_default with its period and approach). */
void rp_config(fw_config_t *cfg, const sc_header_t *h);
/* Where the plan's bytes come from: read(ctx, buf, n) fills buf with the next
 * n bytes of the plan, 0 on success (a file on the host, semihosting on a target). */
typedef int (*rp_read_fn)(void *ctx, uint8_t *buf, uint32_t n);
/* Uploads a plan of len bytes and CRC plan_crc (its last 4 bytes) in
 * FW_UPLOAD_CHUNK_MAX chunks as they are read, then sends CMD_LOAD: 0, or the
 * refusal (a plan reason, or the LOAD command's). */
int rp_load(fw_t *fw, uint32_t len, uint32_t plan_crc, rp_read_fn read, void *ctx);
/* An rp_read_fn over memory: ctx is a (const uint8_t **), advanced as it reads. */
int rp_read_memory(void *ctx, uint8_t *buf, uint32_t n);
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
