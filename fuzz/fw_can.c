/* Fuzz harness: the firmware port's CAN frame decoding (firmware/port/linux/
 * can_rx.c and what it hands frames to: can_steps.c, can_drives.c,
 * can_upload.c, and the DBC-generated unpack code of build-fuzz/can/) with the
 * real app and core behind it. The sockets are replaced by this file's
 * can_bus_send (frames out are only counted) and the transport context g_can
 * is this file's, set up as can_transport_open does.
 *
 * Input: byte 0 picks lockstep or real time; then records
 *   [ctl][node][cmd][len][len data bytes]   a frame on bus ctl % 5 (ctl < 0xF0)
 *   [ctl >= 0xF0]                           the end of a drain: what handle()
 *                                           runs then (a lockstep step when a
 *                                           FEEDBACK set completed or timed
 *                                           out; in real time the joint state
 *                                           and the timer's step)
 * Invariants: rx_errors never go back; the core stays consistent (FAULT iff
 * fault bits); every frame sent has a valid bus and a length within CAN FD's
 * 64 bytes; ASan and UBSan find the rest. */
#include <string.h>

#include "can_ctx.h"
#include "clock.h"
#include "fuzz_fw.h"
#include "fuzz_input.h"

can_ctx_t g_can;
static uint64_t g_sent;

int can_bus_send(can_bus_t *b, unsigned bus, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)b;
    FZ_CHECK(bus < EXEMPLAR_CAN_BUS_COUNT && id <= 0x7FFu && len <= 64u && data != NULL);
    g_sent++;
    return 0;
}

static void open_transport(app_t *app, app_transport_t *tx, int lockstep)
{
    memset(&g_can, 0, sizeof g_can);
    g_can.timerfd = -1;
    g_can.app = app;
    g_can.lockstep = lockstep;
    g_can.period_ns = app->period_ns;
    g_can.step_timeout_ns = 20000000;
    g_can.prev_status = FW_UPLOAD_NONE;
    tx->ctx = NULL;
    tx->command = can_tx_command;
    tx->status = can_tx_status;
    tx->telemetry = can_tx_telemetry;
    tx->ack = can_upload_send_ack;
    tx->fileno = NULL;
    tx->handle = NULL;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static app_t app;
    const fw_robot_t robot = fz_robot();
    fw_config_t cfg;
    app_transport_t tx;
    fz_in_t in;
    int64_t rx = 0, now = 0;
    int lockstep, frames = 0;
    in.p = data;
    in.n = size;
    lockstep = (fz_u8(&in) & 1u) != 0u;
    fw_config_default(&cfg, &robot);
    memset(&tx, 0, sizeof tx);
    app_init(&app, &cfg, &tx, lockstep ? APP_TIMING_LOCKSTEP : APP_TIMING_TIMER, 1000.0);
    app.quiet = 1;
    open_transport(&app, &tx, lockstep);
    app.tx = tx;
    while (fz_left(&in) && frames++ < 4096) {
        const uint8_t ctl = fz_u8(&in);
        fw_snapshot_t s;
        if (ctl >= 0xF0u) {
            if (lockstep) {
                if (g_can.cur_valid && (can_steps_complete() || (ctl & 1u))) can_steps_run_lockstep();
            } else {
                if (can_steps_complete()) can_steps_deliver_realtime();
                now += app.period_ns;
                app_step(&app, now, now / 1000);
            }
        } else {
            can_bus_frame_t f;
            const uint32_t node = fz_u8(&in) & 0x3Fu, cmd = fz_u8(&in) & EXEMPLAR_CAN_CMD_MASK;
            uint8_t len = fz_u8(&in);
            memset(&f, 0, sizeof f);
            f.id = EXEMPLAR_CAN_ID(node, cmd);
            len = len > 64u ? 64u : len; /* can_bus_read's clamp */
            f.len = len;
            (void)fz_bytes(&in, f.data, len);
            can_rx_dispatch(ctl % EXEMPLAR_CAN_BUS_COUNT, &f);
        }
        fw_get_snapshot(&app.fw, &s);
        FZ_CHECK(s.rx_errors >= rx);
        rx = s.rx_errors;
        FZ_CHECK((s.state == FW_STATE_FAULT) == (s.fault_bits != 0u));
        FZ_CHECK(g_can.fault_node >= 0 && g_can.fault_node <= CAN_NJ);
    }
    return 0;
}
