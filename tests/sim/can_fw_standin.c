/* exemplar-sim-can-standin: a small stand-in for the firmware on the five CAN
 * buses, for the simulator's CAN tests (tests/python/test_sim_can_vcan.py):
 * it holds the robot at its first reported posture with a joint PD and sends
 * the SERVO_<BUS> frames, packed by the code generated from can/exemplar.dbc.
 *
 *   exemplar-sim-can-standin [options] IF0 IF1 IF2 IF3 IF4
 *   --lockstep        answer every FEEDBACK round: bus b's SERVO of seq s once
 *                     every live drive of b sent its FEEDBACK of seq s; a bus
 *                     still waiting when the next round starts (the simulator
 *                     went on after its bus grace) is not answered, and a drive
 *                     missing 3 rounds in a row is dead and no longer waited
 *                     for (back when it sends again)
 *                     default: real time, SERVO on every bus every 1 ms, from
 *                     the first FEEDBACK on (cycle 0)
 *   --mute B:R0:R1    send nothing on bus B in rounds R0 <= r < R1 (lockstep), or
 *                     while the simulator's step count is in [R0, R1) (real time)
 *   --clear NODE@R    send REQUEST CLEAR_ERRORS to drive NODE in round R
 *   --bad@R           in round R, on torso: a SERVO_TORSO of 5 bytes and the
 *                     unknown id 0x006, before the real SERVO_TORSO
 *   --idle-exit-s S   exit when no FEEDBACK came for S s (default 2; 20 for the first)
 *   --out FILE        a JSON summary (rounds, dead and revived drives)
 * Round r is the r-th distinct FEEDBACK seq seen (lockstep) or the r-th cycle. */
#define _GNU_SOURCE
#include "exemplar_can_layout.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define NB EXEMPLAR_CAN_BUS_COUNT
#define NJ EXEMPLAR_CAN_JOINT_COUNT
#define MAX_EVENTS 64

static const double kp[NJ] = {200, 200, 200, 100, 100, 100, 60, 10, 10, 10, 100, 100, 100, 60, 10, 10, 10};
static const double kd[NJ] = {20, 20, 20, 8, 8, 8, 5, 0.4, 0.8, 0.8, 8, 8, 8, 5, 0.4, 0.8, 0.8};

static int sock[NB];
static double q[NJ], qd[NJ], q_hold[NJ];
static int have_hold[NJ], got[NJ], missed[NJ], dead[NJ];
static long rounds;
static long steps_seen;   /* real time: distinct FEEDBACK seqs of waist_yaw seen */
static int last_seq0 = -1;
static struct { int node; long round; int alive; } events[MAX_EVENTS];
static int n_events;
static long sent[NB];

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int open_bus(const char *ifname)
{
    struct sockaddr_can addr;
    struct can_filter f[2];
    int one = 1;
    int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
    if (s < 0 || setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) != 0) {
        perror("standin: socket");
        exit(2);
    }
    /* FEEDBACK (cmd 9) and HEARTBEAT (cmd 1) of every node 1..31 */
    f[0].can_id = EXEMPLAR_CAN_CMD_FEEDBACK;
    f[0].can_mask = EXEMPLAR_CAN_CMD_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    f[1].can_id = EXEMPLAR_CAN_CMD_HEARTBEAT;
    f[1].can_mask = EXEMPLAR_CAN_CMD_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, f, sizeof f);
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)if_nametoindex(ifname);
    if (addr.can_ifindex == 0 || bind(s, (struct sockaddr *)&addr, sizeof addr) != 0) {
        fprintf(stderr, "standin: cannot bind %s\n", ifname);
        exit(2);
    }
    return s;
}

static void send_frame(int bus, uint32_t id, const uint8_t *data, int len)
{
    struct canfd_frame f;
    double end = now_s() + 0.001;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.len = (uint8_t)len;
    f.flags = CANFD_BRS;
    memcpy(f.data, data, (size_t)len);
    while (write(sock[bus], &f, CANFD_MTU) != (ssize_t)CANFD_MTU) {
        if ((errno != ENOBUFS && errno != EAGAIN) || now_s() > end) {
            return;
        }
    }
    sent[bus]++;
}

static void send_servo(int bus, uint8_t seq)
{
    const struct exemplar_can_bus *b = &exemplar_can_buses[bus];
    int16_t raw[EXEMPLAR_CAN_SERVO_MAX_JOINTS] = {0};
    uint8_t data[64];
    unsigned i;
    int len;
    for (i = 0; i < b->joint_count; i++) {
        int j = b->joints[i];
        double tau = have_hold[j] ? kp[j] * (q_hold[j] - q[j]) - kd[j] * qd[j] : 0.0;
        if (tau > 150) tau = 150;
        if (tau < -150) tau = -150;
        raw[i] = exemplar_can_feedback_torque_encode(tau);
    }
    len = exemplar_can_servo_pack((unsigned)bus, seq, EXEMPLAR_CAN_SERVO_TORSO_MODE_TORQUE_CHOICE, raw, data, sizeof data);
    send_frame(bus, b->servo_frame_id, data, len);
}

static void note(int node, long round, int alive)
{
    if (n_events < MAX_EVENTS) {
        events[n_events].node = node;
        events[n_events].round = round;
        events[n_events].alive = alive;
        n_events++;
    }
}

int main(int argc, char **argv)
{
    int lockstep = 0, mute_bus = -1, clear_node = -1, nif = 0, i, b;
    long mute_r0 = 0, mute_r1 = 0, clear_round = -1, bad_round = -1;
    double idle_exit = 2.0, last_rx, next_tick;
    const char *out = NULL, *ifs[NB];
    int cur_seq = -1, answered[NB] = {0};
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--lockstep")) lockstep = 1;
        else if (!strcmp(argv[i], "--mute") && i + 1 < argc) sscanf(argv[++i], "%d:%ld:%ld", &mute_bus, &mute_r0, &mute_r1);
        else if (!strcmp(argv[i], "--clear") && i + 1 < argc) sscanf(argv[++i], "%d@%ld", &clear_node, &clear_round);
        else if (!strncmp(argv[i], "--bad@", 6)) bad_round = atol(argv[i] + 6);
        else if (!strcmp(argv[i], "--idle-exit-s") && i + 1 < argc) idle_exit = atof(argv[++i]);
        else if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
        else if (argv[i][0] != '-' && nif < (int)NB) ifs[nif++] = argv[i];
        else {
            fprintf(stderr, "standin: bad argument %s\n", argv[i]);
            return 2;
        }
    }
    if (nif != (int)NB) {
        fprintf(stderr, "standin: need %u interfaces\n", NB);
        return 2;
    }
    for (b = 0; b < (int)NB; b++) sock[b] = open_bus(ifs[b]);
    last_rx = now_s() + 18.0; /* the first FEEDBACK may take a while (simulator start-up) */
    next_tick = now_s();
    for (;;) {
        struct pollfd p[NB];
        struct canfd_frame f;
        double t = now_s();
        int ms = lockstep ? 1 : (int)((next_tick - t) * 1e3);
        if (t - last_rx > idle_exit) break;
        for (b = 0; b < (int)NB; b++) {
            p[b].fd = sock[b];
            p[b].events = POLLIN;
        }
        poll(p, NB, ms < 0 ? 0 : ms);
        for (b = 0; b < (int)NB; b++) {
            while (read(sock[b], &f, sizeof f) > 0) {
                int node = (int)EXEMPLAR_CAN_NODE_OF(f.can_id), j = exemplar_can_joint_of_node((uint32_t)node);
                exemplar_can_feedback_t fb;
                if (j < 0 || EXEMPLAR_CAN_CMD_OF(f.can_id) != EXEMPLAR_CAN_CMD_FEEDBACK ||
                    f.len != EXEMPLAR_CAN_FEEDBACK_LENGTH || exemplar_can_feedback_unpack(&fb, f.data, f.len) != 0) {
                    continue;
                }
                last_rx = now_s();
                if (lockstep && cur_seq >= 0 && fb.seq != cur_seq && ((fb.seq - cur_seq) & 0xFF) >= 128) {
                    continue; /* a late frame of an earlier round */
                }
                if (lockstep && fb.seq != cur_seq) { /* a new round: what the last one lacked */
                    int k;
                    for (k = 0; cur_seq >= 0 && k < (int)NJ; k++) {
                        if (!answered[exemplar_can_joints[k].bus] && !got[k] && !dead[k] && ++missed[k] == 3) {
                            dead[k] = 1;
                            note(k + 1, rounds - 1, 0);
                        }
                    }
                    cur_seq = fb.seq;
                    rounds++;
                    memset(answered, 0, sizeof answered);
                    for (k = 0; k < (int)NJ; k++) got[k] = 0;
                }
                if (!lockstep && j == 0 && fb.seq != last_seq0) { /* the simulator's steps, counted */
                    last_seq0 = fb.seq;
                    steps_seen++;
                }
                q[j] = exemplar_can_feedback_position_decode(fb.position);
                qd[j] = exemplar_can_feedback_velocity_decode(fb.velocity);
                if (!have_hold[j]) {
                    q_hold[j] = q[j];
                    have_hold[j] = 1;
                    if (j == 0) next_tick = now_s();
                }
                if (fb.seq == cur_seq || !lockstep) got[j] = 1;
            }
        }
        t = now_s();
        if (lockstep && cur_seq >= 0) {
            long r = rounds - 1;
            for (b = 0; b < (int)NB; b++) {
                const struct exemplar_can_bus *bb = &exemplar_can_buses[b];
                int complete = 1;
                unsigned k;
                if (answered[b]) continue;
                for (k = 0; k < bb->joint_count; k++)
                    if (!got[bb->joints[k]] && !dead[bb->joints[k]]) complete = 0;
                if (!complete) continue;
                answered[b] = 1;
                for (k = 0; k < bb->joint_count; k++) {
                    int j = bb->joints[k];
                    if (got[j]) {
                        if (dead[j]) note(j + 1, r, 1);
                        missed[j] = dead[j] = 0;
                    } else if (++missed[j] == 3) {
                        dead[j] = 1;
                        note(j + 1, r, 0);
                    }
                }
                if (r == clear_round && clear_node > 0 && (int)exemplar_can_joints[clear_node - 1].bus == b) {
                    uint8_t one = EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_CLEAR_ERRORS_CHOICE;
                    send_frame(b, EXEMPLAR_CAN_ID(clear_node, EXEMPLAR_CAN_CMD_REQUEST), &one, 1);
                }
                if (r == bad_round && b == 0) {
                    uint8_t junk[8] = {(uint8_t)cur_seq, 1, 0, 0, 0, 0, 0, 0};
                    send_frame(0, EXEMPLAR_CAN_SERVO_TORSO_FRAME_ID, junk, 5);
                    send_frame(0, 0x006, junk, 8);
                }
                if (b == mute_bus && r >= mute_r0 && r < mute_r1) continue;
                send_servo(b, (uint8_t)cur_seq);
            }
        } else if (!lockstep && have_hold[0] && t >= next_tick) {
            long r = rounds++;
            for (b = 0; b < (int)NB; b++) {
                if (r == clear_round && clear_node > 0 && (int)exemplar_can_joints[clear_node - 1].bus == b) {
                    uint8_t one = EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_CLEAR_ERRORS_CHOICE;
                    send_frame(b, EXEMPLAR_CAN_ID(clear_node, EXEMPLAR_CAN_CMD_REQUEST), &one, 1);
                }
                /* real time: the mute window counts the simulator's steps, not
                 * this process's rounds, so it falls inside the run however
                 * fast the VM steps the simulator (by rounds it did not, when
                 * the simulator kept up: no resumption before its end) */
                if (b == mute_bus && steps_seen >= mute_r0 && steps_seen < mute_r1) continue;
                send_servo(b, (uint8_t)(r & 0xFF));
            }
            next_tick += 0.001;
            if (t - next_tick > 0.05) next_tick = t;
        }
    }
    if (out) {
        FILE *o = fopen(out, "w");
        if (!o) {
            perror(out);
            return 2;
        }
        fprintf(o, "{\"rounds\": %ld, \"sent\": [", rounds);
        for (b = 0; b < (int)NB; b++) fprintf(o, "%s%ld", b ? ", " : "", sent[b]);
        fprintf(o, "], \"events\": [");
        for (i = 0; i < n_events; i++)
            fprintf(o, "%s{\"node\": %d, \"round\": %ld, \"alive\": %d}", i ? ", " : "", events[i].node, events[i].round,
                    events[i].alive);
        fprintf(o, "]}\n");
        fclose(o);
    }
    fprintf(stderr, "standin: %ld rounds, %d drive events\n", rounds, n_events);
    return 0;
}
