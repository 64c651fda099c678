/* Period, jitter and step-time accounting of the control loop. */
#include "loop_stats.h"

void loop_stats_init(loop_stats_t *s, int64_t nominal_ns)
{
    s->nominal_ns = nominal_ns;
    s->last_start_ns = 0;
    s->overruns = 0;
    s->n = s->sum_period_ns = s->max_error_ns = s->max_step_ns = 0;
}

void loop_stats_start(loop_stats_t *s, int64_t start_ns, int64_t lateness_ns)
{
    if (lateness_ns > s->nominal_ns) s->overruns++;
    if (s->last_start_ns != 0) {
        const int64_t period = start_ns - s->last_start_ns;
        const int64_t err = period > s->nominal_ns ? period - s->nominal_ns : s->nominal_ns - period;
        s->n++;
        s->sum_period_ns += period;
        if (err > s->max_error_ns) s->max_error_ns = err;
    }
    s->last_start_ns = start_ns;
}

void loop_stats_step(loop_stats_t *s, int64_t step_ns)
{
    if (step_ns > s->max_step_ns) s->max_step_ns = step_ns;
}

void loop_stats_take(loop_stats_t *s, float *period_mean_us, float *period_max_error_us, float *step_max_us)
{
    *period_mean_us = s->n ? (float)((double)s->sum_period_ns / (double)s->n * 1e-3) : 0.0f;
    *period_max_error_us = (float)((double)s->max_error_ns * 1e-3);
    *step_max_us = (float)((double)s->max_step_ns * 1e-3);
    s->n = s->sum_period_ns = s->max_error_ns = s->max_step_ns = 0;
}
