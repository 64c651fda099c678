/* CAN FD <-> core structs (--transport can): the firmware side of can/README.md.
 * This file is the transport itself: open (sockets, the lockstep wake-up
 * timer, the app_transport_t), each wake-up's bounded drain of every socket
 * and the step it completes, the report, close. The jobs are in can_rx.c
 * (frames in), can_steps.c (feedback sets -> steps), can_drives.c (drive
 * errors -> the core's drive fault), can_upload.c (upload over CAN),
 * can_tx.c (frames out) and can_stats.c (handling times).
 *
 * In:  every drive's FEEDBACK (assembled into one fw_joint_state_t per cycle),
 *      drive HEARTBEATs (an error faults the loop, naming the drive), VISION
 *      BOX_STATE, FW_COMMAND, UPLOAD_BEGIN/UPLOAD_DATA (-> fw_upload chunks).
 * Out: SERVO_<BUS> on every bus every cycle, FW_HEARTBEAT every DBC cycle time
 *      (10 cycles) on every bus, FW_STATUS on torso (10 Hz and on change), UPLOAD_ACK. */
#define _GNU_SOURCE
#include "can_transport.h"

#include <stdio.h>
#include <string.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "can_ctx.h"
#include "clock.h"

#define RX_FRAMES_PER_BUS 256   /* per drain pass: a flood cannot hold the loop */
#define RX_FRAMES_PER_CYCLE 1024 /* timer: ~50x a cycle's frames; a babbling node waits in the socket */
/* Lockstep between steps: FW_HEARTBEAT again only after this much wall time
 * without one (while steps run it goes once per the DBC's cycle time counted
 * in cycles, can_tx.c). The port's choice, not the protocol's: at the DBC's
 * 10 ms of wall time it fired nearly every step in the VM (a step there takes
 * ~10 ms of wall time): 22 % of all frames of a closed-loop run (33,765 of
 * ~155,000), costing the firmware, the simulator and candump CPU. */
#define LOCKSTEP_IDLE_HEARTBEAT_NS 100000000
/* the port's choice: the timer that runs a step whose feedback stays incomplete */
#define LOCKSTEP_WAKE_NS 2000000
/* the port's choice: the cycle when the app has no period of its own (1 ms,
 * the 1 kHz of the DBC's SERVO frames) */
#define FALLBACK_PERIOD_NS 1000000

can_ctx_t g_can;

/* Reads every socket (bounded), then runs what the frames completed. */
static int handle(void *ctx)
{
    can_bus_frame_t f;
    unsigned bus;
    int64_t t0 = clock_mono_ns(), t1;
    uint64_t expirations;
    (void)ctx;
    if (g_can.timerfd >= 0) (void)!read(g_can.timerfd, &expirations, sizeof expirations);
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) {
        int n;
        if (!g_can.lockstep && g_can.rx_cycle_frames >= RX_FRAMES_PER_CYCLE) {
            g_can.rx_deferred++;
            break;
        }
        for (n = 0; n < RX_FRAMES_PER_BUS && can_bus_read(&g_can.bus, bus, &f); ++n) can_rx_dispatch(bus, &f);
        g_can.rx_cycle_frames += n;
    }
    t1 = clock_mono_ns();
    g_can.rx_ns_cycle += t1 - t0;
    if (g_can.lockstep) {
        if (g_can.cur_valid && (can_steps_complete() || t1 - g_can.cur_start_ns >= g_can.step_timeout_ns))
            can_steps_run_lockstep();
        else if (t1 - g_can.last_hb_ns >= LOCKSTEP_IDLE_HEARTBEAT_NS)
            can_tx_heartbeats(); /* no steps: still beating */
    } else if (can_steps_complete()) {
        can_steps_deliver_realtime();
    }
    return 0;
}

static int get_fileno(void *ctx)
{
    (void)ctx;
    return g_can.bus.epfd;
}

int can_transport_open(const char *ifnames, app_t *app, app_transport_t *tx, int lockstep, double step_timeout_s)
{
    memset(&g_can, 0, sizeof g_can);
    g_can.timerfd = -1;
    if (!can_upload_layout_ok()) {
        fprintf(stderr, "exemplar-fw: can: UPLOAD_DATA layout is not %u header bytes + %u data bytes\n",
                (unsigned)EXEMPLAR_CAN_UPLOAD_DATA_OFFSET, (unsigned)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES);
        return -1;
    }
    if (can_bus_open(&g_can.bus, ifnames) != 0) return -1;
    g_can.app = app;
    g_can.lockstep = lockstep;
    g_can.period_ns = app->period_ns > 0 ? app->period_ns : FALLBACK_PERIOD_NS;
    g_can.step_timeout_ns = (int64_t)(step_timeout_s * 1e9);
    g_can.prev_status = FW_UPLOAD_NONE;
    if (lockstep) { /* wakes handle() to run a step whose feedback stays incomplete */
        struct itimerspec its;
        g_can.timerfd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK);
        memset(&its, 0, sizeof its);
        its.it_interval.tv_nsec = LOCKSTEP_WAKE_NS;
        its.it_value.tv_nsec = LOCKSTEP_WAKE_NS;
        if (g_can.timerfd < 0 || timerfd_settime(g_can.timerfd, 0, &its, NULL) != 0 ||
            can_bus_watch(&g_can.bus, g_can.timerfd) != 0) {
            perror("exemplar-fw: can: timerfd");
            can_bus_close(&g_can.bus);
            return -1;
        }
    }
    tx->ctx = NULL;
    tx->command = can_tx_command;
    tx->status = can_tx_status;
    tx->telemetry = can_tx_telemetry;
    tx->ack = can_upload_send_ack;
    tx->fileno = get_fileno;
    tx->handle = handle;
    return 0;
}

void can_transport_report(void)
{
    fw_snapshot_t s;
    if (g_can.hist_n == 0) return;
    fw_get_snapshot(&g_can.app->fw, &s);
    fprintf(stderr,
            "exemplar-fw: can: %lld cycles; rx %llu frames, tx %llu, error frames %llu, tx retries %llu, "
            "tx dropped %llu, rx_errors %lld, late %llu, ignored %llu, partial steps %llu, limp feedback %llu, "
            "repeated feedback %llu, repeated box states %llu, drains deferred %llu\n",
            (long long)g_can.hist_n, (unsigned long long)g_can.bus.rx_frames, (unsigned long long)g_can.bus.tx_frames,
            (unsigned long long)g_can.bus.error_frames, (unsigned long long)g_can.bus.tx_retries,
            (unsigned long long)g_can.bus.tx_dropped, (long long)s.rx_errors, (unsigned long long)g_can.late,
            (unsigned long long)g_can.ignored, (unsigned long long)g_can.partial_steps,
            (unsigned long long)g_can.limp_frames, (unsigned long long)g_can.repeats,
            (unsigned long long)g_can.box_repeats, (unsigned long long)g_can.rx_deferred);
    fprintf(stderr,
            "exemplar-fw: can: per cycle: rx (read + decode) median %.1f us, p99 %.1f us, max %.1f us; "
            "tx (pack + send 5 SERVO) median %.1f us, p99 %.1f us, max %.1f us\n",
            can_stats_percentile_us(g_can.hist_rx, g_can.hist_n, 0.5),
            can_stats_percentile_us(g_can.hist_rx, g_can.hist_n, 0.99), (double)g_can.max_rx_ns * 1e-3,
            can_stats_percentile_us(g_can.hist_tx, g_can.hist_n, 0.5),
            can_stats_percentile_us(g_can.hist_tx, g_can.hist_n, 0.99), (double)g_can.max_tx_ns * 1e-3);
}

void can_transport_close(void)
{
    if (g_can.timerfd >= 0) close(g_can.timerfd);
    g_can.timerfd = -1;
    can_bus_close(&g_can.bus);
}
