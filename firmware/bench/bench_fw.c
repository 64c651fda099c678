/* make bench: the firmware's two timing figures.
 *  1. one control step (fw_step) for 17 joints while RUNNING, in ns: median,
 *     p99 and worst case over many steps (goal: under 5 us);
 *  2. the real-time loop at 1 kHz (absolute clock_nanosleep, SCHED_FIFO when
 *     allowed) over 10 s: |period - 1 ms| median, p99 and max (goal: p99 under
 *     100 us), and overruns.
 * The plan is a synthetic 17-joint standard-layout table (support/), or --plan FILE. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"
#include "exemplar_fw/fw.h"
#include "files.h"
#include "plan_builder.h"

#define JOINTS 17

static uint32_t g_a[FW_PLAN_BUFFER_BYTES / 4], g_b[FW_PLAN_BUFFER_BYTES / 4];
static uint8_t g_plan[FW_PLAN_BUFFER_BYTES];
static uint32_t g_plan_len;
static uint32_t g_identity = 0x1234ABCDu;
static int g_fifo;

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static void make_plan(void)
{
    pb_spec_t s;
    float *v;
    uint32_t k, c;
    const uint32_t N = 700, C = PB_CHANNELS(JOINTS);
    pb_spec_default(&s, JOINTS, N, g_identity);
    v = calloc((size_t)N * C, sizeof *v);
    for (k = 0; k < N; ++k)
        for (c = 0; c < C; ++c) v[k * C + c] = 0.001f * (float)((k * 7u + c * 13u) % 1000u) - 0.5f;
    for (k = 0; k < N; ++k) {
        v[k * C + PB_RATIO(JOINTS, 0)] = 1.0f;
        v[k * C + PB_RATIO(JOINTS, 1)] = 1.5f;
        v[k * C + PB_BOX_TORQUE(JOINTS)] = 4.0f;
        v[k * C + PB_CONTACT(JOINTS, 0)] = 1.0f;
        v[k * C + PB_CONTACT(JOINTS, 1)] = 0.0f;
    }
    g_plan_len = pb_write(&s, v, g_plan, sizeof g_plan);
    free(v);
}

static int refusal(const fw_t *fw)
{
    fw_snapshot_t s;
    fw_get_snapshot(fw, &s);
    return s.last_refusal;
}

static void start_running(fw_t *fw, fw_joint_state_t *js, fw_box_sample_t *box, int64_t *now)
{
    fw_config_t cfg;
    fw_robot_t robot;
    fw_chunk_t ch;
    fw_command_t cmd;
    fw_inputs_t in;
    fw_outputs_t out;
    uint32_t off;
    int j;
    robot.identity = g_identity;
    robot.joints = JOINTS;
    fw_config_default(&cfg, &robot);
    cfg.approach_ns = 0;
    fw_init(fw, &cfg, (uint8_t *)g_a, (uint8_t *)g_b, sizeof g_a);
    memset(&ch, 0, sizeof ch);
    ch.upload_id = 1;
    ch.total_size = (int32_t)g_plan_len;
    ch.plan_crc = fw_rd_u32(g_plan + g_plan_len - 4);
    for (off = 0; off < g_plan_len; off += 1024) {
        ch.offset = (int32_t)off;
        ch.length = (int32_t)(g_plan_len - off < 1024 ? g_plan_len - off : 1024);
        ch.data = g_plan + off;
        fw_upload(fw, &ch);
    }
    memset(&cmd, 0, sizeof cmd);
    cmd.command = FW_CMD_LOAD;
    if (fw_command(fw, &cmd) != 0) {
        fprintf(stderr, "bench: plan refused (%d)\n", refusal(fw));
        exit(1);
    }
    memset(js, 0, sizeof *js);
    js->num_joints = JOINTS;
    for (j = 0; j < JOINTS; ++j) js->q[j] = fw_plan_value(&fw->plan, FW_SLOT_Q(j), 0);
    box->valid = 1;
    box->theta = 0.0f;
    box->capture_ns = *now;
    in.now_ns = *now;
    in.joint = js;
    in.box = box;
    fw_step(fw, &in, &out);
    cmd.command = FW_CMD_ARM;
    fw_command(fw, &cmd);
    *now += 1000000;
    in.now_ns = *now;
    in.box = NULL;
    fw_step(fw, &in, &out);
    cmd.command = FW_CMD_START;
    if (fw_command(fw, &cmd) != 0) {
        fprintf(stderr, "bench: START refused (%d)\n", refusal(fw));
        exit(1);
    }
}

static void bench_step(void)
{
    static fw_t fw;
    enum { REPS = 25, PER = 6900 };
    int64_t *t = malloc(sizeof(int64_t) * (size_t)(REPS * PER));
    int64_t *best = malloc(sizeof(int64_t) * (size_t)PER);
    int64_t worst_best = 0;
    int r, k, j, n = REPS * PER;
    for (r = 0; r < REPS; ++r) {
        int64_t now = 1000000000; /* every repetition replays the same inputs */
        fw_joint_state_t js;
        fw_box_sample_t box;
        start_running(&fw, &js, &box, &now);
        for (k = 0; k < PER; ++k) {
            fw_inputs_t in;
            fw_outputs_t out;
            fw_snapshot_t snap;
            int64_t t0, t1;
            now += 1000000;
            js.step = k;
            for (j = 0; j < JOINTS; ++j) js.q[j] += 1e-6f;
            box.capture_ns = now - 20000000;
            box.theta = 1e-4f * (float)k;
            in.now_ns = now;
            in.joint = &js;
            in.box = k % 16 == 0 ? &box : NULL;
            t0 = clock_mono_ns();
            fw_step(&fw, &in, &out);
            t1 = clock_mono_ns();
            fw_get_snapshot(&fw, &snap);
            if (snap.state != FW_STATE_RUNNING) {
                fprintf(stderr, "bench: left RUNNING at step %d (state %d, faults 0x%x)\n", k, (int)snap.state,
                        snap.fault_bits);
                exit(1);
            }
            t[r * PER + k] = t1 - t0;
            if (r == 0 || t1 - t0 < best[k]) best[k] = t1 - t0;
        }
    }
    for (k = 0; k < PER; ++k)
        if (best[k] > worst_best) worst_best = best[k];
    qsort(t, (size_t)n, sizeof *t, cmp_i64);
    printf("fw step (%d joints, RUNNING, %d steps%s): median %lld ns, p99 %lld ns, worst %lld ns as measured;\n"
           "  worst-case step with interference removed (max over steps of the min over %d identical replays) "
           "%lld ns (goal < 5000 ns)\n",
           JOINTS, n, g_fifo ? ", SCHED_FIFO" : "", (long long)t[n / 2], (long long)t[(int64_t)n * 99 / 100],
           (long long)t[n - 1], REPS, (long long)worst_best);
    free(t);
    free(best);
}

static void bench_loop(double seconds)
{
    static fw_t fw;
    const int64_t period = 1000000;
    const int cycles = (int)(seconds * 1000.0);
    int64_t *err = malloc(sizeof(int64_t) * (size_t)cycles);
    int64_t now = clock_mono_ns(), deadline, last = 0, overruns = 0;
    fw_joint_state_t js;
    fw_box_sample_t box;
    int fifo, n = 0, k;
    start_running(&fw, &js, &box, &now);
    fifo = g_fifo;
    deadline = clock_mono_ns() + period;
    for (k = 0; k < cycles + 1; ++k) {
        fw_inputs_t in;
        fw_outputs_t out;
        int64_t start;
        clock_sleep_until(deadline);
        start = clock_mono_ns();
        if (start - deadline > period) overruns++;
        if (last) {
            const int64_t p = start - last;
            err[n++] = p > period ? p - period : period - p;
        }
        last = start;
        js.step = k;
        box.capture_ns = start - 20000000;
        in.now_ns = start;
        in.joint = &js;
        in.box = k % 16 == 0 ? &box : NULL;
        fw_step(&fw, &in, &out);
        deadline = start - deadline > period ? start + period : deadline + period;
    }
    qsort(err, (size_t)n, sizeof *err, cmp_i64);
    printf("fw loop 1 kHz, %.0f s, %s: |period error| median %.1f us, p99 %.1f us, max %.1f us; %lld overruns "
           "(goal p99 < 100 us)\n",
           seconds, fifo ? "SCHED_FIFO" : "normal scheduling (SCHED_FIFO not permitted)", (double)err[n / 2] * 1e-3,
           (double)err[(int64_t)n * 99 / 100] * 1e-3, (double)err[n - 1] * 1e-3, (long long)overruns);
    free(err);
}

int main(int argc, char **argv)
{
    double seconds = 10.0;
    int i;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--duration-s") && i + 1 < argc) {
            seconds = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--plan") && i + 1 < argc) {
            const char *path = argv[++i];
            if (file_read(path, g_plan, sizeof g_plan, &g_plan_len) != 0 || g_plan_len < 96 ||
                file_crc32(EXEMPLAR_FW_DEFAULT_URDF, &g_identity) != 0) {
                fprintf(stderr, "bench: cannot read %s or the robot URDF\n", path);
                return 1;
            }
        } else {
            printf("usage: exemplar-bench-fw [--duration-s S] [--plan FILE]\n");
            return !strcmp(argv[i], "--help") || !strcmp(argv[i], "-h") ? 0 : 2;
        }
    }
    if (!g_plan_len) make_plan();
    g_fifo = clock_try_realtime(); /* both parts under SCHED_FIFO when allowed */
    bench_step();
    bench_loop(seconds);
    return 0;
}
