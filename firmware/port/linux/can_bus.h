/* The firmware's CAN FD sockets: one CAN_RAW socket per bus of can/exemplar.dbc
 * (CAN_RAW_FD_FRAMES, non-blocking, kernel receive filters per node, error
 * frames on), all in one epoll set so the loops can wait on a single fd; sends
 * that find the tx queue full (ENOBUFS/EAGAIN) are retried a bounded number of
 * times within the cycle, then dropped; never blocks. Counts everything.
 * Receives are batched: one recvmmsg takes up to CAN_BUS_RX_BATCH waiting
 * frames of a bus, and a batch that came back short says the socket was empty,
 * so the read after it returns 0 without asking the kernel again. Under a guest
 * kernel whose system calls are slow (user-mode Linux, tests/vcan/README.md)
 * a lockstep step's 17 FEEDBACK frames cost 5 calls instead of 22. */
#ifndef EXEMPLAR_FW_CAN_BUS_H
#define EXEMPLAR_FW_CAN_BUS_H

#include <linux/can.h> /* CANFD_MAX_DLEN */
#include <stdint.h>

#include "exemplar_can_layout.h"

#define CAN_BUS_TX_RETRIES 32        /* immediate retries of one frame on ENOBUFS/EAGAIN */
#define CAN_BUS_TX_RETRY_NS 200000   /* ... and for at most this long (0.2 ms of a 1 ms cycle) */
#define CAN_BUS_RX_BATCH 16          /* frames one recvmmsg may take from a bus */

typedef struct {
    struct canfd_frame frame[CAN_BUS_RX_BATCH];
    unsigned len[CAN_BUS_RX_BATCH];  /* bytes each read returned */
    unsigned count, next;            /* received in the last batch; handed out */
    int empty;                       /* the last batch came back short: the socket was empty */
} can_bus_rx_t;

typedef struct {
    int fd[EXEMPLAR_CAN_BUS_COUNT];
    can_bus_rx_t rx[EXEMPLAR_CAN_BUS_COUNT];
    int epfd;                        /* epoll over the sockets (and whatever can_bus_watch adds) */
    uint64_t rx_frames, tx_frames, error_frames, tx_retries, tx_dropped, rx_short;
} can_bus_t;

typedef struct {
    uint32_t id;                     /* 11-bit id (error frames never come out of can_bus_read) */
    uint8_t len;
    uint8_t data[CANFD_MAX_DLEN];   /* CAN FD's largest payload */
} can_bus_frame_t;

/* Opens the buses named in ifnames (comma-separated, in the DBC's bus order);
 * 0, or -1 after saying why on stderr. */
int can_bus_open(can_bus_t *b, const char *ifnames);
/* Adds another fd (a timer) to the epoll set. */
int can_bus_watch(can_bus_t *b, int fd);
/* One waiting frame of bus `bus` into f: 1, or 0 when none waits. Error frames
 * are counted and skipped; reads of a wrong size are counted (rx_short). Frames
 * of a batch already taken from the socket are not in its poll readiness: a
 * caller that stops before a 0 gets them at its next read (can_transport.c's
 * per-bus bound is a multiple of CAN_BUS_RX_BATCH). */
int can_bus_read(can_bus_t *b, unsigned bus, can_bus_frame_t *f);
/* Sends one CAN FD frame (BRS) on bus `bus`: 0, or -1 when dropped. */
int can_bus_send(can_bus_t *b, unsigned bus, uint32_t id, const uint8_t *data, uint8_t len);
void can_bus_close(can_bus_t *b);

#endif
