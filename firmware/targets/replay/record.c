/* exemplar-fw-record: records a scenario (scenario.h) on the host from a real
 * plan table. The sensor sequence is synthetic but closed around the core: the
 * joints are measured where the previous step wanted them plus a small
 * deterministic ripple (3 mrad, 30 mrad/s), the box is seen at 60 Hz with
 * 20 ms of latency at the plan's angle plus 0.2 deg of ripple. The run: 50 ms
 * LOADED, ARM, the approach, START, the whole plan, 200 ms of DONE, ABORT,
 * 300 ms of safe mode. The host build's answers are stored with each step;
 * the run must reach DONE without a fault (else the scenario proves little).
 *
 * usage: exemplar-fw-record PLAN.bin URDF JOINTS OUT.scn */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exemplar_fw/plan_crc.h"
#include "exemplar_fw/plan_interp.h"
#include "replay.h"

#define MS 1000000
#define BOX_PERIOD_NS 16666667
#define BOX_LATENCY_NS 20000000

static uint8_t g_plan_a[FW_PLAN_BUFFER_BYTES], g_plan_b[FW_PLAN_BUFFER_BYTES];

static uint8_t *read_file(const char *path, uint32_t *len)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (!f || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "exemplar-fw-record: cannot read %s\n", path);
        exit(1);
    }
    buf = malloc((size_t)n + 1u);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "exemplar-fw-record: cannot read %s\n", path);
        exit(1);
    }
    fclose(f);
    *len = (uint32_t)n;
    return buf;
}

typedef struct {
    fw_t fw;
    sc_header_t h;
    FILE *out;
    uint8_t *rec;
    float q_prev[FW_MAX_JOINTS]; /* where the previous step wanted the joints */
    int64_t now, next_box, run_t0;
    int have_run_t0;
    uint32_t k;
    int faulted;
} recorder_t;

static float plan_box_theta(const recorder_t *r, int64_t t_capture)
{
    fw_setpoint_t sp;
    fw_plan_sample(&r->fw.plan, r->have_run_t0 ? t_capture - r->run_t0 : 0, &sp);
    return sp.box_theta;
}

/* One step: the synthetic sensors, the command, the host core's answer, the record. */
static void step(recorder_t *r, int command)
{
    sc_step_t s;
    fw_outputs_t out;
    fw_inputs_t in;
    sc_result_t got;
    uint32_t j;
    const float t = (float)r->k * 1e-3f;
    memset(&s, 0, sizeof s);
    s.command = command;
    s.now_ns = r->now;
    s.has_joint = 1;
    s.joint.step = (int64_t)r->k;
    s.joint.num_joints = (int)r->h.joints;
    for (j = 0; j < r->h.joints; ++j) {
        const float w = 2.0f + 0.3f * (float)j;
        s.joint.q[j] = r->q_prev[j] + 0.003f * sinf(w * t);
        s.joint.qd[j] = 0.03f * cosf(w * t);
        s.joint.tau[j] = 0.0f;
    }
    if (r->now >= r->next_box) {
        const int64_t capture = r->now - BOX_LATENCY_NS;
        s.has_box = 1;
        s.box.valid = 1;
        s.box.capture_ns = capture;
        s.box.theta = plan_box_theta(r, capture) + 0.0035f * sinf(7.0f * t);
        r->next_box += BOX_PERIOD_NS;
    }
    rp_command(&r->fw, &s, &got);
    if (command == FW_CMD_START && got.refusal == 0) {
        r->run_t0 = r->now; /* RUNNING's time zero is the next step: this one's now + period */
        r->run_t0 += r->h.period_ns;
        r->have_run_t0 = 1;
    }
    rp_inputs(&s, &in);
    fw_step(&r->fw, &in, &out);
    rp_result(&r->fw, &out, r->h.joints, &got);
    s.want = got;
    if (command != 0 && got.refusal != 0) {
        fprintf(stderr, "exemplar-fw-record: command %d refused (%d) at step %u\n", command, got.refusal, r->k);
        exit(1);
    }
    if (got.state == FW_STATE_FAULT && command != FW_CMD_ABORT && !r->faulted) {
        fw_snapshot_t snap;
        fw_get_snapshot(&r->fw, &snap);
        fprintf(stderr, "exemplar-fw-record: FAULT 0x%x at step %u\n", snap.fault_bits, r->k);
        exit(1);
    }
    if (got.state == FW_STATE_FAULT) r->faulted = 1;
    for (j = 0; j < r->h.joints; ++j)
        if (out.command.mode == FW_MODE_TORQUE) r->q_prev[j] = out.terms.q_des[j];
    sc_put_step(r->rec, &s, r->h.joints);
    if (fwrite(r->rec, 1, sc_step_bytes(r->h.joints), r->out) != sc_step_bytes(r->h.joints)) {
        fprintf(stderr, "exemplar-fw-record: write failed\n");
        exit(1);
    }
    r->now += r->h.period_ns;
    r->k++;
    r->h.steps++;
}

static void steps(recorder_t *r, int64_t duration_ns)
{
    const int64_t end = r->now + duration_ns;
    while (r->now < end) step(r, 0);
}

int main(int argc, char **argv)
{
    static recorder_t r;
    fw_config_t cfg;
    uint8_t head[SC_HEADER_BYTES];
    uint32_t plan_len, urdf_len, j;
    uint8_t *plan, *urdf;
    fw_snapshot_t snap;
    const uint8_t *src;
    int64_t run_ns;
    if (argc != 5) {
        fprintf(stderr, "usage: exemplar-fw-record PLAN.bin URDF JOINTS OUT.scn\n");
        return 2;
    }
    plan = read_file(argv[1], &plan_len);
    urdf = read_file(argv[2], &urdf_len);
    memset(&r.h, 0, sizeof r.h);
    r.h.joints = (uint32_t)atoi(argv[3]);
    r.h.identity = plan_crc32(urdf, urdf_len);
    r.h.plan_bytes = plan_len;
    r.h.plan_crc = plan_len >= 4u ? fw_rd_u32(plan + plan_len - 4u) : 0u;
    r.h.period_ns = MS;
    r.h.approach_ns = 1000 * (int64_t)MS;
    if (r.h.joints < 1u || r.h.joints > FW_MAX_JOINTS || plan_len > FW_PLAN_BUFFER_BYTES) {
        fprintf(stderr, "exemplar-fw-record: bad joint count or plan too large\n");
        return 2;
    }
    rp_config(&cfg, &r.h);
    fw_init(&r.fw, &cfg, g_plan_a, g_plan_b, FW_PLAN_BUFFER_BYTES);
    src = plan;
    if (plan_len < 4u || rp_load(&r.fw, plan_len, r.h.plan_crc, rp_read_memory, &src) != 0) {
        fprintf(stderr, "exemplar-fw-record: %s refused\n", argv[1]);
        return 1;
    }
    for (j = 0; j < r.h.joints; ++j) r.q_prev[j] = fw_plan_value(&r.fw.plan, FW_SLOT_Q((int)j), 0) + 0.01f;
    r.out = fopen(argv[4], "wb");
    r.rec = malloc(sc_step_bytes(r.h.joints));
    if (!r.out || !r.rec) {
        fprintf(stderr, "exemplar-fw-record: cannot write %s\n", argv[4]);
        return 1;
    }
    /* header and plan now; the header again at the end with the step count */
    sc_put_header(head, &r.h);
    fwrite(head, 1, sizeof head, r.out);
    fwrite(plan, 1, plan_len, r.out);
    run_ns = fw_plan_duration_ns(&r.fw.plan);
    steps(&r, 50 * MS);
    step(&r, FW_CMD_ARM);
    steps(&r, r.h.approach_ns + cfg.contact_ramp_ns + 20 * MS); /* the move to q(0), then the guarded close */
    step(&r, FW_CMD_START);
    steps(&r, run_ns + 2 * MS);
    fw_get_snapshot(&r.fw, &snap);
    if (snap.state != FW_STATE_DONE) {
        fprintf(stderr, "exemplar-fw-record: the plan did not end in DONE (state %d)\n", (int)snap.state);
        return 1;
    }
    steps(&r, 200 * MS);
    step(&r, FW_CMD_ABORT);
    steps(&r, 300 * MS);
    sc_put_header(head, &r.h);
    if (fseek(r.out, 0, SEEK_SET) != 0 || fwrite(head, 1, sizeof head, r.out) != sizeof head || fclose(r.out) != 0) {
        fprintf(stderr, "exemplar-fw-record: cannot write %s\n", argv[4]);
        return 1;
    }
    printf("exemplar-fw-record: %s: %u steps (%.3f s of plan), %u joints, plan %u bytes\n", argv[4], r.h.steps,
           (double)run_ns * 1e-9, r.h.joints, plan_len);
    free(plan);
    free(urdf);
    free(r.rec);
    return 0;
}
