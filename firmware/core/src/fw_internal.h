/* Shared between the core's supervisor, safety and step files (not public). */
#ifndef EXEMPLAR_FW_INTERNAL_H
#define EXEMPLAR_FW_INTERNAL_H

#include "exemplar_fw/fw.h"

/* States that drive torque (and watch the joint state). */
int fw_state_active(fw_state_t s);
/* States whose control law uses the box servo (and watch the box state). */
int fw_state_box(fw_state_t s);

/* The supervisor's events (supervisor.c holds their table). */
typedef enum {
    FW_EVENT_LOAD = 0,     /* CMD_LOAD accepted: -> LOADED */
    FW_EVENT_ARM = 1,      /* CMD_ARM accepted: -> ARMED */
    FW_EVENT_START = 2,    /* CMD_START accepted: -> RUNNING */
    FW_EVENT_PLAN_END = 3, /* the step reached the plan's last row: RUNNING -> DONE */
    FW_EVENT_RESET = 4,    /* CMD_RESET accepted: -> IDLE, faults cleared */
    FW_EVENT_FAULT = 5,    /* fault bits (a check, CMD_ABORT, a port's report): -> FAULT */
    FW_EVENT_COUNT = 6
} fw_event_t;

/* The initial state (fw_init). */
void fw_supervisor_init(fw_t *fw);
/* 1 if the current state allows the event. */
int fw_event_allowed(const fw_t *fw, fw_event_t ev);
/* THE state change: applies the event's rule with the target state's entry
 * actions; fault_bits are latched by FW_EVENT_FAULT. FW_REFUSE_NONE, or
 * FW_REFUSE_WRONG_STATE (nothing changed). */
int fw_transition(fw_t *fw, fw_event_t ev, uint32_t fault_bits);

/* Fault bits of a joint state: non-finite values, position or velocity limits. */
uint32_t fw_check_joint_state(const fw_t *fw, const fw_joint_state_t *js);
/* The safe-mode command at time now (README: "Safe mode"). */
void fw_safe_command(const fw_t *fw, int64_t now_ns, fw_outputs_t *out);

#endif
