/* CAN transport, handling-time statistics: per-cycle rx (read + decode) and
 * tx (pack + send) times in 1 us histogram bins, for can_transport_report(). */
#include "can_ctx.h"

void can_stats_add(uint32_t *h, int64_t ns, int64_t *max)
{
    const int64_t us = ns / 1000;
    if (ns > *max) *max = ns;
    h[us >= CAN_HIST_US ? CAN_HIST_US - 1 : (us < 0 ? 0 : us)]++;
}

double can_stats_percentile_us(const uint32_t *h, int64_t n, double p)
{
    const int64_t want = (int64_t)(p * (double)n);
    int64_t acc = 0;
    int i;
    for (i = 0; i < CAN_HIST_US; ++i) {
        acc += h[i];
        if (acc > want) return (double)i + 0.5;
    }
    return CAN_HIST_US;
}
