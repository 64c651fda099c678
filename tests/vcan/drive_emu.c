/* exemplar-can-drive-emu: the 17 joint drives and the vision node on the five
 * vcan buses, in C, as a stand-in for the simulator in the firmware's CAN tests
 * (tests/python/test_fw_can_vcan.py; Python is too slow under TCG for 1 kHz).
 * The "robot" is kinematic: joint j sits at q0_j + 0.01 sin(0.0137 k + 0.7 j)
 * whatever the torques; the measured torque is the one last applied.
 *
 *   lockstep --log FILE [--q0 a,b,...] [--steps N] [--timeout-s S] [--box-every N]
 *            [--silence-node N --after-torque M] [--error-node N --after-torque M]
 *            [--junk-at K] [--stop-after-torque M] [--repeat-box-every M]
 *       step k: BOX_STATE (every N steps), every drive's FEEDBACK seq k mod 256,
 *       HEARTBEATs every 10 steps, then wait for SERVO seq k on all five buses,
 *       apply and log one line per step (see log_step). Faults on request:
 *       a node silent from its M-th torque step on, a node whose heartbeat
 *       reports error_bits 0x2 from then until REQUEST CLEAR_ERRORS, and at step K
 *       frames of a bad length / unknown id (plus two the kernel filters drop);
 *       it stops by itself after M steps in TORQUE if asked. --repeat-box-every M:
 *       every M-th BOX_STATE step is sent again (BOX_STATE and FEEDBACK, the same
 *       frames) once its SERVO frames have come, as a node that resent them while
 *       the answer was slow would: the firmware must not take that box sample twice.
 *       Exits 0 on SIGTERM/SIGINT or after N steps, 3 when no SERVO came for S s.
 *   echo [--q0 ...] [--duration-s S] [--log FILE]
 *       real time: each SERVO frame is answered at once by its bus's FEEDBACKs
 *       with the same seq; BOX_STATE every 17 ms, HEARTBEATs every 10 ms; the
 *       log has "t_us seq mode" per SERVO_TORSO frame.
 *   flood IF ID SECONDS
 *       frames of id ID (8 bytes) on IF as fast as the socket takes them;
 *       prints how many, and its start and end (CLOCK_MONOTONIC, us). */
#define _GNU_SOURCE
#include "exemplar_can_layout.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <math.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define NB ((int)EXEMPLAR_CAN_BUS_COUNT)
#define NJ ((int)EXEMPLAR_CAN_JOINT_COUNT)
/* The vision node's BOX_STATE period: the DBC's GenMsgCycleTime (17 ms), in
 * lockstep steps of the DBC's 1 ms SERVO cycle. The DBC is right: 17 ms is the
 * whole ms nearest the vision's 60 Hz (16.7 ms; the simulator's vision sends
 * after 16 or 17 steps by turns). This stand-in used to send every 16 ms, a
 * number of its own that no test depends on. */
#define BOX_PERIOD_S (EXEMPLAR_CAN_BOX_STATE_CYCLE_TIME_MS * 1e-3)
#define BOX_EVERY_STEPS ((int)(EXEMPLAR_CAN_BOX_STATE_CYCLE_TIME_MS / EXEMPLAR_CAN_SERVO_TORSO_CYCLE_TIME_MS))

static volatile sig_atomic_t stop;
static int sock[NB];
static double q0[NJ];
static int16_t applied[NJ];
static uint8_t bus_mode[NB];
static int error_active[NJ];
static unsigned long tx_fail, other_frames, requests, repeats;

static void on_signal(int s)
{
    (void)s;
    stop = 1;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int open_if(const char *name, int rx)
{
    struct sockaddr_can a;
    struct can_filter f[2];
    int one = 1, s = socket(PF_CAN, SOCK_RAW, CAN_RAW), n = 0;
    if (s < 0) {
        perror("socket");
        exit(2);
    }
    setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one);
    if (rx) { /* SERVO (node 0) and REQUESTs to any drive */
        f[n].can_id = 0;
        f[n++].can_mask = EXEMPLAR_CAN_NODE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        f[n].can_id = EXEMPLAR_CAN_CMD_REQUEST;
        f[n++].can_mask = EXEMPLAR_CAN_CMD_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, f, (socklen_t)((size_t)n * sizeof f[0]));
    fcntl(s, F_SETFL, fcntl(s, F_GETFL, 0) | O_NONBLOCK);
    memset(&a, 0, sizeof a);
    a.can_family = AF_CAN;
    a.can_ifindex = (int)if_nametoindex(name);
    if (a.can_ifindex == 0 || bind(s, (struct sockaddr *)&a, sizeof a) != 0) {
        fprintf(stderr, "drive-emu: cannot bind %s\n", name);
        exit(2);
    }
    return s;
}

static void send_frame(int bus, uint32_t id, const uint8_t *d, int len)
{
    struct canfd_frame f;
    int tries;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.len = (uint8_t)len;
    f.flags = CANFD_BRS;
    memcpy(f.data, d, (size_t)len);
    for (tries = 0; tries < 1000; ++tries) {
        if (write(sock[bus], &f, CANFD_MTU) == (ssize_t)CANFD_MTU) return;
        if (errno != ENOBUFS && errno != EAGAIN) break;
    }
    tx_fail++;
}

static int32_t q_raw(int j, long k) { return exemplar_can_feedback_position_encode(q0[j] + 0.01 * sin(0.0137 * (double)k + 0.7 * j)); }
static int16_t qd_raw(int j, long k) { return exemplar_can_feedback_velocity_encode(0.03 * cos(0.011 * (double)k + j)); }

static void send_feedback(int j, uint8_t seq, long k, int32_t *qr, int16_t *qdr)
{
    const struct exemplar_can_joint *jt = &exemplar_can_joints[j];
    exemplar_can_feedback_t m;
    uint8_t d[8];
    exemplar_can_feedback_init(&m);
    m.seq = seq;
    m.limp = bus_mode[jt->bus] == 0;
    m.error = 0;
    m.position = *qr = q_raw(j, k);
    m.velocity = *qdr = qd_raw(j, k);
    m.torque = applied[j];
    exemplar_can_feedback_pack(d, &m, sizeof d);
    send_frame(jt->bus, EXEMPLAR_CAN_ID(jt->node_id, EXEMPLAR_CAN_CMD_FEEDBACK), d, 8);
}

static void send_heartbeat(int j, uint8_t counter, uint8_t last_seq)
{
    const struct exemplar_can_joint *jt = &exemplar_can_joints[j];
    exemplar_can_heartbeat_t m;
    uint8_t d[8];
    exemplar_can_heartbeat_init(&m);
    m.state = error_active[j] == 1 ? 3 : (bus_mode[jt->bus] ? 1 : 0);
    m.error_bits = error_active[j] == 1 ? 0x2u : 0u;
    m.counter = counter;
    m.last_seq = last_seq;
    exemplar_can_heartbeat_pack(d, &m, sizeof d);
    send_frame(jt->bus, EXEMPLAR_CAN_ID(jt->node_id, EXEMPLAR_CAN_CMD_HEARTBEAT), d, 8);
}

static void send_box(uint8_t seq, int32_t theta_raw, uint32_t age_us)
{
    struct exemplar_can_box_state_t m;
    uint8_t d[24];
    exemplar_can_box_state_init(&m);
    m.seq = seq;
    m.valid = 1;
    m.capture_age = age_us;
    m.theta = theta_raw;
    m.quat_w = 16384;
    exemplar_can_box_state_pack(d, &m, sizeof d);
    send_frame(0, EXEMPLAR_CAN_BOX_STATE_FRAME_ID, d, 24);
}

/* Frames the firmware must count and ignore (5), and two its filters drop. */
static void send_junk(void)
{
    uint8_t z[64];
    memset(z, 0x55, sizeof z);
    send_frame(0, EXEMPLAR_CAN_ID(2, EXEMPLAR_CAN_CMD_FEEDBACK), z, 6);       /* bad length */
    send_frame(0, EXEMPLAR_CAN_ID(1, 0x0F), z, 8);                            /* unknown command */
    send_frame(0, EXEMPLAR_CAN_BOX_STATE_FRAME_ID, z, 8);                     /* bad length */
    send_frame(0, EXEMPLAR_CAN_FW_COMMAND_FRAME_ID, z, 12);                   /* bad length */
    send_frame(2, EXEMPLAR_CAN_ID(8, EXEMPLAR_CAN_CMD_FEEDBACK), z, 12);      /* bad length */
    send_frame(0, EXEMPLAR_CAN_ID(40, 1), z, 8);                              /* node 40: filtered */
    send_frame(0, EXEMPLAR_CAN_ID(5, EXEMPLAR_CAN_CMD_FEEDBACK), z, 8);       /* wrong bus: filtered */
}

/* One received frame: a SERVO (returns its bus, and its seq in *seq) or a REQUEST. */
static int take(int bus, uint8_t *seq, FILE *log)
{
    struct canfd_frame f;
    const uint32_t id_req_mask = EXEMPLAR_CAN_CMD_MASK;
    if (read(sock[bus], &f, sizeof f) <= 0) return -2;
    if ((f.can_id & id_req_mask) == EXEMPLAR_CAN_CMD_REQUEST && EXEMPLAR_CAN_NODE_OF(f.can_id) != 0) {
        const int j = exemplar_can_joint_of_node(EXEMPLAR_CAN_NODE_OF(f.can_id));
        requests++;
        if (j >= 0 && f.len >= 1 && f.data[0] == EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_CLEAR_ERRORS_CHOICE) {
            error_active[j] = -1; /* cleared for good */
            if (log) fprintf(log, "# REQUEST CLEAR_ERRORS node %d\n", j + 1);
        }
        return -1;
    }
    if (f.can_id == exemplar_can_buses[bus].servo_frame_id) {
        int16_t t[EXEMPLAR_CAN_SERVO_MAX_JOINTS];
        uint8_t mode;
        int s;
        if (exemplar_can_servo_unpack((unsigned)bus, f.data, f.len, seq, &mode, t) != 0) return -1;
        bus_mode[bus] = mode;
        for (s = 0; s < exemplar_can_buses[bus].joint_count; ++s)
            applied[exemplar_can_buses[bus].joints[s]] = mode ? t[s] : 0;
        return bus;
    }
    other_frames++;
    return -1;
}

static void parse_q0(const char *s)
{
    int j;
    for (j = 0; j < NJ && s && *s; ++j) {
        char *end;
        q0[j] = strtod(s, &end);
        s = *end == ',' ? end + 1 : end;
    }
}

static int lockstep(int argc, char **argv)
{
    const char *log_path = NULL;
    long steps = -1, k, torque_steps = 0, junk_at = -1, after = 100, stop_after = -1;
    int silence_node = 0, error_node = 0, box_every = BOX_EVERY_STEPS, repeat_box_every = 0, i, j;
    double timeout = 20.0;
    FILE *log;
    for (i = 2; i < argc; ++i) {
        const char *v = i + 1 < argc ? argv[i + 1] : "";
        if (!strcmp(argv[i], "--log")) log_path = argv[++i];
        else if (!strcmp(argv[i], "--q0")) parse_q0(argv[++i]);
        else if (!strcmp(argv[i], "--steps")) steps = atol(v), ++i;
        else if (!strcmp(argv[i], "--timeout-s")) timeout = atof(v), ++i;
        else if (!strcmp(argv[i], "--box-every")) box_every = atoi(v), ++i;
        else if (!strcmp(argv[i], "--silence-node")) silence_node = atoi(v), ++i;
        else if (!strcmp(argv[i], "--error-node")) error_node = atoi(v), ++i;
        else if (!strcmp(argv[i], "--after-torque")) after = atol(v), ++i;
        else if (!strcmp(argv[i], "--junk-at")) junk_at = atol(v), ++i;
        else if (!strcmp(argv[i], "--stop-after-torque")) stop_after = atol(v), ++i;
        else if (!strcmp(argv[i], "--repeat-box-every")) repeat_box_every = atoi(v), ++i;
        else {
            fprintf(stderr, "drive-emu: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    log = fopen(log_path ? log_path : "/dev/null", "w");
    if (!log) return 2;
    fprintf(log, "# k t_us box box_theta_raw box_age_us silent mode[5] torque_raw[17] q_raw[17] qd_raw[17] tau_raw[17]\n");
    for (k = 0; (steps < 0 || k < steps) && (stop_after < 0 || torque_steps < stop_after) && !stop; ++k) {
        const uint8_t seq = (uint8_t)(k & 0xFF);
        int32_t qr[NJ];
        int16_t qdr[NJ], taur[NJ];
        int got[NB], ngot = 0, box = k % box_every == 0, silent = 0;
        const int32_t theta_raw = exemplar_can_box_state_theta_encode(0.001 * sin(0.01 * (double)k));
        const uint32_t age = 20000;
        double t0 = now_s(), last_send;
        if (silence_node && torque_steps >= after) silent = silence_node;
        if (error_node && torque_steps >= after && error_active[error_node - 1] == 0) error_active[error_node - 1] = 1;
        if (k == junk_at) send_junk();
        if (box) send_box(seq, theta_raw, age);
        for (j = 0; j < NJ; ++j) {
            taur[j] = applied[j];
            if (j + 1 == silent) {
                qr[j] = 0;
                qdr[j] = 0;
                continue;
            }
            send_feedback(j, seq, k, &qr[j], &qdr[j]);
        }
        if (k % (long)EXEMPLAR_CAN_HEARTBEAT_CYCLE_TIME_MS == 0)
            for (j = 0; j < NJ; ++j)
                if (j + 1 != silent) send_heartbeat(j, (uint8_t)(k / (long)EXEMPLAR_CAN_HEARTBEAT_CYCLE_TIME_MS), (uint8_t)(seq - 1u));
        memset(got, 0, sizeof got);
        last_send = t0;
        while (ngot < (int)NB && !stop) {
            struct pollfd p[NB];
            int b;
            for (b = 0; b < (int)NB; ++b) {
                p[b].fd = sock[b];
                p[b].events = POLLIN;
            }
            if (poll(p, NB, 100) <= 0) {
                const double t = now_s();
                if (t - t0 > timeout) {
                    fprintf(stderr, "drive-emu: no SERVO frames of step %ld for %.1f s (got %d of 5)\n", k, timeout, ngot);
                    fclose(log);
                    return 3;
                }
                if (t - last_send > 1.0 && ngot == 0) { /* the firmware may not be up yet */
                    if (box) send_box(seq, theta_raw, age);
                    for (j = 0; j < NJ; ++j)
                        if (j + 1 != silent) send_feedback(j, seq, k, &qr[j], &qdr[j]);
                    last_send = t;
                }
                continue;
            }
            for (b = 0; b < (int)NB; ++b) {
                uint8_t s;
                int r;
                if (!(p[b].revents & POLLIN)) continue;
                while ((r = take(b, &s, log)) != -2)
                    if (r >= 0 && s == seq && !got[r]) {
                        got[r] = 1;
                        ngot++;
                    }
            }
        }
        if (stop) break;
        if (box && repeat_box_every > 0 && (k / box_every) % repeat_box_every == 0) {
            /* the same frames again, after the step ran: a BOX_STATE repeated late */
            send_box(seq, theta_raw, age);
            for (j = 0; j < NJ; ++j)
                if (j + 1 != silent) send_feedback(j, seq, k, &qr[j], &qdr[j]);
            repeats++;
        }
        if (bus_mode[0] && bus_mode[1] && bus_mode[2] && bus_mode[3] && bus_mode[4]) torque_steps++;
        fprintf(log, "%ld %lld %d %d %u %d", k, (long long)(now_s() * 1e6), box, (int)theta_raw, age, silent);
        for (j = 0; j < (int)NB; ++j) fprintf(log, " %d", bus_mode[j]);
        for (j = 0; j < NJ; ++j) fprintf(log, " %d", applied[j]);
        for (j = 0; j < NJ; ++j) fprintf(log, " %d", (int)qr[j]);
        for (j = 0; j < NJ; ++j) fprintf(log, " %d", qdr[j]);
        for (j = 0; j < NJ; ++j) fprintf(log, " %d", taur[j]);
        fputc('\n', log);
    }
    fprintf(log, "# end %ld steps, tx failures %lu, other frames %lu, requests %lu, repeated box steps %lu\n", k, tx_fail,
            other_frames, requests, repeats);
    fclose(log);
    fprintf(stderr, "drive-emu: %ld lockstep steps, tx failures %lu\n", k, tx_fail);
    return 0;
}

static int echo(int argc, char **argv)
{
    double seconds = 5.0, t_end, next_box, next_hb;
    unsigned long answered = 0, k = 0;
    uint8_t hb = 0;
    int i, j;
    FILE *log = NULL;
    for (i = 2; i < argc; ++i) {
        if (!strcmp(argv[i], "--q0") && i + 1 < argc) parse_q0(argv[++i]);
        else if (!strcmp(argv[i], "--duration-s") && i + 1 < argc) seconds = atof(argv[++i]);
        else if (!strcmp(argv[i], "--log") && i + 1 < argc) log = fopen(argv[++i], "w");
    }
    t_end = now_s() + seconds;
    next_box = next_hb = now_s();
    while (!stop && now_s() < t_end) {
        struct pollfd p[NB];
        int b;
        double t;
        for (b = 0; b < (int)NB; ++b) {
            p[b].fd = sock[b];
            p[b].events = POLLIN;
        }
        poll(p, NB, 2);
        t = now_s();
        for (b = 0; b < (int)NB; ++b) {
            uint8_t s;
            int r;
            if (!(p[b].revents & POLLIN)) continue;
            while ((r = take(b, &s, NULL)) != -2) {
                int32_t qr;
                int16_t qdr;
                int sl;
                if (r < 0) continue;
                for (sl = 0; sl < exemplar_can_buses[r].joint_count; ++sl)
                    send_feedback(exemplar_can_buses[r].joints[sl], s, (long)(k++ / NB), &qr, &qdr);
                answered++;
                if (log && r == 0) fprintf(log, "%lld %d %d\n", (long long)(t * 1e6), s, bus_mode[0]);
            }
        }
        if (t >= next_box) {
            send_box(0, 0, 2000);
            next_box += BOX_PERIOD_S;
        }
        if (t >= next_hb) {
            for (j = 0; j < NJ; ++j) send_heartbeat(j, hb, 0);
            hb++;
            next_hb += EXEMPLAR_CAN_HEARTBEAT_CYCLE_TIME_MS * 1e-3;
        }
    }
    if (log) fclose(log);
    printf("echo: answered %lu SERVO frames, tx failures %lu\n", answered, tx_fail);
    return 0;
}

/* Floods in batches of FLOOD_BATCH frames per sendmmsg: under user-mode Linux each
 * system call costs tens of microseconds (tests/vcan/README.md), and one write
 * plus one clock read per frame held a flooder to ~5000 frames/s there. */
#define FLOOD_BATCH 32
static int flood(int argc, char **argv)
{
    int s, i;
    double t0, t_end;
    unsigned long sent = 0, full = 0;
    struct canfd_frame f[FLOOD_BATCH];
    struct mmsghdr m[FLOOD_BATCH];
    struct iovec v[FLOOD_BATCH];
    if (argc < 5) return 2;
    s = open_if(argv[2], 0);
    memset(f, 0, sizeof f);
    memset(m, 0, sizeof m);
    for (i = 0; i < FLOOD_BATCH; ++i) {
        f[i].can_id = (canid_t)strtoul(argv[3], NULL, 0);
        f[i].len = 8;
        f[i].flags = CANFD_BRS;
        v[i].iov_base = &f[i];
        v[i].iov_len = CANFD_MTU;
        m[i].msg_hdr.msg_iov = &v[i];
        m[i].msg_hdr.msg_iovlen = 1;
    }
    t0 = now_s();
    t_end = t0 + atof(argv[4]);
    while (!stop && now_s() < t_end) {
        int n;
        for (i = 0; i < FLOOD_BATCH; ++i) f[i].data[0] = (uint8_t)(sent + (unsigned long)i);
        n = sendmmsg(s, m, FLOOD_BATCH, 0);
        if (n > 0) sent += (unsigned long)n;
        if (n < FLOOD_BATCH) full++; /* the queue filled within the batch (or refused it) */
    }
    printf("flood %s id 0x%03x: %lu frames in %s s (%.0f/s), %lu batches cut short (queue full); t0_us %lld t1_us %lld\n",
           argv[2], f[0].can_id, sent, argv[4], (double)sent / atof(argv[4]), full, (long long)(t0 * 1e6),
           (long long)(now_s() * 1e6));
    return 0;
}

int main(int argc, char **argv)
{
    struct sigaction sa;
    char name[16];
    int b;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (argc >= 2 && !strcmp(argv[1], "flood")) return flood(argc, argv);
    for (b = 0; b < (int)NB; ++b) {
        snprintf(name, sizeof name, "vcan%d", b);
        sock[b] = open_if(name, 1);
    }
    if (argc >= 2 && !strcmp(argv[1], "lockstep")) return lockstep(argc, argv);
    if (argc >= 2 && !strcmp(argv[1], "echo")) return echo(argc, argv);
    fprintf(stderr, "usage: exemplar-can-drive-emu lockstep --log FILE [...] | echo [...] | flood IF ID SECONDS\n");
    return 2;
}
