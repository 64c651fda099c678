/* Loop timing over a status interval: period mean and worst error, longest
 * step, and (over the whole run) overruns. */
#ifndef EXEMPLAR_FW_LOOP_STATS_H
#define EXEMPLAR_FW_LOOP_STATS_H

#include <stdint.h>

typedef struct {
    int64_t nominal_ns;
    int64_t last_start_ns;   /* 0: none yet */
    int64_t overruns;        /* cycles that started late by more than one period (whole run) */
    /* this interval */
    int64_t n, sum_period_ns, max_error_ns, max_step_ns;
} loop_stats_t;

void loop_stats_init(loop_stats_t *s, int64_t nominal_ns);
/* A cycle started at start_ns, lateness_ns after its deadline. */
void loop_stats_start(loop_stats_t *s, int64_t start_ns, int64_t lateness_ns);
void loop_stats_step(loop_stats_t *s, int64_t step_ns);
/* The interval's figures (us), then a new interval. */
void loop_stats_take(loop_stats_t *s, float *period_mean_us, float *period_max_error_us, float *step_max_us);

#endif
