/* exemplar-can-ping: CAN FD round trip on SocketCAN, and the reference for the
 * firmware's and simulator's raw-socket code (CAN_RAW + CAN_RAW_FD_FRAMES,
 * kernel receive filters, error frames, non-blocking send with ENOBUFS retry).
 *
 *   exemplar-can-ping echo IF [IDLE_S]   plays the waist_yaw drive: answers every
 *                                        SERVO_TORSO with a WAIST_YAW_FEEDBACK of the
 *                                        same seq and torque; exits when no frame came
 *                                        for IDLE_S s (default 10; 10 s for the first)
 *   exemplar-can-ping ping IF [N]        plays the firmware: N (default 2000) SERVO_TORSO
 *                                        frames, each waiting for its FEEDBACK; prints
 *                                        the round-trip median, p10, p90, max, and
 *                                        exits 1 if any frame was lost or wrong
 * Frames are packed and unpacked by the code generated from can/exemplar.dbc. */
#define _GNU_SOURCE
#include "exemplar_can_layout.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static unsigned long error_frames;
static int spin; /* EXEMPLAR_CAN_SPIN=1: busy-poll instead of poll() (a timer-driven loop's choice) */
static unsigned long tx_retries;

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A CAN FD raw socket on IF that only receives the ids in want[] (kernel
 * filters) plus error frames; non-blocking. */
static int open_bus(const char *ifname, const canid_t *want, size_t nwant)
{
    struct sockaddr_can addr;
    struct can_filter filt[8];
    can_err_mask_t errmask = CAN_ERR_MASK;
    int one = 1;
    size_t i;
    int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
    if (s < 0) {
        perror("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
        return -1;
    }
    if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) != 0) {
        perror("CAN_RAW_FD_FRAMES");
        return -1;
    }
    for (i = 0; i < nwant && i < 8; i++) {
        filt[i].can_id = want[i];
        filt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG; /* exact 11-bit id, data frames */
    }
    if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, filt, (socklen_t)(i * sizeof filt[0])) != 0 ||
        setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errmask, sizeof errmask) != 0) {
        perror("CAN_RAW_FILTER");
        return -1;
    }
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)if_nametoindex(ifname);
    if (addr.can_ifindex == 0) {
        fprintf(stderr, "no CAN interface %s\n", ifname);
        return -1;
    }
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) != 0) {
        perror("bind");
        return -1;
    }
    return s;
}

/* Send one FD frame with BRS; on ENOBUFS (tx queue full) retry until the
 * deadline, never block. Returns 0, or -1 if given up. */
static int send_fd(int s, canid_t id, const uint8_t *data, int len, double deadline)
{
    struct canfd_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.len = (uint8_t)len;
    f.flags = CANFD_BRS;
    memcpy(f.data, data, (size_t)len);
    for (;;) {
        ssize_t n = write(s, &f, CANFD_MTU);
        if (n == (ssize_t)CANFD_MTU) {
            return 0;
        }
        if (n < 0 && (errno == ENOBUFS || errno == EAGAIN) && now_s() < deadline) {
            tx_retries++;
            continue;
        }
        return -1;
    }
}

/* Read one frame (waiting at most timeout_s); error frames are counted and skipped.
 * Returns the data length, or -1 on timeout. */
static int recv_fd(int s, struct canfd_frame *f, double timeout_s)
{
    double end = now_s() + timeout_s;
    for (;;) {
        struct pollfd p;
        ssize_t n;
        int ms = (int)((end - now_s()) * 1e3);
        p.fd = s;
        p.events = POLLIN;
        if (ms < 0 || poll(&p, 1, spin ? 0 : ms) < 0) {
            return -1;
        }
        n = read(s, f, sizeof *f);
        if (n != (ssize_t)CANFD_MTU && n != (ssize_t)CAN_MTU) {
            continue;
        }
        if (f->can_id & CAN_ERR_FLAG) {
            error_frames++;
            continue;
        }
        return f->len;
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int echo(const char *ifname, double idle_s)
{
    canid_t want = EXEMPLAR_CAN_SERVO_TORSO_FRAME_ID;
    int s = open_bus(ifname, &want, 1);
    unsigned long n = 0;
    struct canfd_frame f;
    if (s < 0) {
        return 2;
    }
    while (recv_fd(s, &f, n == 0 ? 10.0 : idle_s) >= 0) {
        struct exemplar_can_servo_torso_t cmd;
        exemplar_can_feedback_t fb;
        uint8_t out[EXEMPLAR_CAN_FEEDBACK_LENGTH];
        int len;
        if (exemplar_can_servo_torso_unpack(&cmd, f.data, f.len) != 0) {
            continue; /* bad length: counted by a real drive, ignored here */
        }
        exemplar_can_feedback_init(&fb);
        fb.seq = cmd.seq;
        fb.torque = cmd.waist_yaw_torque;
        fb.position = exemplar_can_feedback_position_encode(0.25);
        len = exemplar_can_feedback_pack(out, &fb, sizeof out);
        if (send_fd(s, EXEMPLAR_CAN_WAIST_YAW_FEEDBACK_FRAME_ID, out, len, now_s() + 1e-3) != 0) {
            perror("send");
        }
        n++;
    }
    printf("echo: answered %lu frames, %lu error frames, %lu tx retries\n", n, error_frames, tx_retries);
    return 0;
}

static int ping(const char *ifname, int count)
{
    canid_t want = EXEMPLAR_CAN_WAIST_YAW_FEEDBACK_FRAME_ID;
    int s = open_bus(ifname, &want, 1);
    double *rtt = calloc((size_t)count, sizeof *rtt);
    int i, got = 0, wrong = 0, lost = 0;
    if (s < 0 || rtt == NULL) {
        return 2;
    }
    for (i = -50; i < count; i++) { /* 50 warm-up frames first */
        int16_t torque[EXEMPLAR_CAN_SERVO_MAX_JOINTS] = {0, 0, 0, 0};
        uint8_t out[64];
        uint8_t seq = (uint8_t)(i & 0xff);
        struct canfd_frame f;
        exemplar_can_feedback_t fb;
        int len;
        double t0;
        torque[0] = (int16_t)(i % 20000 - 10000);
        len = exemplar_can_servo_pack(EXEMPLAR_CAN_BUS_TORSO, seq, EXEMPLAR_CAN_SERVO_TORSO_MODE_TORQUE_CHOICE,
                                      torque, out, sizeof out);
        t0 = now_s();
        if (send_fd(s, EXEMPLAR_CAN_SERVO_TORSO_FRAME_ID, out, len, t0 + 1e-3) != 0) {
            perror("send");
            return 2;
        }
        if (recv_fd(s, &f, 0.5) < 0) {
            lost++;
            continue;
        }
        if (i < 0) {
            continue;
        }
        if (exemplar_can_feedback_unpack(&fb, f.data, f.len) != 0 || fb.seq != seq || fb.torque != torque[0]) {
            wrong++;
            continue;
        }
        rtt[got++] = now_s() - t0;
    }
    if (got == 0) {
        fprintf(stderr, "ping: no answer on %s (is `exemplar-can-ping echo %s` running?)\n", ifname, ifname);
        return 1;
    }
    qsort(rtt, (size_t)got, sizeof *rtt, cmp_double);
    printf("ping %s: %d round trips SERVO_TORSO -> WAIST_YAW_FEEDBACK: median %.1f us, p10 %.1f us, "
           "p90 %.1f us, max %.1f us; lost %d, wrong %d, error frames %lu\n",
           ifname, got, 1e6 * rtt[got / 2], 1e6 * rtt[got / 10], 1e6 * rtt[(got * 9) / 10], 1e6 * rtt[got - 1],
           lost, wrong, error_frames);
    free(rtt);
    return (lost || wrong) ? 1 : 0;
}

int main(int argc, char **argv)
{
    spin = getenv("EXEMPLAR_CAN_SPIN") != NULL && atoi(getenv("EXEMPLAR_CAN_SPIN")) != 0;
    if (argc >= 3 && strcmp(argv[1], "echo") == 0) {
        return echo(argv[2], argc > 3 ? atof(argv[3]) : 10.0);
    }
    if (argc >= 3 && strcmp(argv[1], "ping") == 0) {
        return ping(argv[2], argc > 3 ? atoi(argv[3]) : 2000);
    }
    fprintf(stderr, "usage: exemplar-can-ping echo IF [IDLE_S] | ping IF [N]\n");
    return 2;
}
