/* exemplar-fw-replay-check: replays a recorded scenario (scenario.h) on this
 * build of the core and compares its answers with the recording's: refusals,
 * states and modes exactly, torques to within TOLERANCE N m. It is the
 * self-check of the core's build matrix (C99/C11, 32/64-bit).
 *
 * usage: exemplar-fw-replay-check SCENARIO TOLERANCE   (exit 0 when it matches) */
#include <stdio.h>
#include <stdlib.h>

#include "replay.h"

static uint8_t g_plan_a[FW_PLAN_BUFFER_BYTES], g_plan_b[FW_PLAN_BUFFER_BYTES];

int main(int argc, char **argv)
{
    static fw_t fw;
    static uint8_t plan[FW_PLAN_BUFFER_BYTES];
    uint8_t head[SC_HEADER_BYTES];
    uint8_t *rec;
    sc_header_t h;
    fw_config_t cfg;
    rp_compare_t cmp;
    uint32_t k;
    const uint8_t *src;
    float tol;
    FILE *f;
    int r;
    if (argc != 3) {
        fprintf(stderr, "usage: exemplar-fw-replay-check SCENARIO TOLERANCE\n");
        return 2;
    }
    tol = (float)atof(argv[2]);
    f = fopen(argv[1], "rb");
    if (!f || fread(head, 1, sizeof head, f) != sizeof head || sc_get_header(head, &h) != 0 ||
        h.plan_bytes > sizeof plan || fread(plan, 1, h.plan_bytes, f) != h.plan_bytes) {
        fprintf(stderr, "replay-check: %s: not a scenario this build reads\n", argv[1]);
        return 2;
    }
    rp_config(&cfg, &h);
    fw_init(&fw, &cfg, g_plan_a, g_plan_b, FW_PLAN_BUFFER_BYTES);
    src = plan;
    r = rp_load(&fw, h.plan_bytes, h.plan_crc, rp_read_memory, &src);
    if (r != 0) {
        fprintf(stderr, "replay-check: plan refused (%d)\n", r);
        return 1;
    }
    rec = malloc(sc_step_bytes(h.joints));
    rp_compare_init(&cmp);
    for (k = 0; k < h.steps; ++k) {
        sc_step_t s;
        sc_result_t got;
        if (fread(rec, 1, sc_step_bytes(h.joints), f) != sc_step_bytes(h.joints)) {
            fprintf(stderr, "replay-check: %s: truncated at step %u\n", argv[1], k);
            return 2;
        }
        sc_get_step(rec, &s, h.joints);
        rp_step(&fw, &s, h.joints, &got);
        rp_compare_add(&cmp, &s, &got, h.joints);
    }
    fclose(f);
    free(rec);
    printf("replay-check: %u steps (%u-bit pointers, C %ld): %u refusal/state/mode mismatches, "
           "max |torque difference| %.9g N m (step %u, joint %d), tolerance %g\n",
           cmp.steps, (unsigned)(8u * sizeof(void *)), (long)__STDC_VERSION__, cmp.mismatches,
           (double)cmp.max_abs_diff, cmp.worst_step, cmp.worst_joint, (double)tol);
    return cmp.mismatches == 0u && cmp.max_abs_diff <= tol ? 0 : 1;
}
