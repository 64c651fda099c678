/* Lockstep: the simulator's joint_state_t for step k runs one control step at
 * once (in the LCM handler, app_on_joint_state) and is answered with the
 * joint_command_t of step k; the core's clock is the simulated time
 * (joint_state_t.utime). Status still goes out at 10 Hz of wall time. If the
 * joint states stop for --lockstep-timeout-s while the loop drives the robot,
 * it steps on its own timer at the nominal period with no new joint state, so
 * the stale-state fault latches within 3 cycles and safe-mode commands keep
 * going out. The wait counts from the later of the last joint state and the
 * moment the loop began to drive: a simulator held by the host's clock (the
 * host planning and uploading for longer than the timeout, then ARM) has not
 * stopped while the loop drives, and stepping on at ARM would make the run
 * depend on how long the host took. */
#include <poll.h>
#include <stdio.h>

#include "app.h"
#include "clock.h"

#define STATUS_PERIOD_NS 100000000

int run_lockstep(app_t *a, double rate_hz, double timeout_s)
{
    const int64_t period = a->period_ns;
    const int64_t timeout_ns = (int64_t)(timeout_s * 1e9);
    struct pollfd p;
    int64_t next_timer_step = 0, driving_since_ns = 0;
    int starving = 0, was_driving = 0;
    (void)rate_hz;
    p.fd = a->tx.fileno(a->tx.ctx);
    p.events = POLLIN;
    while (!*a->stop) {
        fw_snapshot_t s;
        int64_t now;
        p.revents = 0;
        if (poll(&p, 1, 1) > 0 && (p.revents & POLLIN)) {
            if (a->tx.handle(a->tx.ctx) < 0) break;
        }
        now = clock_mono_ns();
        if (now - a->last_status_ns >= STATUS_PERIOD_NS) app_publish_status(a);
        fw_get_snapshot(&a->fw, &s);
        if (s.driving && !was_driving) driving_since_ns = now;
        was_driving = s.driving;
        if (s.driving && a->last_joint_rx_ns > 0 &&
            now - (a->last_joint_rx_ns > driving_since_ns ? a->last_joint_rx_ns : driving_since_ns) >= timeout_ns) {
            if (!starving) {
                starving = 1;
                next_timer_step = now;
                if (!a->quiet)
                    fprintf(stderr, "exemplar-fw: lockstep: no joint state for %.3f s while driving; "
                                    "stepping on the timer\n", timeout_s);
            }
            if (now >= next_timer_step) {
                loop_stats_start(&a->stats, now, 0);
                app_step(a, s.now_ns + period, a->stamp_us + period / 1000);
                next_timer_step += period;
                if (next_timer_step < now) next_timer_step = now + period;
            }
        } else if (starving) {
            starving = 0;
        }
    }
    return 0;
}
