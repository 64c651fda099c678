/* The firmware application: the core instance, its mailbox and what it publishes. */
#include "app.h"

#include <stdio.h>
#include <string.h>

#include "clock.h"
#include "files.h"

/* The two plan buffers (uint32_t-aligned, as docs/plan-format.md suggests). */
static uint32_t g_plan_a[FW_PLAN_BUFFER_BYTES / 4u];
static uint32_t g_plan_b[FW_PLAN_BUFFER_BYTES / 4u];
static uint8_t g_file[FW_PLAN_BUFFER_BYTES];

void app_init(app_t *a, const fw_config_t *cfg, const app_transport_t *tx, int timing, double rate_hz)
{
    memset(a, 0, sizeof *a);
    fw_init(&a->fw, cfg, (uint8_t *)g_plan_a, (uint8_t *)g_plan_b, FW_PLAN_BUFFER_BYTES);
    a->tx = *tx;
    a->timing = timing;
    a->period_ns = cfg->period_ns;
    a->telemetry_every = (int64_t)(rate_hz / 100.0 + 0.5);
    if (a->telemetry_every < 1) a->telemetry_every = 1;
    loop_stats_init(&a->stats, cfg->period_ns);
    a->last_state = -1;
    a->stepped_step = -1;
}

void app_on_joint_state(app_t *a, const fw_joint_state_t *js, int64_t utime_us)
{
    const int64_t mono = clock_mono_ns();
    a->joint = *js;
    a->joint_new = 1;
    a->last_joint_rx_ns = mono;
    if (a->timing == APP_TIMING_LOCKSTEP) {
        if (a->stepped_step >= 0 && js->step <= a->stepped_step) {
            /* A step already run: answer it again, as it was. Running it twice would make
             * the firmware's state depend on how often the simulator repeated itself,
             * which depends on the wall clock: the run would not reproduce. */
            a->joint_new = 0;
            a->tx.command(a->tx.ctx, a->stamp_us, a->command_sequence - 1, &a->last_command);
            return;
        }
        a->stepped_step = js->step;
        loop_stats_start(&a->stats, mono, 0);
        app_step(a, utime_us * 1000, utime_us);
    }
}

void app_on_box_state(app_t *a, int valid, float theta, int64_t utime_us, int64_t capture_utime_us)
{
    a->box.valid = valid;
    a->box.theta = theta;
    if (a->timing == APP_TIMING_LOCKSTEP) /* one clock: simulated time */
        a->box.capture_ns = capture_utime_us * 1000;
    else /* arrival on our clock, minus the latency the sender reports */
        a->box.capture_ns = clock_mono_ns() - (utime_us - capture_utime_us) * 1000;
    a->box_new = 1;
}

void app_on_command(app_t *a, const fw_command_t *c)
{
    const int r = fw_command(&a->fw, c);
    if (!a->quiet && r != 0)
        fprintf(stderr, "exemplar-fw: command %d (sequence %d) refused: %d %s\n", c->command, c->sequence, r,
                r <= 10 ? fw_plan_reason_name(r) : "");
    app_publish_status(a);
}

void app_on_chunk(app_t *a, const fw_chunk_t *c)
{
    const fw_ack_t ack = fw_upload(&a->fw, c);
    a->tx.ack(a->tx.ctx, a->timing == APP_TIMING_LOCKSTEP ? a->stamp_us : clock_wall_us(), &ack);
    if (ack.status == FW_UPLOAD_COMPLETE || ack.status == FW_UPLOAD_REFUSED) app_publish_status(a);
}

void app_step(app_t *a, int64_t now_ns, int64_t stamp_us)
{
    fw_inputs_t in;
    fw_outputs_t out;
    fw_snapshot_t s;
    int64_t t0, t1;
    in.now_ns = now_ns;
    in.joint = a->joint_new ? &a->joint : NULL;
    in.box = a->box_new ? &a->box : NULL;
    a->joint_new = a->box_new = 0;
    a->stamp_us = stamp_us;
    t0 = clock_mono_ns();
    fw_step(&a->fw, &in, &out);
    t1 = clock_mono_ns();
    loop_stats_step(&a->stats, t1 - t0);
    a->tx.command(a->tx.ctx, stamp_us, a->command_sequence++, &out.command);
    a->last_command = out.command;
    fw_get_snapshot(&a->fw, &s);
    if (s.cycles % a->telemetry_every == 0)
        a->tx.telemetry(a->tx.ctx, stamp_us, s.cycles, (int)s.state, out.command.num_joints, &out.terms);
    if ((int)s.state != a->last_state || s.fault_bits != a->last_faults) app_publish_status(a);
}

void app_publish_status(app_t *a)
{
    fw_snapshot_t fw;
    app_status_t s;
    fw_get_snapshot(&a->fw, &fw);
    s.utime = a->timing == APP_TIMING_LOCKSTEP ? a->stamp_us : clock_wall_us();
    s.state = (int)fw.state;
    s.fault_bits = fw.fault_bits;
    s.last_refusal = fw.last_refusal;
    s.last_command_sequence = fw.last_command_sequence;
    s.cycles = fw.cycles;
    s.overruns = a->stats.overruns;
    s.stale_joint_states = fw.stale_joint_states;
    s.stale_box_states = fw.stale_box_states;
    s.rx_errors = fw.rx_errors;
    s.plan_time = fw.plan_time;
    loop_stats_take(&a->stats, &s.period_mean_us, &s.period_max_error_us, &s.step_max_us);
    s.fault_cycle = fw.fault_cycle;
    s.joint_state_step = fw.joint_state_step;
    s.plan_crc = fw.plan_crc;
    s.upload_id = fw.upload_id;
    s.upload_next_offset = fw.upload_next_offset;
    s.upload_status = fw.upload_status;
    s.timing = a->timing;
    a->tx.status(a->tx.ctx, &s);
    a->last_status_ns = clock_mono_ns();
    a->last_state = s.state;
    a->last_faults = s.fault_bits;
}

int app_preload(app_t *a, const char *path)
{
    uint32_t len = 0, off;
    fw_chunk_t c;
    fw_ack_t ack;
    fw_command_t cmd;
    int r = file_read(path, g_file, sizeof g_file, &len);
    if (r != 0) {
        fprintf(stderr, "exemplar-fw: --plan %s: %s\n", path,
                r == -2 ? "larger than the plan buffer" : "cannot read the file");
        return 1;
    }
    if (len < 4u) {
        fprintf(stderr, "exemplar-fw: --plan %s: refused (size_mismatch): %u bytes\n", path, len);
        return 1;
    }
    memset(&c, 0, sizeof c);
    c.upload_id = 0x7F000000;
    c.total_size = (int32_t)len;
    c.plan_crc = (uint32_t)g_file[len - 4] | ((uint32_t)g_file[len - 3] << 8) | ((uint32_t)g_file[len - 2] << 16) |
                 ((uint32_t)g_file[len - 1] << 24);
    ack.status = FW_UPLOAD_OK;
    ack.reason = 0;
    for (off = 0; off < len; off += FW_UPLOAD_CHUNK_MAX) {
        c.offset = (int32_t)off;
        c.length = (int32_t)(len - off < FW_UPLOAD_CHUNK_MAX ? len - off : FW_UPLOAD_CHUNK_MAX);
        c.data = g_file + off;
        ack = fw_upload(&a->fw, &c);
        if (ack.status == FW_UPLOAD_REFUSED) break;
    }
    if (ack.status != FW_UPLOAD_COMPLETE) {
        fprintf(stderr, "exemplar-fw: --plan %s: refused (%s)\n", path, fw_plan_reason_name(ack.reason));
        return 1;
    }
    memset(&cmd, 0, sizeof cmd);
    cmd.command = FW_CMD_LOAD;
    cmd.sequence = 0;
    if (fw_command(&a->fw, &cmd) != 0) {
        fprintf(stderr, "exemplar-fw: --plan %s: CMD_LOAD refused\n", path);
        return 1;
    }
    if (!a->quiet) {
        fw_snapshot_t s;
        fw_get_snapshot(&a->fw, &s);
        fprintf(stderr, "exemplar-fw: plan %s loaded: %u samples at %u us, CRC 0x%08x\n", path, s.plan_samples,
                s.plan_period_us, s.plan_crc);
    }
    return 0;
}
