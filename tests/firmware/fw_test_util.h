/* Helpers of the firmware unit tests: a small standard-layout plan with
 * hand-chosen values, the real demonstration plan, uploading, stepping. */
#ifndef EXEMPLAR_FW_TEST_UTIL_H
#define EXEMPLAR_FW_TEST_UTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "exemplar_fw/fw.h"
#include "exemplar_fw/plan_crc.h"
#include "plan_builder.h"

#define TU_ID 0x5A17C0DEu /* identity of the synthetic robot */
#define TU_J 3            /* its joints */
#define TU_MS 1000000     /* ns */

extern uint8_t tu_plan[FW_PLAN_BUFFER_BYTES]; /* the latest plan built or read */
extern uint32_t tu_plan_len;

/* The synthetic plan: TU_J joints, N samples at 100 Hz, values[k][c] = fill(k, c).
 * Default fill (tu_fill_default): q_j = 0.5 + 0.25 j + 0.01 k, qd_j = 1.0,
 * tau_id_j = 2 + j, tau_contact_j = 4, box_theta = 0.1 + 0.001 k, box_thetad = 0.1,
 * hand_force = (3, 4, 0 | 0, 0, 0), box_torque 10, ratio (0.5, 0), contact (1, 0).
 * All are multiples of 2^-10 except where noted in the tests (exact decoding). */
typedef float (*tu_fill_fn)(uint32_t k, int c);
float tu_fill_default(uint32_t k, int c);
uint32_t tu_build(pb_spec_t *spec, uint32_t samples, tu_fill_fn fill);

/* Reads the real plan (build/tests/firmware/demo-plan.bin) into tu_plan. */
uint32_t tu_read_real_plan(void);
uint32_t tu_real_identity(void); /* CRC-32 of data/robot/humanoid.urdf */

/* A firmware with the synthetic robot (or the real one) and test-friendly config:
 * approach 10 ms, safe ramp 100 ms. */
void tu_config(fw_config_t *cfg, uint32_t identity, int joints);
void tu_init(fw_t *fw, const fw_config_t *cfg);

/* Uploads plan bytes in chunks of `chunk` bytes; returns the last ack. */
fw_ack_t tu_upload(fw_t *fw, const uint8_t *plan, uint32_t len, int32_t id, int chunk);
int tu_cmd(fw_t *fw, int command);

/* A joint state at the plan's row-0 pose with velocity 0 (step = k). */
void tu_joint_at_plan(const fw_t *fw, fw_joint_state_t *js, int64_t k);
/* One step at now with the optional inputs. */
void tu_step(fw_t *fw, int64_t now, const fw_joint_state_t *js, const fw_box_sample_t *box, fw_outputs_t *out);

/* Brings a fresh firmware with the synthetic plan to RUNNING at time *now
 * (joint state at q(0), box sample at box_theta(0)); leaves *now at the first
 * RUNNING step. */
void tu_to_running(fw_t *fw, int64_t *now, fw_joint_state_t *js, fw_box_sample_t *box);

#endif
