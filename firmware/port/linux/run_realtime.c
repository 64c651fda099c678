/* The fixed-rate loop: absolute-time clock_nanosleep on CLOCK_MONOTONIC, then
 * drain the waiting messages, run one step, publish. A cycle that starts more
 * than one period after its deadline is an overrun; the schedule then restarts
 * from that cycle instead of bursting to catch up. */
#include <poll.h>

#include "app.h"
#include "clock.h"

#define STATUS_PERIOD_NS 100000000 /* 10 Hz */
#define MAX_MESSAGES_PER_CYCLE 256

int run_realtime(app_t *a, double rate_hz)
{
    const int64_t period = a->period_ns;
    struct pollfd p;
    int64_t deadline = clock_mono_ns() + period;
    (void)rate_hz;
    p.fd = a->tx.fileno(a->tx.ctx);
    p.events = POLLIN;
    while (!*a->stop) {
        int64_t start, lateness;
        int n;
        clock_sleep_until(deadline);
        start = clock_mono_ns();
        lateness = start - deadline;
        loop_stats_start(&a->stats, start, lateness);
        for (n = 0; n < MAX_MESSAGES_PER_CYCLE; ++n) {
            p.revents = 0;
            if (poll(&p, 1, 0) <= 0 || !(p.revents & POLLIN)) break;
            if (a->tx.handle(a->tx.ctx) < 0) break;
        }
        app_step(a, start, clock_wall_us());
        if (start - a->last_status_ns >= STATUS_PERIOD_NS) app_publish_status(a);
        deadline = lateness > period ? start + period : deadline + period;
    }
    return 0;
}
