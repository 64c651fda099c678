/* CAN transport, drive watch: a drive that reports an error (in its FEEDBACK
 * or HEARTBEAT) is reported to the core (fw_report_drive_fault: FAULT with
 * FW_FAULT_DRIVE) and named in FW_STATUS's fault_node; a RESET the core
 * accepted asks the drives in error to clear theirs (REQUEST CLEAR_ERRORS)
 * and forgives the heartbeats already in flight. */
#include <stdio.h>
#include <string.h>

#include "can_ctx.h"

#define CLEAR_GRACE_HEARTBEATS 2 /* the one in flight when the drive got the request, and one more */

static void fault_drive(int j, const char *why)
{
    app_t *a = g_can.app;
    fw_snapshot_t s;
    if (g_can.fault_node == 0) g_can.fault_node = j + 1;
    fw_get_snapshot(&a->fw, &s);
    if (s.state == FW_STATE_FAULT) return;
    fw_report_drive_fault(&a->fw, j);
    if (!a->quiet)
        fprintf(stderr, "exemplar-fw: can: drive %s (node %d) reports %s: fault\n", exemplar_can_joints[j].name, j + 1,
                why);
    app_publish_status(a);
}

void can_drives_report(int j, int error, const char *why)
{
    if (!error || g_can.clear_grace[j] > 0) return;
    if (!g_can.drive_error[j]) {
        g_can.drive_error[j] = 1;
        fault_drive(j, why);
    }
}

void can_drives_on_heartbeat(int j, uint32_t error_bits, int error_state)
{
    if (g_can.clear_grace[j] > 0) { /* errors sent before the drive cleared them are forgiven */
        const int clean = error_bits == 0u && !error_state;
        g_can.clear_grace[j] = clean ? 0 : g_can.clear_grace[j] - 1;
        return;
    }
    if (error_bits != 0u || error_state) {
        char why[64];
        snprintf(why, sizeof why, "error_bits 0x%x in its HEARTBEAT", (unsigned)error_bits);
        can_drives_report(j, 1, why);
    }
}

static void send_request(int j, uint8_t request)
{
    exemplar_can_request_t m;
    uint8_t d[EXEMPLAR_CAN_REQUEST_LENGTH];
    m.request = request;
    if (exemplar_can_request_pack(d, &m, sizeof d) > 0)
        (void)can_bus_send(&g_can.bus, exemplar_can_joints[j].bus,
                           EXEMPLAR_CAN_ID(exemplar_can_joints[j].node_id, EXEMPLAR_CAN_CMD_REQUEST), d, sizeof d);
}

/* A reset clears the drives' latched errors too; one still in error after two
 * more heartbeats (the first may have left before the drive saw the request)
 * faults again. */
void can_drives_after_reset(void)
{
    int j;
    for (j = 0; j < CAN_NJ; ++j) {
        if (g_can.drive_error[j]) {
            send_request(j, EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_CLEAR_ERRORS_CHOICE);
            g_can.clear_grace[j] = CLEAR_GRACE_HEARTBEATS;
        }
        g_can.drive_error[j] = 0;
    }
    g_can.fault_node = 0;
}
