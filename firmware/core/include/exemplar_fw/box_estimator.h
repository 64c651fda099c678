/* The box orientation as the box servo sees it: the latest valid vision sample
 * (theta about the pivot, its capture time) and a rate estimate, the finite
 * difference of consecutive samples, low-pass filtered:
 *   first valid sample:  thetad = 0
 *   second:              thetad = raw
 *   later:               thetad += alpha * (raw - thetad),  alpha = dt / (tau + dt)
 * with raw = (theta_k - theta_{k-1}) / dt, dt = capture_k - capture_{k-1} (s).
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
    float theta;        /* rad, latest */
    float thetad;       /* rad/s, filtered */
    int64_t capture_ns; /* capture time of the latest */
} fw_box_estimate_t;

void fw_box_reset(fw_box_estimate_t *e);
/* Returns 1 if the sample was taken, 0 if ignored. tau_s: filter time constant. */
int fw_box_update(fw_box_estimate_t *e, const fw_box_sample_t *s, float tau_s);

#endif
