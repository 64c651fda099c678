/* A recorded run of the firmware core, for replaying it on another target
 * (a 32-bit or C11 build, a Cortex-M4F under QEMU) and comparing: a header,
 * the plan table, then one record per control step holding the command sent
 * before the step, the step's inputs, and what the recording (host) build of
 * the core answered: the command's refusal, the state, the command mode and
 * the joint torques. Little-endian, field by field (no struct layout in the
 * file, so 32- and 64-bit builds read the same bytes). No stdio: buffers only. */
#ifndef EXEMPLAR_FW_SCENARIO_H
#define EXEMPLAR_FW_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "exemplar_fw/fw.h"

#define SC_MAGIC 0x43535746u /* "FWSC" */
#define SC_VERSION 1u
#define SC_HEADER_BYTES 44u

typedef struct {
    uint32_t joints;     /* of the robot (and of every joint state) */
    uint32_t identity;   /* robot identity the plan was made for */
    uint32_t plan_bytes; /* the plan table follows the header */
    uint32_t plan_crc;   /* its CRC (its last 4 bytes): an upload announces it first */
    uint32_t steps;      /* records after the plan */
    int64_t period_ns;   /* fw_config_t.period_ns of the recording */
    int64_t approach_ns; /* fw_config_t.approach_ns of the recording */
} sc_header_t;

typedef struct {
    int32_t refusal;     /* of the command before the step (0 when none) */
    int32_t state;       /* fw_state_t after the step */
    int32_t mode;        /* FW_MODE_* of the step's command */
    float torque[FW_MAX_JOINTS];
} sc_result_t;

typedef struct {
    int32_t command;     /* FW_CMD_* sent before the step, 0 none */
    int64_t now_ns;
    int has_joint, has_box;
    fw_joint_state_t joint;
    fw_box_sample_t box;
    sc_result_t want;    /* the recording's answer */
} sc_step_t;

/* Bytes of one step record for `joints` joints. */
size_t sc_step_bytes(uint32_t joints);
void sc_put_header(uint8_t *p, const sc_header_t *h);
/* 0, or -1 if p is not a scenario header this code reads. */
int sc_get_header(const uint8_t *p, sc_header_t *h);
void sc_put_step(uint8_t *p, const sc_step_t *s, uint32_t joints);
void sc_get_step(const uint8_t *p, sc_step_t *s, uint32_t joints);

#endif
