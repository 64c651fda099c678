/* Box orientation and rate from the vision samples (see the header's formula). */
#include "exemplar_fw/box_estimator.h"

#include <math.h>

void fw_box_reset(fw_box_estimate_t *e)
{
    e->samples = 0;
    e->theta = 0.0f;
    e->thetad = 0.0f;
    e->capture_ns = 0;
}

int fw_box_update(fw_box_estimate_t *e, const fw_box_sample_t *s, float tau_s)
{
    if (!s->valid || !isfinite(s->theta)) return 0;
    if (e->samples == 0) {
        e->thetad = 0.0f;
        e->samples = 1;
    } else {
        float dt, raw;
        if (s->capture_ns <= e->capture_ns) return 0;
        dt = (float)(s->capture_ns - e->capture_ns) * 1e-9f;
        raw = (s->theta - e->theta) / dt;
        if (e->samples == 1) {
            e->thetad = raw;
            e->samples = 2;
        } else {
            e->thetad += dt / (tau_s + dt) * (raw - e->thetad);
        }
    }
    e->theta = s->theta;
    e->capture_ns = s->capture_ns;
    return 1;
}
