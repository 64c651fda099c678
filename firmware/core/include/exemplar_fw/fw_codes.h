/* The numbers the firmware shares with the outside world: supervisor states,
 * fault bits, plan reason codes (docs/plan-format.md), command refusal codes and
 * command ids. They appear on LCM (fw_status_t, plan_ack_t), so they never change
 * meaning; firmware/README.md lists them. */
#ifndef EXEMPLAR_FW_CODES_H
#define EXEMPLAR_FW_CODES_H

/* Supervisor states (= fw_status_t.STATE_*). */
typedef enum {
    FW_STATE_IDLE = 0,    /* no plan: limp */
    FW_STATE_LOADED = 1,  /* a valid plan is held: limp */
    FW_STATE_ARMED = 2,   /* PD approach to q(0), then hold q(0) */
    FW_STATE_RUNNING = 3, /* the plan plays (Fig 11) */
    FW_STATE_DONE = 4,    /* the last sample is held */
    FW_STATE_FAULT = 5    /* safe mode: hold with damping, torques ramped down */
} fw_state_t;

/* Fault bits (fw_status_t.fault_bits), latched until CMD_RESET. */
#define FW_FAULT_JOINT_STALE    (1u << 0) /* no new joint state for 3 cycles */
#define FW_FAULT_BOX_STALE      (1u << 1) /* box state older than 100 ms (or none valid) */
#define FW_FAULT_TORQUE_LIMIT   (1u << 2) /* a command would exceed a joint's effort limit */
#define FW_FAULT_POSITION_LIMIT (1u << 3) /* a measured joint outside [lower, upper] (+ margin) */
#define FW_FAULT_VELOCITY_LIMIT (1u << 4) /* a measured |qd| above the velocity limit (+ margin) */
#define FW_FAULT_NON_FINITE     (1u << 5) /* NaN/inf in a sensor input or a computed torque */
#define FW_FAULT_ABORTED        (1u << 6) /* CMD_ABORT */
#define FW_FAULT_DRIVE          (1u << 7) /* a drive reported an error (fw_report_drive_fault) */

/* Plan table reason codes: exactly those of docs/plan-format.md. */
typedef enum {
    FW_PLAN_OK = 0,
    FW_PLAN_BAD_MAGIC = 1,
    FW_PLAN_UNSUPPORTED_VERSION = 2,
    FW_PLAN_SIZE_MISMATCH = 3,
    FW_PLAN_CRC_MISMATCH = 4,
    FW_PLAN_ROBOT_MISMATCH = 5,
    FW_PLAN_BAD_JOINT_COUNT = 6,
    FW_PLAN_BAD_CHANNEL_LAYOUT = 7,
    FW_PLAN_NON_FINITE = 8,
    FW_PLAN_VALUE_OUTSIDE_LIMITS = 9,
    FW_PLAN_BAD_FIELD = 10
} fw_plan_reason_t;

/* Command refusal codes (fw_status_t.last_refusal); 1..10 are plan reasons
 * (a refused CMD_LOAD or upload), 100 and up are the supervisor's own. */
#define FW_REFUSE_NONE              0
#define FW_REFUSE_UNKNOWN_COMMAND   101 /* command id not known */
#define FW_REFUSE_WRONG_STATE       102 /* not allowed in the current state */
#define FW_REFUSE_NO_UPLOAD         103 /* CMD_LOAD without a complete upload */
#define FW_REFUSE_UPLOAD_INCOMPLETE 104 /* CMD_LOAD while an upload is partial */
#define FW_REFUSE_NO_JOINT_STATE    105 /* CMD_ARM without a fresh, valid joint state */
#define FW_REFUSE_OUTSIDE_LIMITS    106 /* CMD_ARM with a joint outside its limits */
#define FW_REFUSE_APPROACH          107 /* CMD_START before the approach to q(0) ended */
#define FW_REFUSE_NO_BOX_STATE      108 /* CMD_START without a fresh, valid box state */
#define FW_REFUSE_BAD_GAINS         109 /* CMD_SET_GAINS with NaN/inf or too large values */

/* Command ids (= fw_command_t.CMD_*). */
#define FW_CMD_LOAD      1
#define FW_CMD_ARM       2
#define FW_CMD_START     3
#define FW_CMD_ABORT     4
#define FW_CMD_RESET     5
#define FW_CMD_SET_GAINS 6

/* Joint command modes (= joint_command_t.MODE_*). */
#define FW_MODE_LIMP   0
#define FW_MODE_TORQUE 1
#define FW_MODE_SAFE   2

/* Upload acknowledgement status (= plan_ack_t.STATUS_*). */
#define FW_UPLOAD_OK       0
#define FW_UPLOAD_RESEND   1
#define FW_UPLOAD_COMPLETE 2
#define FW_UPLOAD_REFUSED  3
#define FW_UPLOAD_NONE     (-1) /* no upload yet (status only) */

#endif
