/* Shared between the core's supervisor, safety and step files (not public). */
#ifndef EXEMPLAR_FW_INTERNAL_H
#define EXEMPLAR_FW_INTERNAL_H

#include "exemplar_fw/fw.h"

/* States that drive torque (and watch the joint state). */
int fw_state_active(fw_state_t s);
/* States whose control law uses the box servo (and watch the box state). */
int fw_state_box(fw_state_t s);

/* Enter a state; its entry actions (time zero, approach start) run at the next step. */
void fw_enter(fw_t *fw, fw_state_t s);
/* Latch fault bits and, unless already there, enter FAULT (safe mode). */
void fw_enter_fault(fw_t *fw, uint32_t bits);

/* Fault bits of a joint state: non-finite values, position or velocity limits. */
uint32_t fw_check_joint_state(const fw_t *fw, const fw_joint_state_t *js);
/* The safe-mode command at time now (README: "Safe mode"). */
void fw_safe_command(const fw_t *fw, int64_t now_ns, fw_outputs_t *out);

#endif
