/* The firmware core: one plain struct (fw_t) and pure step functions over it.
 *
 *   fw_init(&fw, &config, buf_a, buf_b, capacity)   two plan buffers, injected
 *   fw_upload(&fw, &chunk) -> ack                    plan upload (upload.h)
 *   fw_command(&fw, &cmd) -> refusal code            supervisor commands
 *   fw_step(&fw, &inputs, &outputs)                  one control cycle
 *   fw_report_drive_fault(&fw, joint)                the port: a drive reports an error
 *   fw_report_rx_error(&fw)                          the port: a malformed message
 *   fw_get_snapshot(&fw, &snap)                      state and counters, read by the port
 *
 * No heap, no stdio, no OS: time comes in as inputs.now_ns (any monotonic
 * clock, ns), sensors as the inputs of the cycle, and the command to send (and
 * the controller's terms, for telemetry) come out. Everything the loop does is
 * in firmware/README.md: states, fault bits, reason codes, the control law. */
#ifndef EXEMPLAR_FW_FW_H
#define EXEMPLAR_FW_FW_H

#include <stdint.h>

#include "exemplar_fw/box_estimator.h"
#include "exemplar_fw/controller.h"
#include "exemplar_fw/fw_codes.h"
#include "exemplar_fw/plan_interp.h"
#include "exemplar_fw/plan_table.h"
#include "exemplar_fw/upload.h"

typedef struct {
    fw_robot_t robot;
    int64_t period_ns;        /* nominal control period (1 ms at 1 kHz) */
    int joint_stale_cycles;   /* fault when this many cycles pass without a new joint state (3) */
    int64_t box_stale_ns;     /* fault when the box sample is older than this (100 ms) */
    int64_t approach_ns;      /* ARMED: time to move from where the robot is to q(0) (1 s) */
    int64_t contact_ramp_ns;  /* ARMED, after approach_ns: row 0's contact feedforward rises over this (smoothstep,
                                 0.3 s), the guarded close; START is refused until it has */
    int64_t safe_ramp_ns;     /* FAULT: hold torques ramp to 0 over this (1 s) */
    float position_margin;    /* rad: a joint is outside its limits beyond [lower - m, upper + m] (0.02) */
    float velocity_factor;    /* |qd| > factor * velocity limit is a fault (1.5) */
    float box_alpha, box_beta; /* box tracker gains (0.4, 0.1: box_estimator.h) */
    float scale_min;          /* force scale bounds (0, 2) */
    float scale_max;
    float gain_scale_max;     /* CMD_SET_GAINS joint_gain_scale accepted up to this (4) */
    float box_gain_max;       /* CMD_SET_GAINS box gains accepted up to this (1e4) */
} fw_config_t;

void fw_config_default(fw_config_t *c, const fw_robot_t *robot);

/* ARMED's contact feedforward factor since_arm_ns after ARM: 0 during the move to q(0), then a
 * smoothstep to 1 over contact_ramp_ns (the guarded close). */
float fw_armed_contact(const fw_config_t *cfg, int64_t since_arm_ns);

typedef struct {
    int64_t step;                /* the sender's step counter (answered in lockstep) */
    int num_joints;
    float q[FW_MAX_JOINTS];      /* rad */
    float qd[FW_MAX_JOINTS];     /* rad/s */
    float tau[FW_MAX_JOINTS];    /* N m, measured */
} fw_joint_state_t;

typedef struct {
    int32_t sequence;
    int command;                 /* FW_CMD_* */
    float box_kp, box_kd;        /* SET_GAINS: < 0 keeps the plan's */
    float joint_gain_scale;      /* SET_GAINS: < 0 means 1 */
} fw_command_t;

typedef struct {
    int64_t now_ns;
    const fw_joint_state_t *joint; /* a new joint state this cycle, or NULL */
    const fw_box_sample_t *box;    /* a new box sample this cycle, or NULL */
} fw_inputs_t;

typedef struct {
    int64_t step;                 /* step of the latest joint state (-1: none yet) */
    int mode;                     /* FW_MODE_* */
    int num_joints;
    float torque[FW_MAX_JOINTS];  /* N m */
} fw_joint_command_t;

typedef struct {
    float plan_time;              /* s */
    float box_theta_des, box_theta, box_thetad_des, box_thetad;
    float box_tau_servo;          /* N m */
    float force_scale;
    float q_des[FW_MAX_JOINTS];
    float q[FW_MAX_JOINTS];
    float tau_pd[FW_MAX_JOINTS];
    float tau_ff[FW_MAX_JOINTS];
    float tau_cmd[FW_MAX_JOINTS];
} fw_terms_t;

typedef struct {
    fw_joint_command_t command;
    fw_terms_t terms;
} fw_outputs_t;

typedef struct {
    fw_config_t cfg;
    fw_state_t state;
    uint32_t fault_bits;
    int64_t fault_cycle;          /* cycle of the first fault since reset, -1 none */
    int fault_joint;              /* joint of the first drive fault since reset, -1 none */
    int last_refusal;             /* of the latest command (0 accepted) or refused upload */
    int32_t last_command_sequence;
    int64_t cycles, stale_joint_states, stale_box_states, rx_errors;

    /* plans: the active one and the upload, in two swapped buffers */
    fw_plan_t plan;               /* plan.bytes == NULL: none */
    uint8_t *plan_buf;
    fw_upload_t upload;

    /* gains: overrides of the plan's (CMD_SET_GAINS) */
    float box_kp_override, box_kd_override; /* < 0: the plan's */
    float gain_scale;

    /* sensors */
    fw_joint_state_t joint;       /* latest */
    int have_joint;
    int joint_age;                /* cycles since the latest joint state arrived */
    fw_box_estimate_t box;
    int64_t now_ns;               /* time of the latest step */

    /* state timing */
    int entry_pending;            /* entry actions run at the next step */
    int64_t state_t0_ns;          /* when the current state was entered */
    float q_start[FW_MAX_JOINTS]; /* ARMED: where the approach began */
    float plan_time;              /* s */

    /* safe mode */
    int safe_active;              /* the fault came from a state that applied torque */
    float q_hold[FW_MAX_JOINTS];
    float tau_hold[FW_MAX_JOINTS];
    float last_tau_id[FW_MAX_JOINTS]; /* inverse dynamics of the latest torque cycle */
    float last_q_des[FW_MAX_JOINTS];
} fw_t;

/* buf_a, buf_b: two plan buffers of `capacity` bytes each (the active plan and
 * the upload take turns). */
void fw_init(fw_t *fw, const fw_config_t *cfg, uint8_t *buf_a, uint8_t *buf_b, uint32_t capacity);
fw_ack_t fw_upload(fw_t *fw, const fw_chunk_t *chunk);
int fw_command(fw_t *fw, const fw_command_t *cmd);
void fw_step(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out);

/* Faults and errors the port sees (the core owns every state change and counter):
 * a drive (of joint index `joint`) reports an error: latch FW_FAULT_DRIVE and
 * enter FAULT, unless already in FAULT (faults do not pile up there); the
 * command bookkeeping (last_command_sequence, last_refusal) is left alone. */
void fw_report_drive_fault(fw_t *fw, int joint);
/* A malformed message or frame of this node: counted in rx_errors. */
void fw_report_rx_error(fw_t *fw);

/* What the port reads of the core: a copy, so it cannot write the counters. */
typedef struct {
    fw_state_t state;
    uint32_t fault_bits;
    int64_t fault_cycle;           /* -1 none */
    int fault_joint;               /* first drive fault since reset, -1 none */
    int last_refusal;
    int32_t last_command_sequence;
    int64_t cycles, stale_joint_states, stale_box_states, rx_errors;
    float plan_time;               /* s */
    int64_t now_ns;                /* time of the latest step */
    int64_t joint_state_step;      /* step of the latest joint state, -1 none */
    int driving;                   /* torque goes out: ARMED, RUNNING, DONE, or FAULT from one of them */
    int have_plan;
    uint32_t plan_crc, plan_samples, plan_period_us; /* 0 without a plan */
    int32_t upload_id, upload_next_offset;
    int upload_status;             /* FW_UPLOAD_* */
} fw_snapshot_t;

void fw_get_snapshot(const fw_t *fw, fw_snapshot_t *s);

/* Gains in effect. */
float fw_box_kp(const fw_t *fw);
float fw_box_kd(const fw_t *fw);

#endif
