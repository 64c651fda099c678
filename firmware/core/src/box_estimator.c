/* Box orientation and rate from the vision samples: an alpha-beta tracker
 * (see the header's formula). */
#include "exemplar_fw/box_estimator.h"

#include <math.h>

void fw_box_reset(fw_box_estimate_t *e)
{
    e->samples = 0;
    e->theta = 0.0f;
    e->thetad = 0.0f;
    e->capture_ns = 0;
}

int fw_box_update(fw_box_estimate_t *e, const fw_box_sample_t *s, float alpha, float beta)
{
    float dt, r;
    if (!s->valid || !isfinite(s->theta)) return 0;
    if (e->samples == 0) {
        e->theta = s->theta;
        e->thetad = 0.0f;
        e->capture_ns = s->capture_ns;
        e->samples = 1;
        return 1;
    }
    if (s->capture_ns <= e->capture_ns) return 0;
    dt = (float)(s->capture_ns - e->capture_ns) * 1e-9f;
    if (e->samples == 1) { /* two points start the rate */
        e->thetad = (s->theta - e->theta) / dt;
        e->theta = s->theta;
        e->samples = 2;
    } else {
        const float predicted = e->theta + e->thetad * dt;
        r = s->theta - predicted;
        e->theta = predicted + alpha * r;
        e->thetad += beta / dt * r;
    }
    e->capture_ns = s->capture_ns;
    return 1;
}
