/* The box orientation as the box servo sees it: an alpha-beta tracker of the
 * vision samples (theta about the pivot, its capture time):
 *   first valid sample:  theta = z, thetad = 0
 *   second:              thetad = (z - theta) / dt, theta = z
 *   later:               p = theta + thetad dt,  r = z - p,
 *                        theta = p + alpha r,  thetad += beta / dt * r
 * with dt = capture_k - capture_{k-1} (s); estimates are at the latest capture.
 * Why not the finite difference, low-passed (the first cut, tau 0.02 s): with
 * the 0.5 deg vision noise at 60 Hz its rate noise was ~0.4 rad/s, which
 * the box servo's damping turned into ~4 N m of force noise, and the box did
 * not come to rest on its face in 2 of 10 seeded closed-loop trials. At
 * alpha 0.4, beta 0.1 (beta = alpha^2 / (2 - alpha), critically damped) the
 * rate noise is ~0.07 rad/s.
 * A sample with valid = 0, a non-finite theta, or a capture time not after the
 * previous one is ignored (the estimate then ages). */
#ifndef EXEMPLAR_FW_BOX_ESTIMATOR_H
#define EXEMPLAR_FW_BOX_ESTIMATOR_H

#include <stdint.h>

typedef struct {
    int valid;          /* the tracker sees the box */
    float theta;        /* rad, rotation about the pivot, CCW from rest */
    int64_t capture_ns; /* image time on the firmware's clock */
} fw_box_sample_t;

typedef struct {
    int samples;        /* valid samples taken (saturates at 2) */
    float theta;        /* rad, at the latest capture */
    float thetad;       /* rad/s */
    int64_t capture_ns; /* capture time of the latest */
} fw_box_estimate_t;

void fw_box_reset(fw_box_estimate_t *e);
/* Returns 1 if the sample was taken, 0 if ignored. */
int fw_box_update(fw_box_estimate_t *e, const fw_box_sample_t *s, float alpha, float beta);

#endif
