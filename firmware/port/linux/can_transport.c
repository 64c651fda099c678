/* CAN FD <-> core structs (--transport can): the firmware side of can/README.md.
 *
 * In:  every drive's FEEDBACK (assembled into one fw_joint_state_t per cycle),
 *      drive HEARTBEATs (an error faults the loop, naming the drive), VISION
 *      BOX_STATE, FW_COMMAND, UPLOAD_BEGIN/UPLOAD_DATA (-> fw_upload chunks).
 * Out: SERVO_<BUS> on every bus every cycle, FW_HEARTBEAT every 10 cycles on
 *      every bus, FW_STATUS on torso (10 Hz and on change), UPLOAD_ACK.
 *
 * Lockstep: a step runs when every drive's FEEDBACK of one seq is in (after
 * draining every socket, so a BOX_STATE sent before them is in the same step),
 * or without a joint state when a newer seq shows up or the set stays
 * incomplete for step_timeout (wall time): a silent drive then faults on the
 * core's 3rd stale cycle. FEEDBACK of the step just run again (a simulator
 * repeating its first step until it hears us) is answered with the same SERVO
 * frames (at most every 20 ms), never stepped twice. The core's clock is the step count: step = the
 * first seq seen, then + (seq - previous seq) mod 256 per step; now = step x
 * period, and a BOX_STATE's capture time is that minus its capture_age.
 * Real time: the timer's cycle k sends SERVO seq k; a new joint state is
 * delivered to the mailbox once every drive has sent a FEEDBACK since the last
 * one (each drive's latest sample: an answer a little late is used when it
 * comes, not thrown away), so the joint state is stale in cycles where some
 * drive has not answered yet, and a silent drive faults on the 3rd.
 *
 * Bad lengths and unknown commands of a filtered node are rx_errors; frames
 * the bus legitimately carries but this node ignores (VISION_HEARTBEAT,
 * other firmwares' frames, REQUESTs) are only counted on stderr. */
#define _GNU_SOURCE
#include "can_transport.h"

#include <stdio.h>
#include <string.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "can_bus.h"
#include "clock.h"
#include "exemplar_can_layout.h"

#define NJ ((int)EXEMPLAR_CAN_JOINT_COUNT)
#define RX_FRAMES_PER_BUS 256   /* per drain pass: a flood cannot hold the loop */
#define RX_FRAMES_PER_CYCLE 1024 /* timer: ~50x a cycle's frames; a babbling node waits in the socket */
#define HEARTBEAT_NS 10000000
/* Lockstep between steps: FW_HEARTBEAT again only after this much wall time
 * without one. At HEARTBEAT_NS it fired nearly every step in the VM (a step
 * there takes ~10 ms of wall time): 22 % of all frames of a closed-loop run
 * (33,765 of ~155,000), costing the firmware, the simulator and candump CPU. */
#define LOCKSTEP_IDLE_HEARTBEAT_NS 100000000
#define HIST_US 16384           /* per-cycle handling time histogram, 1 us bins */

enum { ACK_ALWAYS, ACK_DATA };

typedef struct {
    app_t *app;
    can_bus_t bus;
    int lockstep;
    int64_t period_ns;
    int64_t step_timeout_ns;
    int timerfd;
    /* feedback of the cycle being assembled */
    int have[EXEMPLAR_CAN_JOINT_COUNT];  /* lockstep: of cur_seq; real time: since the last joint state */
    int fresh[EXEMPLAR_CAN_JOINT_COUNT]; /* a FEEDBACK came this cycle */
    float q[EXEMPLAR_CAN_JOINT_COUNT], qd[EXEMPLAR_CAN_JOINT_COUNT], tau[EXEMPLAR_CAN_JOINT_COUNT];
    int64_t missing[EXEMPLAR_CAN_JOINT_COUNT]; /* cycles since the drive's last feedback */
    int cur_valid;
    uint8_t cur_seq;
    int64_t cur_start_ns;
    int have_step;
    int64_t last_step;          /* unwrapped seq of the latest assembled step */
    uint8_t last_seq;
    uint8_t servo_seq;          /* SERVO seq of the latest cycle */
    int in_step;                /* lockstep: the step running answers cur_seq */
    /* box sample waiting for its lockstep step */
    int box_pending, box_valid;
    float box_theta;
    int64_t box_age_us;
    /* upload (the latest UPLOAD_BEGIN) */
    int have_begin;
    int32_t up_id, up_size;
    uint32_t up_crc;
    int ack_mode, gap_reported, prev_status;
    int32_t prev_next;
    /* drives */
    int fault_node;
    int drive_error[EXEMPLAR_CAN_JOINT_COUNT];
    int clear_grace[EXEMPLAR_CAN_JOINT_COUNT]; /* heartbeats still forgiven after CLEAR_ERRORS */
    /* counters */
    uint8_t hb_counter, status_counter;
    int64_t last_hb_ns, cycles_since_hb;
    uint64_t ignored, late, limp_frames, stray_upload, partial_steps, repeats;
    /* the latest SERVO frames, sent again if the simulator repeats the step they answered */
    uint8_t servo_data[EXEMPLAR_CAN_BUS_COUNT][64];
    int servo_len[EXEMPLAR_CAN_BUS_COUNT];
    int64_t servo_sent_ns;
    /* per-cycle handling time */
    int64_t rx_ns_cycle;
    int rx_cycle_frames;        /* timer: frames read this cycle */
    uint64_t rx_deferred;       /* timer: drains cut short by RX_FRAMES_PER_CYCLE */
    uint32_t hist_rx[HIST_US], hist_tx[HIST_US];
    int64_t max_rx_ns, max_tx_ns, hist_n;
} can_ctx_t;

static can_ctx_t g;

static void send_heartbeats(void);

static uint8_t mode_of(int fw_mode) { return (uint8_t)(fw_mode == FW_MODE_LIMP ? 0 : 1); }

/* ---- faults named by drive ---- */

static void fault_drive(int j, const char *why)
{
    app_t *a = g.app;
    if (g.fault_node == 0) g.fault_node = j + 1;
    if (a->fw.state != FW_STATE_FAULT) {
        /* the core has no bit for a drive error: it is an abort, named by fault_node
         * (the host's command bookkeeping is left as it was) */
        const int32_t seq = a->fw.last_command_sequence;
        const int refusal = a->fw.last_refusal;
        fw_command_t c;
        memset(&c, 0, sizeof c);
        c.command = FW_CMD_ABORT;
        (void)fw_command(&a->fw, &c);
        a->fw.last_command_sequence = seq;
        a->fw.last_refusal = refusal;
        if (!a->quiet)
            fprintf(stderr, "exemplar-fw: can: drive %s (node %d) reports %s: fault\n", exemplar_can_joints[j].name,
                    j + 1, why);
        app_publish_status(a);
    }
}

#define CLEAR_GRACE_HEARTBEATS 2 /* the one in flight when the drive got the request, and one more */

static void drive_report(int j, int error, const char *why)
{
    if (!error || g.clear_grace[j] > 0) return;
    if (!g.drive_error[j]) {
        g.drive_error[j] = 1;
        fault_drive(j, why);
    }
}

/* ---- lockstep steps ---- */

static int complete(void)
{
    int j;
    for (j = 0; j < NJ; ++j)
        if (!g.have[j]) return 0;
    return 1;
}

static int64_t unwrap(uint8_t seq)
{
    if (!g.have_step) return seq;
    return g.last_step + (int64_t)(uint8_t)(seq - g.last_seq);
}

static void lockstep_step(void)
{
    app_t *a = g.app;
    const int64_t step = unwrap(g.cur_seq);
    const int64_t now_ns = step * g.period_ns;
    const int64_t utime = now_ns / 1000;
    g.have_step = 1;
    g.last_step = step;
    g.last_seq = g.cur_seq;
    g.in_step = 1;
    if (g.box_pending) {
        app_on_box_state(a, g.box_valid, g.box_theta, utime, utime - g.box_age_us);
        g.box_pending = 0;
    }
    if (complete()) {
        fw_joint_state_t js;
        int j;
        memset(&js, 0, sizeof js);
        js.step = step;
        js.num_joints = NJ;
        for (j = 0; j < NJ; ++j) {
            js.q[j] = g.q[j];
            js.qd[j] = g.qd[j];
            js.tau[j] = g.tau[j];
        }
        app_on_joint_state(a, &js, utime); /* runs the step (APP_TIMING_LOCKSTEP) */
    } else {
        const int64_t mono = clock_mono_ns();
        g.partial_steps++;
        a->last_joint_rx_ns = mono; /* a bus-driven step: run_lockstep's own timer stays off */
        loop_stats_start(&a->stats, mono, 0);
        app_step(a, now_ns, utime);
    }
    g.in_step = 0;
}

/* ---- frames in ---- */

static void on_feedback(int j, const can_bus_frame_t *f)
{
    exemplar_can_feedback_t m;
    if (f->len != EXEMPLAR_CAN_FEEDBACK_LENGTH || exemplar_can_feedback_unpack(&m, f->data, f->len) != 0) {
        g.app->fw.rx_errors++;
        return;
    }
    if (g.lockstep) {
        if (!g.cur_valid && g.have_step && m.seq == g.last_seq) {
            /* the step this answers already ran: a simulator that repeats it (its first step,
             * until it hears SERVO frames) gets the same answer again, no second step */
            const int64_t now = clock_mono_ns();
            unsigned bus;
            g.repeats++;
            if (now - g.servo_sent_ns >= 20000000) {
                for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus)
                    if (g.servo_len[bus] > 0)
                        (void)can_bus_send(&g.bus, bus, exemplar_can_buses[bus].servo_frame_id, g.servo_data[bus],
                                           (uint8_t)g.servo_len[bus]);
                g.servo_sent_ns = now;
            }
            return;
        }
        if (!g.cur_valid) {
            g.cur_valid = 1;
            g.cur_seq = m.seq;
            g.cur_start_ns = clock_mono_ns();
        } else if (m.seq != g.cur_seq) {
            if ((uint8_t)(m.seq - g.cur_seq) >= 128u) { /* older than the step being assembled */
                g.late++;
                return;
            }
            lockstep_step(); /* the drives moved on: this step goes without the missing ones */
            g.cur_valid = 1;
            g.cur_seq = m.seq;
            g.cur_start_ns = clock_mono_ns();
        }
    } else if (j == 0) { /* real time: the joint state's step is the drives' seq, unwrapped */
        g.last_step = unwrap(m.seq);
        g.last_seq = m.seq;
        g.have_step = 1;
    }
    g.q[j] = (float)exemplar_can_feedback_position_decode(m.position);
    g.qd[j] = (float)exemplar_can_feedback_velocity_decode(m.velocity);
    g.tau[j] = (float)exemplar_can_feedback_torque_decode(m.torque);
    g.have[j] = 1;
    g.fresh[j] = 1;
    if (m.limp) g.limp_frames++;
    drive_report(j, m.error != 0, "an error in its FEEDBACK");
}

static void on_heartbeat(int j, const can_bus_frame_t *f)
{
    exemplar_can_heartbeat_t m;
    if (f->len != EXEMPLAR_CAN_HEARTBEAT_LENGTH || exemplar_can_heartbeat_unpack(&m, f->data, f->len) != 0) {
        g.app->fw.rx_errors++;
        return;
    }
    if (g.clear_grace[j] > 0) { /* errors sent before the drive cleared them are forgiven */
        const int clean = m.error_bits == 0u && m.state != EXEMPLAR_CAN_WAIST_YAW_HEARTBEAT_STATE_ERROR_CHOICE;
        g.clear_grace[j] = clean ? 0 : g.clear_grace[j] - 1;
        return;
    }
    if (m.error_bits != 0u || m.state == EXEMPLAR_CAN_WAIST_YAW_HEARTBEAT_STATE_ERROR_CHOICE) {
        char why[64];
        snprintf(why, sizeof why, "error_bits 0x%x in its HEARTBEAT", (unsigned)m.error_bits);
        drive_report(j, 1, why);
    }
}

static void on_box(const can_bus_frame_t *f)
{
    struct exemplar_can_box_state_t m;
    int valid;
    float theta;
    if (f->len != EXEMPLAR_CAN_BOX_STATE_LENGTH || exemplar_can_box_state_unpack(&m, f->data, f->len) != 0) {
        g.app->fw.rx_errors++;
        return;
    }
    valid = m.valid != 0;
    theta = (float)exemplar_can_box_state_theta_decode(m.theta);
    if (g.lockstep) { /* its capture time needs the step it belongs to */
        g.box_pending = 1;
        g.box_valid = valid;
        g.box_theta = theta;
        g.box_age_us = (int64_t)m.capture_age;
    } else { /* arrival on our clock minus the age the vision node reports */
        app_on_box_state(g.app, valid, theta, (int64_t)m.capture_age, 0);
    }
}

static void send_request(int j, uint8_t request)
{
    exemplar_can_request_t m;
    uint8_t d[EXEMPLAR_CAN_REQUEST_LENGTH];
    m.request = request;
    if (exemplar_can_request_pack(d, &m, sizeof d) > 0)
        (void)can_bus_send(&g.bus, exemplar_can_joints[j].bus,
                           EXEMPLAR_CAN_ID(exemplar_can_joints[j].node_id, EXEMPLAR_CAN_CMD_REQUEST), d, sizeof d);
}

static void on_command(const can_bus_frame_t *f)
{
    struct exemplar_can_fw_command_t m;
    fw_command_t c;
    if (f->len != EXEMPLAR_CAN_FW_COMMAND_LENGTH || exemplar_can_fw_command_unpack(&m, f->data, f->len) != 0) {
        g.app->fw.rx_errors++;
        return;
    }
    c.sequence = m.sequence;
    c.command = m.command;
    c.box_kp = (float)exemplar_can_fw_command_box_kp_decode(m.box_kp);
    c.box_kd = (float)exemplar_can_fw_command_box_kd_decode(m.box_kd);
    c.joint_gain_scale = (float)exemplar_can_fw_command_joint_gain_scale_decode(m.joint_gain_scale);
    app_on_command(g.app, &c);
    if (c.command == FW_CMD_RESET && g.app->fw.last_refusal == 0) {
        /* a reset clears the drives' latched errors too; one still in error after two more
         * heartbeats (the first may have left before the drive saw the request) faults again */
        int j;
        for (j = 0; j < NJ; ++j) {
            if (g.drive_error[j]) {
                send_request(j, EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_CLEAR_ERRORS_CHOICE);
                g.clear_grace[j] = CLEAR_GRACE_HEARTBEATS;
            }
            g.drive_error[j] = 0;
        }
        g.fault_node = 0;
    }
}

static void on_upload_begin(const can_bus_frame_t *f)
{
    struct exemplar_can_upload_begin_t m;
    fw_chunk_t c;
    if (f->len != EXEMPLAR_CAN_UPLOAD_BEGIN_LENGTH || exemplar_can_upload_begin_unpack(&m, f->data, f->len) != 0) {
        g.app->fw.rx_errors++;
        return;
    }
    g.have_begin = 1;
    g.up_id = m.upload_id;
    g.up_size = m.total_size > 0x7FFFFFFFu ? -1 : (int32_t)m.total_size;
    g.up_crc = m.plan_crc;
    memset(&c, 0, sizeof c); /* a probe chunk: offset 0, length 0 */
    c.upload_id = g.up_id;
    c.total_size = g.up_size;
    c.plan_crc = g.up_crc;
    g.ack_mode = ACK_ALWAYS;
    app_on_chunk(g.app, &c);
}

static void on_upload_data(const can_bus_frame_t *f)
{
    struct exemplar_can_upload_data_t m;
    fw_chunk_t c;
    int32_t offset;
    if (f->len != EXEMPLAR_CAN_UPLOAD_DATA_LENGTH || exemplar_can_upload_data_unpack(&m, f->data, f->len) != 0) {
        g.app->fw.rx_errors++;
        return;
    }
    if (!g.have_begin || m.upload_id != g.up_id || g.up_size < 0) { /* of no upload we know */
        g.stray_upload++;
        return;
    }
    offset = (int32_t)m.frame_index * (int32_t)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES;
    if (offset >= g.up_size) {
        g.app->fw.rx_errors++;
        return;
    }
    memset(&c, 0, sizeof c);
    c.upload_id = g.up_id;
    c.total_size = g.up_size;
    c.plan_crc = g.up_crc;
    c.offset = offset;
    c.length = g.up_size - offset < (int32_t)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES ? g.up_size - offset
                                                                            : (int32_t)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES;
    c.data = f->data + 4; /* data_00..data_59 are bytes 4..63 (checked at open) */
    g.ack_mode = ACK_DATA;
    app_on_chunk(g.app, &c);
}

static void dispatch(unsigned bus, const can_bus_frame_t *f)
{
    const uint32_t node = EXEMPLAR_CAN_NODE_OF(f->id), cmd = EXEMPLAR_CAN_CMD_OF(f->id);
    const int j = exemplar_can_joint_of_node(node);
    if (j >= 0 && exemplar_can_joints[j].bus == bus) {
        if (cmd == EXEMPLAR_CAN_CMD_FEEDBACK) on_feedback(j, f);
        else if (cmd == EXEMPLAR_CAN_CMD_HEARTBEAT) on_heartbeat(j, f);
        else if (cmd == EXEMPLAR_CAN_CMD_REQUEST) g.ignored++; /* another master's request */
        else g.app->fw.rx_errors++;
    } else if (bus == EXEMPLAR_CAN_BUS_TORSO && node == EXEMPLAR_CAN_NODE_VISION) {
        if (cmd == EXEMPLAR_CAN_CMD_BOX_STATE) on_box(f);
        else if (cmd == EXEMPLAR_CAN_CMD_HEARTBEAT) g.ignored++;
        else g.app->fw.rx_errors++;
    } else if (bus == EXEMPLAR_CAN_BUS_TORSO && node == EXEMPLAR_CAN_NODE_FW) {
        if (cmd == EXEMPLAR_CAN_CMD_FW_COMMAND) on_command(f);
        else if (cmd == EXEMPLAR_CAN_CMD_UPLOAD_BEGIN) on_upload_begin(f);
        else if (cmd == EXEMPLAR_CAN_CMD_UPLOAD_DATA) on_upload_data(f);
        else if (cmd == EXEMPLAR_CAN_CMD_HEARTBEAT || cmd == EXEMPLAR_CAN_CMD_FW_STATUS ||
                 cmd == EXEMPLAR_CAN_CMD_UPLOAD_ACK) g.ignored++; /* another firmware's */
        else g.app->fw.rx_errors++;
    } else {
        g.app->fw.rx_errors++; /* passed the filters, but not for this bus */
    }
}

/* Reads every socket (bounded), then runs what the frames completed. */
static int handle(void *ctx)
{
    can_bus_frame_t f;
    unsigned bus;
    int64_t t0 = clock_mono_ns(), t1;
    uint64_t expirations;
    (void)ctx;
    if (g.timerfd >= 0) (void)!read(g.timerfd, &expirations, sizeof expirations);
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) {
        int n;
        if (!g.lockstep && g.rx_cycle_frames >= RX_FRAMES_PER_CYCLE) {
            g.rx_deferred++;
            break;
        }
        for (n = 0; n < RX_FRAMES_PER_BUS && can_bus_read(&g.bus, bus, &f); ++n) dispatch(bus, &f);
        g.rx_cycle_frames += n;
    }
    t1 = clock_mono_ns();
    g.rx_ns_cycle += t1 - t0;
    if (g.lockstep) {
        if (g.cur_valid && (complete() || t1 - g.cur_start_ns >= g.step_timeout_ns)) lockstep_step();
        else if (t1 - g.last_hb_ns >= LOCKSTEP_IDLE_HEARTBEAT_NS) send_heartbeats(); /* no steps: still beating */
    } else if (complete()) {
        fw_joint_state_t js;
        int j;
        memset(&js, 0, sizeof js);
        js.step = g.have_step ? g.last_step : 0;
        js.num_joints = NJ;
        for (j = 0; j < NJ; ++j) {
            js.q[j] = g.q[j];
            js.qd[j] = g.qd[j];
            js.tau[j] = g.tau[j];
        }
        app_on_joint_state(g.app, &js, clock_wall_us()); /* the mailbox: the timer runs the step */
        for (j = 0; j < NJ; ++j) g.have[j] = 0;
    }
    return 0;
}

static int get_fileno(void *ctx)
{
    (void)ctx;
    return g.bus.epfd;
}

/* ---- frames out ---- */

static void send_heartbeats(void)
{
    struct exemplar_can_fw_heartbeat_t m;
    uint8_t d[EXEMPLAR_CAN_FW_HEARTBEAT_LENGTH];
    unsigned bus;
    m.state = (uint8_t)g.app->fw.state;
    m.counter = g.hb_counter++;
    m.fault_bits = g.app->fw.fault_bits;
    if (exemplar_can_fw_heartbeat_pack(d, &m, sizeof d) < 0) return;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus)
        (void)can_bus_send(&g.bus, bus, EXEMPLAR_CAN_FW_HEARTBEAT_FRAME_ID, d, sizeof d);
    g.last_hb_ns = clock_mono_ns();
    g.cycles_since_hb = 0;
}

static void hist_add(uint32_t *h, int64_t ns, int64_t *max)
{
    int64_t us = ns / 1000;
    if (ns > *max) *max = ns;
    h[us >= HIST_US ? HIST_US - 1 : (us < 0 ? 0 : us)]++;
}

/* The end of every cycle: the SERVO frames, the drives' staleness, the heartbeat. */
static void send_command(void *ctx, int64_t utime_us, int64_t sequence, const fw_joint_command_t *c)
{
    const int64_t t0 = clock_mono_ns();
    uint8_t seq;
    unsigned bus;
    int j, worst = -1;
    (void)ctx; (void)utime_us; (void)sequence;
    /* lockstep: the seq answered (run_lockstep's own timer steps, without the
     * simulator, count on from it); real time: the cycle counter */
    seq = g.in_step ? g.cur_seq : (uint8_t)(g.servo_seq + 1u);
    g.servo_seq = seq;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) {
        const struct exemplar_can_bus *b = &exemplar_can_buses[bus];
        int16_t raw[EXEMPLAR_CAN_SERVO_MAX_JOINTS];
        uint8_t d[64];
        int s, n;
        for (s = 0; s < b->joint_count; ++s) {
            const int jj = b->joints[s];
            float t = jj < c->num_joints ? c->torque[jj] : 0.0f;
            if (!(t == t)) t = 0.0f;
            if (t > 163.835f) t = 163.835f;
            if (t < -163.84f) t = -163.84f;
            raw[s] = exemplar_can_feedback_torque_encode((double)t);
        }
        n = exemplar_can_servo_pack(bus, seq, mode_of(c->mode), raw, d, sizeof d);
        g.servo_len[bus] = n > 0 ? n : 0;
        if (n > 0) {
            memcpy(g.servo_data[bus], d, (size_t)n);
            (void)can_bus_send(&g.bus, bus, b->servo_frame_id, d, (uint8_t)n);
        }
    }
    g.servo_sent_ns = clock_mono_ns();
    for (j = 0; j < NJ; ++j) {
        g.missing[j] = g.fresh[j] ? 0 : g.missing[j] + 1;
        if (worst < 0 || g.missing[j] > g.missing[worst]) worst = j;
        g.fresh[j] = 0;
        if (g.lockstep) g.have[j] = 0;
    }
    g.cur_valid = 0;
    if ((g.app->fw.fault_bits & FW_FAULT_JOINT_STALE) && g.fault_node == 0 && worst >= 0 && g.missing[worst] > 0)
        g.fault_node = worst + 1; /* the drive silent longest (the lowest node of a tie) */
    if (++g.cycles_since_hb >= 10) send_heartbeats();
    hist_add(g.hist_tx, clock_mono_ns() - t0, &g.max_tx_ns);
    hist_add(g.hist_rx, g.rx_ns_cycle, &g.max_rx_ns);
    g.hist_n++;
    g.rx_ns_cycle = 0;
    g.rx_cycle_frames = 0;
}

static uint32_t u32(int64_t v) { return (uint32_t)((uint64_t)v & 0xFFFFFFFFu); }

static uint32_t micro(float us) /* 0.001 us steps, saturated */
{
    const double v = (double)us * 1000.0 + 0.5;
    return v <= 0.0 ? 0u : (v >= 4294967295.0 ? 0xFFFFFFFFu : (uint32_t)v);
}

static void send_status(void *ctx, const app_status_t *s)
{
    struct exemplar_can_fw_status_t m;
    uint8_t d[EXEMPLAR_CAN_FW_STATUS_LENGTH];
    double pt;
    (void)ctx;
    if (s->fault_bits == 0u) g.fault_node = 0;
    memset(&m, 0, sizeof m);
    m.state = (uint8_t)s->state;
    m.counter = g.status_counter++;
    m.last_command_sequence = (uint16_t)(s->last_command_sequence & 0xFFFF);
    m.fault_bits = s->fault_bits;
    m.last_refusal = s->last_refusal;
    m.cycles = u32(s->cycles);
    m.overruns = u32(s->overruns);
    m.stale_joint_states = u32(s->stale_joint_states);
    m.stale_box_states = u32(s->stale_box_states);
    m.rx_errors = u32(s->rx_errors);
    pt = (double)s->plan_time * 1000.0;
    m.plan_time = pt >= 2147483647.0 ? 2147483647 : (pt <= -2147483648.0 ? (-2147483647 - 1) : (int32_t)(pt + (pt < 0 ? -0.5 : 0.5)));
    m.period_mean = micro(s->period_mean_us);
    m.period_max_error = micro(s->period_max_error_us);
    m.step_max = micro(s->step_max_us);
    m.can_error_frames = u32((int64_t)g.bus.error_frames);
    m.can_tx_retries = u32((int64_t)g.bus.tx_retries);
    m.can_tx_dropped = u32((int64_t)g.bus.tx_dropped);
    m.fault_node = (uint8_t)g.fault_node;
    if (exemplar_can_fw_status_pack(d, &m, sizeof d) > 0)
        (void)can_bus_send(&g.bus, EXEMPLAR_CAN_BUS_TORSO, EXEMPLAR_CAN_FW_STATUS_FRAME_ID, d, sizeof d);
}

static void send_telemetry(void *ctx, int64_t utime_us, int64_t cycle, int state, int num_joints, const fw_terms_t *t)
{
    (void)ctx; (void)utime_us; (void)cycle; (void)state; (void)num_joints; (void)t; /* no telemetry frame on CAN */
}

/* UPLOAD_ACK by can/README.md's rules: every BEGIN; of the data frames, a block
 * completed, the first frame after a gap (RESEND), the end (COMPLETE/REFUSED). */
static void send_ack(void *ctx, int64_t utime_us, const fw_ack_t *a)
{
    struct exemplar_can_upload_ack_t m;
    uint8_t d[EXEMPLAR_CAN_UPLOAD_ACK_LENGTH];
    int send = 0;
    (void)ctx; (void)utime_us;
    if (g.ack_mode == ACK_ALWAYS) {
        send = 1;
        g.gap_reported = 0;
    } else if (a->status == FW_UPLOAD_OK) {
        send = a->next_offset > g.prev_next &&
               a->next_offset % (int32_t)(EXEMPLAR_CAN_UPLOAD_FRAME_BYTES * EXEMPLAR_CAN_UPLOAD_BLOCK_FRAMES) == 0;
    } else if (a->status == FW_UPLOAD_RESEND) {
        send = !g.gap_reported;
        g.gap_reported = 1;
    } else {
        send = g.prev_status != a->status || a->next_offset != g.prev_next;
    }
    if (a->next_offset > g.prev_next) g.gap_reported = 0;
    g.prev_next = a->next_offset;
    g.prev_status = a->status;
    if (!send) return;
    m.upload_id = (uint16_t)(a->upload_id & 0xFFFF);
    m.status = (uint8_t)a->status;
    m.next_offset = a->next_offset < 0 ? 0u : (uint32_t)a->next_offset;
    m.reason = a->status == FW_UPLOAD_REFUSED ? a->reason : 0;
    if (exemplar_can_upload_ack_pack(d, &m, sizeof d) > 0)
        (void)can_bus_send(&g.bus, EXEMPLAR_CAN_BUS_TORSO, EXEMPLAR_CAN_UPLOAD_ACK_FRAME_ID, d, sizeof d);
}

/* UPLOAD_DATA's 60 bytes are taken from the frame as they are: check once that
 * the DBC puts data_00 at byte 4 and data_59 at byte 63. */
static int upload_layout_ok(void)
{
    struct exemplar_can_upload_data_t m;
    uint8_t d[EXEMPLAR_CAN_UPLOAD_DATA_LENGTH];
    memset(&m, 0, sizeof m);
    m.data_00 = 0xA5;
    m.data_59 = 0x5A;
    return exemplar_can_upload_data_pack(d, &m, sizeof d) == (int)sizeof d && d[4] == 0xA5 && d[63] == 0x5A &&
           sizeof d == 4u + EXEMPLAR_CAN_UPLOAD_FRAME_BYTES;
}

int can_transport_open(const char *ifnames, app_t *app, app_transport_t *tx, int lockstep, double step_timeout_s)
{
    memset(&g, 0, sizeof g);
    g.timerfd = -1;
    if (!upload_layout_ok()) {
        fprintf(stderr, "exemplar-fw: can: UPLOAD_DATA layout is not 4 header bytes + 60 data bytes\n");
        return -1;
    }
    if (can_bus_open(&g.bus, ifnames) != 0) return -1;
    g.app = app;
    g.lockstep = lockstep;
    g.period_ns = app->fw.cfg.period_ns > 0 ? app->fw.cfg.period_ns : 1000000;
    g.step_timeout_ns = (int64_t)(step_timeout_s * 1e9);
    g.prev_status = FW_UPLOAD_NONE;
    if (lockstep) { /* wakes handle() to run a step whose feedback stays incomplete */
        struct itimerspec its;
        g.timerfd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK);
        memset(&its, 0, sizeof its);
        its.it_interval.tv_nsec = 2000000;
        its.it_value.tv_nsec = 2000000;
        if (g.timerfd < 0 || timerfd_settime(g.timerfd, 0, &its, NULL) != 0 || can_bus_watch(&g.bus, g.timerfd) != 0) {
            perror("exemplar-fw: can: timerfd");
            can_bus_close(&g.bus);
            return -1;
        }
    }
    tx->ctx = NULL;
    tx->command = send_command;
    tx->status = send_status;
    tx->telemetry = send_telemetry;
    tx->ack = send_ack;
    tx->fileno = get_fileno;
    tx->handle = handle;
    return 0;
}

static double percentile_us(const uint32_t *h, int64_t n, double p)
{
    int64_t want = (int64_t)(p * (double)n), acc = 0;
    int i;
    for (i = 0; i < HIST_US; ++i) {
        acc += h[i];
        if (acc > want) return (double)i + 0.5;
    }
    return HIST_US;
}

void can_transport_report(void)
{
    if (g.hist_n == 0) return;
    fprintf(stderr,
            "exemplar-fw: can: %lld cycles; rx %llu frames, tx %llu, error frames %llu, tx retries %llu, "
            "tx dropped %llu, rx_errors %lld, late %llu, ignored %llu, partial steps %llu, limp feedback %llu, "
            "repeated feedback %llu, drains deferred %llu\n",
            (long long)g.hist_n, (unsigned long long)g.bus.rx_frames, (unsigned long long)g.bus.tx_frames,
            (unsigned long long)g.bus.error_frames, (unsigned long long)g.bus.tx_retries,
            (unsigned long long)g.bus.tx_dropped, (long long)g.app->fw.rx_errors, (unsigned long long)g.late,
            (unsigned long long)g.ignored, (unsigned long long)g.partial_steps, (unsigned long long)g.limp_frames,
            (unsigned long long)g.repeats, (unsigned long long)g.rx_deferred);
    fprintf(stderr,
            "exemplar-fw: can: per cycle: rx (read + decode) median %.1f us, p99 %.1f us, max %.1f us; "
            "tx (pack + send 5 SERVO) median %.1f us, p99 %.1f us, max %.1f us\n",
            percentile_us(g.hist_rx, g.hist_n, 0.5), percentile_us(g.hist_rx, g.hist_n, 0.99),
            (double)g.max_rx_ns * 1e-3, percentile_us(g.hist_tx, g.hist_n, 0.5),
            percentile_us(g.hist_tx, g.hist_n, 0.99), (double)g.max_tx_ns * 1e-3);
}

void can_transport_close(void)
{
    if (g.timerfd >= 0) close(g.timerfd);
    g.timerfd = -1;
    can_bus_close(&g.bus);
}
