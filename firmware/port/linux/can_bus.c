/* The firmware's CAN FD sockets (see can_bus.h; can/README.md "For --transport can"). */
#define _GNU_SOURCE
#include "can_bus.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "clock.h"

/* The nodes whose frames bus `bus` takes: its drives; on torso also VISION and FW. */
static int bus_filters(unsigned bus, struct can_filter *f, int max)
{
    int n = 0;
    unsigned j;
    for (j = 0; j < EXEMPLAR_CAN_JOINT_COUNT && n < max; ++j) {
        if (exemplar_can_joints[j].bus != bus) continue;
        f[n].can_id = (canid_t)EXEMPLAR_CAN_ID(exemplar_can_joints[j].node_id, 0);
        f[n].can_mask = EXEMPLAR_CAN_NODE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        ++n;
    }
    if (bus == EXEMPLAR_CAN_BUS_TORSO && n + 2 <= max) {
        f[n].can_id = (canid_t)EXEMPLAR_CAN_ID(EXEMPLAR_CAN_NODE_VISION, 0);
        f[n].can_mask = EXEMPLAR_CAN_NODE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        ++n;
        f[n].can_id = (canid_t)EXEMPLAR_CAN_ID(EXEMPLAR_CAN_NODE_FW, 0);
        f[n].can_mask = EXEMPLAR_CAN_NODE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        ++n;
    }
    return n;
}

static int open_one(const char *ifname, unsigned bus)
{
    struct sockaddr_can addr;
    struct can_filter filt[16];
    can_err_mask_t errmask = CAN_ERR_MASK;
    int one = 1, nf, s, fl;
    unsigned idx;
    s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) {
        fprintf(stderr, "exemplar-fw: %s: socket(PF_CAN, SOCK_RAW, CAN_RAW): %s\n", ifname, strerror(errno));
        return -1;
    }
    nf = bus_filters(bus, filt, 16);
    fl = fcntl(s, F_GETFL, 0);
    if (fl < 0 || fcntl(s, F_SETFL, fl | O_NONBLOCK) != 0 ||
        setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) != 0 ||
        setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, filt, (socklen_t)((size_t)nf * sizeof filt[0])) != 0 ||
        setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errmask, sizeof errmask) != 0) {
        fprintf(stderr, "exemplar-fw: %s: socket options (CAN FD, filters): %s\n", ifname, strerror(errno));
        close(s);
        return -1;
    }
    idx = if_nametoindex(ifname);
    if (idx == 0) {
        fprintf(stderr, "exemplar-fw: no CAN interface '%s' (bus %s)\n", ifname, exemplar_can_buses[bus].name);
        close(s);
        return -1;
    }
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)idx;
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) != 0) {
        fprintf(stderr, "exemplar-fw: bind %s: %s\n", ifname, strerror(errno));
        close(s);
        return -1;
    }
    return s;
}

int can_bus_watch(can_bus_t *b, int fd)
{
    struct epoll_event ev;
    memset(&ev, 0, sizeof ev);
    ev.events = EPOLLIN;
    ev.data.fd = fd;
    return epoll_ctl(b->epfd, EPOLL_CTL_ADD, fd, &ev);
}

int can_bus_open(can_bus_t *b, const char *ifnames)
{
    char name[EXEMPLAR_CAN_BUS_COUNT][IFNAMSIZ];
    const char *p = ifnames;
    unsigned bus;
    memset(b, 0, sizeof *b);
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) b->fd[bus] = -1;
    b->epfd = -1;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) { /* the names first: a usage error says so at once */
        const size_t n = strcspn(p, ",");
        if (n == 0 || n >= IFNAMSIZ || (bus + 1 < EXEMPLAR_CAN_BUS_COUNT && p[n] != ',')) {
            fprintf(stderr, "exemplar-fw: --can-if needs %u interface names, comma-separated (%s first), got '%s'\n",
                    EXEMPLAR_CAN_BUS_COUNT, exemplar_can_buses[0].name, ifnames);
            return -1;
        }
        memcpy(name[bus], p, n);
        name[bus][n] = '\0';
        p += n + (p[n] == ',');
    }
    if (*p) {
        fprintf(stderr, "exemplar-fw: --can-if: more than %u interfaces in '%s'\n", EXEMPLAR_CAN_BUS_COUNT, ifnames);
        return -1;
    }
    b->epfd = epoll_create1(0);
    if (b->epfd < 0) {
        perror("exemplar-fw: epoll_create1");
        return -1;
    }
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) {
        b->fd[bus] = open_one(name[bus], bus);
        if (b->fd[bus] < 0 || can_bus_watch(b, b->fd[bus]) != 0) {
            can_bus_close(b);
            return -1;
        }
    }
    return 0;
}

/* Fills bus `bus`'s batch with what waits (one recvmmsg): the number of frames. */
static unsigned refill(can_bus_t *b, unsigned bus)
{
    can_bus_rx_t *r = &b->rx[bus];
    struct mmsghdr m[CAN_BUS_RX_BATCH];
    struct iovec v[CAN_BUS_RX_BATCH];
    unsigned i;
    int n;
    memset(m, 0, sizeof m);
    for (i = 0; i < CAN_BUS_RX_BATCH; ++i) {
        v[i].iov_base = &r->frame[i];
        v[i].iov_len = sizeof r->frame[i];
        m[i].msg_hdr.msg_iov = &v[i];
        m[i].msg_hdr.msg_iovlen = 1;
    }
    n = recvmmsg(b->fd[bus], m, CAN_BUS_RX_BATCH, MSG_DONTWAIT, NULL);
    r->next = 0;
    r->count = n > 0 ? (unsigned)n : 0;
    r->empty = r->count < CAN_BUS_RX_BATCH;
    for (i = 0; i < r->count; ++i) r->len[i] = m[i].msg_len;
    return r->count;
}

int can_bus_read(can_bus_t *b, unsigned bus, can_bus_frame_t *f)
{
    can_bus_rx_t *r = &b->rx[bus];
    for (;;) {
        const struct canfd_frame *fr;
        unsigned n;
        if (r->next == r->count) {
            if (r->empty) { /* the last look found the socket empty: say so once, look next time */
                r->empty = 0;
                r->count = r->next = 0;
                return 0;
            }
            if (refill(b, bus) == 0) {
                r->empty = 0;
                return 0; /* EAGAIN: nothing waits (other errors: nothing to read either) */
            }
        }
        fr = &r->frame[r->next];
        n = r->len[r->next++];
        if (n != CANFD_MTU && n != CAN_MTU) {
            b->rx_short++;
            continue;
        }
        if (fr->can_id & CAN_ERR_FLAG) {
            b->error_frames++;
            continue;
        }
        b->rx_frames++;
        f->id = fr->can_id & CAN_SFF_MASK;
        f->len = fr->len > 64 ? 64 : fr->len;
        memcpy(f->data, fr->data, f->len);
        return 1;
    }
}

int can_bus_send(can_bus_t *b, unsigned bus, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct canfd_frame fr;
    int64_t t0 = 0;
    int tries = 0;
    memset(&fr, 0, sizeof fr);
    fr.can_id = id & CAN_SFF_MASK;
    fr.len = len;
    fr.flags = CANFD_BRS;
    memcpy(fr.data, data, len);
    for (;;) {
        const ssize_t n = write(b->fd[bus], &fr, CANFD_MTU);
        if (n == (ssize_t)CANFD_MTU) {
            b->tx_frames++;
            return 0;
        }
        if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EINTR) && tries < CAN_BUS_TX_RETRIES) {
            if (tries == 0) t0 = clock_mono_ns();
            if (clock_mono_ns() - t0 < CAN_BUS_TX_RETRY_NS) {
                ++tries;
                b->tx_retries++;
                continue;
            }
        }
        b->tx_dropped++;
        return -1;
    }
}

void can_bus_close(can_bus_t *b)
{
    unsigned bus;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus)
        if (b->fd[bus] >= 0) close(b->fd[bus]);
    if (b->epfd >= 0) close(b->epfd);
    memset(b, 0, sizeof *b);
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) b->fd[bus] = -1;
    b->epfd = -1;
}
