/* The Cortex-M4F replay: reads a recorded scenario (replay/scenario.h) from
 * the host through semihosting (its path is the last word of the semihosting
 * command line), uploads its plan chunk by chunk as a port would, runs every
 * recorded step through the same driver as the host (replay.c), counts the
 * instructions of each fw_step (cycle_timer.h), and compares the answers with
 * the host recording: exit 0 when refusals, states and modes match and every
 * torque is within TOLERANCE_NM of the host's. */
#include <string.h>

#include "cycle_timer.h"
#include "replay.h"
#include "semihost.h"
#include "stack_probe.h"

#define PLAN_BYTES (64u * 1024u) /* each of the two plan buffers: the demo plan is ~50 KB */
#define TOLERANCE_NM 0.0f        /* same IEEE single-precision arithmetic: bit-identical */

static uint8_t g_plan_a[PLAN_BYTES], g_plan_b[PLAN_BYTES];
static fw_t g_fw;
static uint8_t g_rec[52u + 16u * FW_MAX_JOINTS];
static char g_cmdline[256];

typedef struct {
    uint64_t sum;
    uint32_t n, min, max;
} stat_t;

static void stat_add(stat_t *s, uint32_t v)
{
    if (s->n == 0u || v < s->min) s->min = v;
    if (v > s->max) s->max = v;
    s->sum += v;
    s->n++;
}

static void print_stat(const char *what, const stat_t *s, uint32_t num, uint32_t den)
{
    sh_puts(what);
    sh_puts(": ");
    sh_put_u32(s->n);
    sh_puts(" steps, instructions per fw_step mean ");
    sh_put_u32(s->n ? (uint32_t)(s->sum * num / den / s->n) : 0u);
    sh_puts(" min ");
    sh_put_u32((uint32_t)((uint64_t)s->min * num / den));
    sh_puts(" max ");
    sh_put_u32((uint32_t)((uint64_t)s->max * num / den));
    sh_puts("\n");
}

static const char *scenario_path(void)
{
    const char *p;
    if (sh_cmdline(g_cmdline, sizeof g_cmdline) != 0) return 0;
    p = strrchr(g_cmdline, ' ');
    return p ? p + 1 : g_cmdline;
}

static int read_fd(void *ctx, uint8_t *buf, uint32_t n) { return sh_read(*(const int *)ctx, buf, n); }

int main(void)
{
    uint8_t head[SC_HEADER_BYTES];
    sc_header_t h;
    fw_config_t cfg;
    rp_compare_t cmp;
    stat_t all, running;
    uint32_t k, num, den;
    const char *path = scenario_path();
    int fd, r;
    sp_paint();
    ct_start();
    ct_calibrate(&num, &den);
    fd = path ? sh_open_read(path) : -1;
    if (fd < 0 || sh_read(fd, head, sizeof head) != 0 || sc_get_header(head, &h) != 0 || h.plan_bytes < 4u ||
        h.plan_bytes > PLAN_BYTES || sc_step_bytes(h.joints) > sizeof g_rec) {
        sh_puts("cortex-m4: cannot read the scenario named on the semihosting command line\n");
        return 2;
    }
    rp_config(&cfg, &h);
    fw_init(&g_fw, &cfg, g_plan_a, g_plan_b, PLAN_BYTES);
    r = rp_load(&g_fw, h.plan_bytes, h.plan_crc, read_fd, &fd); /* chunk by chunk, as over a bus */
    if (r != 0) {
        sh_puts("cortex-m4: plan refused: ");
        sh_put_u32((uint32_t)r);
        sh_puts("\n");
        return 1;
    }
    memset(&all, 0, sizeof all);
    memset(&running, 0, sizeof running);
    rp_compare_init(&cmp);
    for (k = 0; k < h.steps; ++k) {
        static sc_step_t s;
        sc_result_t got;
        fw_inputs_t in;
        fw_outputs_t out;
        uint32_t t0, t1;
        if (sh_read(fd, g_rec, (uint32_t)sc_step_bytes(h.joints)) != 0) {
            sh_puts("cortex-m4: the scenario ends early\n");
            return 2;
        }
        sc_get_step(g_rec, &s, h.joints);
        rp_command(&g_fw, &s, &got);
        rp_inputs(&s, &in);
        t0 = ct_now();
        fw_step(&g_fw, &in, &out);
        t1 = ct_now();
        rp_result(&g_fw, &out, h.joints, &got);
        rp_compare_add(&cmp, &s, &got, h.joints);
        stat_add(&all, t0 - t1);
        if (got.state == FW_STATE_RUNNING) stat_add(&running, t0 - t1);
    }
    sh_close(fd);
    sh_puts("cortex-m4: timer calibration: ");
    sh_put_u32(num);
    sh_puts(" instructions in ");
    sh_put_u32(den);
    sh_puts(" ticks\n");
    print_stat("cortex-m4: all", &all, num, den);
    print_stat("cortex-m4: RUNNING", &running, num, den);
    sh_puts("cortex-m4: stack used at most ");
    sh_put_u32(sp_used_bytes());
    sh_puts(" bytes (main, the replay driver and fw_step)\n");
    sh_puts("cortex-m4: ");
    sh_put_u32(cmp.steps);
    sh_puts(" steps replayed, ");
    sh_put_u32(cmp.mismatches);
    sh_puts(" refusal/state/mode mismatches, max |torque - host torque| ");
    {
        uint32_t bits;
        memcpy(&bits, &cmp.max_abs_diff, sizeof bits);
        sh_put_hex32(bits);
        sh_puts(" (float bits) = ");
        sh_put_u32(cmp.max_abs_diff < 4.0f ? (uint32_t)(cmp.max_abs_diff * 1e9f) : 0xFFFFFFFFu);
        sh_puts(" nN m\n");
    }
    return cmp.mismatches == 0u && cmp.max_abs_diff <= TOLERANCE_NM ? 0 : 1;
}
