/* CAN transport, frames in: checks each frame's length, decodes it with the
 * generated DBC code and hands it on (feedback to step assembly, heartbeats to
 * the drive watch, BOX_STATE, FW_COMMAND, upload frames). Bad lengths and
 * unknown commands of a filtered node are the core's rx_errors; frames the bus
 * legitimately carries but this node ignores (VISION_HEARTBEAT, other
 * firmwares' frames, REQUESTs) are only counted here (`ignored`). */
#include <string.h>

#include "can_ctx.h"

static void bad_frame(void)
{
    fw_report_rx_error(&g_can.app->fw);
}

static void on_feedback(int j, const can_bus_frame_t *f)
{
    exemplar_can_feedback_t m;
    if (f->len != EXEMPLAR_CAN_FEEDBACK_LENGTH || exemplar_can_feedback_unpack(&m, f->data, f->len) != 0) {
        bad_frame();
        return;
    }
    if (!can_steps_on_feedback(j, m.seq, (float)exemplar_can_feedback_position_decode(m.position),
                               (float)exemplar_can_feedback_velocity_decode(m.velocity),
                               (float)exemplar_can_feedback_torque_decode(m.torque)))
        return; /* a repeat of the step just run, or late */
    if (m.limp) g_can.limp_frames++;
    can_drives_report(j, m.error != 0, "an error in its FEEDBACK");
}

static void on_heartbeat(int j, const can_bus_frame_t *f)
{
    exemplar_can_heartbeat_t m;
    if (f->len != EXEMPLAR_CAN_HEARTBEAT_LENGTH || exemplar_can_heartbeat_unpack(&m, f->data, f->len) != 0) {
        bad_frame();
        return;
    }
    can_drives_on_heartbeat(j, m.error_bits, m.state == EXEMPLAR_CAN_WAIST_YAW_HEARTBEAT_STATE_ERROR_CHOICE);
}

static void on_box(const can_bus_frame_t *f)
{
    struct exemplar_can_box_state_t m;
    int valid;
    float theta;
    if (f->len != EXEMPLAR_CAN_BOX_STATE_LENGTH || exemplar_can_box_state_unpack(&m, f->data, f->len) != 0) {
        bad_frame();
        return;
    }
    valid = m.valid != 0;
    theta = (float)exemplar_can_box_state_theta_decode(m.theta);
    if (g_can.lockstep) { /* its capture time needs the step it belongs to */
        if (g_can.have_box_seq && m.seq == g_can.box_seq) {
            /* The frame counter of the sample just taken: the same sample sent again (a
             * vision node repeating itself while the step went unanswered). Taken, it
             * would land in a later step than the first copy, as late as the wall clock
             * made it: the run would not reproduce. */
            g_can.box_repeats++;
            return;
        }
        g_can.have_box_seq = 1;
        g_can.box_seq = m.seq;
        g_can.box_pending = 1;
        g_can.box_valid = valid;
        g_can.box_theta = theta;
        g_can.box_age_us = (int64_t)m.capture_age;
    } else { /* arrival on our clock minus the age the vision node reports */
        app_on_box_state(g_can.app, valid, theta, (int64_t)m.capture_age, 0);
    }
}

static void on_command(const can_bus_frame_t *f)
{
    struct exemplar_can_fw_command_t m;
    fw_command_t c;
    fw_snapshot_t s;
    if (f->len != EXEMPLAR_CAN_FW_COMMAND_LENGTH || exemplar_can_fw_command_unpack(&m, f->data, f->len) != 0) {
        bad_frame();
        return;
    }
    c.sequence = m.sequence;
    c.command = m.command;
    c.box_kp = (float)exemplar_can_fw_command_box_kp_decode(m.box_kp);
    c.box_kd = (float)exemplar_can_fw_command_box_kd_decode(m.box_kd);
    c.joint_gain_scale = (float)exemplar_can_fw_command_joint_gain_scale_decode(m.joint_gain_scale);
    app_on_command(g_can.app, &c);
    fw_get_snapshot(&g_can.app->fw, &s);
    if (c.command == FW_CMD_RESET && s.last_refusal == 0) can_drives_after_reset();
}

void can_rx_dispatch(unsigned bus, const can_bus_frame_t *f)
{
    const uint32_t node = EXEMPLAR_CAN_NODE_OF(f->id), cmd = EXEMPLAR_CAN_CMD_OF(f->id);
    const int j = exemplar_can_joint_of_node(node);
    if (j >= 0 && exemplar_can_joints[j].bus == bus) {
        if (cmd == EXEMPLAR_CAN_CMD_FEEDBACK) on_feedback(j, f);
        else if (cmd == EXEMPLAR_CAN_CMD_HEARTBEAT) on_heartbeat(j, f);
        else if (cmd == EXEMPLAR_CAN_CMD_REQUEST) g_can.ignored++; /* another master's request */
        else bad_frame();
    } else if (bus == EXEMPLAR_CAN_BUS_TORSO && node == EXEMPLAR_CAN_NODE_VISION) {
        if (cmd == EXEMPLAR_CAN_CMD_BOX_STATE) on_box(f);
        else if (cmd == EXEMPLAR_CAN_CMD_HEARTBEAT) g_can.ignored++;
        else bad_frame();
    } else if (bus == EXEMPLAR_CAN_BUS_TORSO && node == EXEMPLAR_CAN_NODE_FW) {
        if (cmd == EXEMPLAR_CAN_CMD_FW_COMMAND) on_command(f);
        else if (cmd == EXEMPLAR_CAN_CMD_UPLOAD_BEGIN) can_upload_on_begin(f);
        else if (cmd == EXEMPLAR_CAN_CMD_UPLOAD_DATA) can_upload_on_data(f);
        else if (cmd == EXEMPLAR_CAN_CMD_HEARTBEAT || cmd == EXEMPLAR_CAN_CMD_FW_STATUS ||
                 cmd == EXEMPLAR_CAN_CMD_UPLOAD_ACK) g_can.ignored++; /* another firmware's */
        else bad_frame();
    } else {
        bad_frame(); /* passed the filters, but not for this bus */
    }
}
