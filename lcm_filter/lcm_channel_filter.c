/* See lcm_channel_filter.h. The filter sees the datagram from its UDP header:
 * 0-7 UDP header, 8 magic "LC02" (fragments "LC03"), 12 sequence, 16 channel, NUL-terminated. */
#define _GNU_SOURCE
#include "lcm_channel_filter.h"

#include <linux/filter.h>
#include <netinet/in.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define MAX_INS 255
#define CHANNEL_AT 16

static int build(const char *const *channels, int n, struct sock_filter *ins)
{
    int count = 2, c, accept, drop, i;
    for (c = 0; c < n; ++c) {
        const int len = (int)strlen(channels[c]) + 1;
        for (i = 0; i < len; i += 4) count += (len - i >= 4) ? 2 : 3;
    }
    count += 2;
    if (count > MAX_INS) return -1;
    drop = count - 2;
    accept = count - 1;
    i = 0;
    ins[i++] = (struct sock_filter)BPF_STMT(BPF_LD | BPF_W | BPF_ABS, 8);
    ins[i] = (struct sock_filter)BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, 0x4c433033u, (unsigned char)(accept - i - 1), 0);
    ++i;
    for (c = 0; c < n; ++c) {
        const char *name = channels[c];
        const int len = (int)strlen(name) + 1; /* with its NUL */
        int size = 0, w, next;
        for (w = 0; w < len; w += 4) size += (len - w >= 4) ? 2 : 3;
        next = i + size;
        for (w = 0; w < len; w += 4) {
            unsigned value = 0, mask = 0;
            int b;
            for (b = 0; b < 4; ++b) {
                value <<= 8;
                mask <<= 8;
                if (w + b < len) {
                    value |= (unsigned char)name[w + b]; /* name[len - 1] is the NUL */
                    mask |= 0xffu;
                }
            }
            ins[i++] = (struct sock_filter)BPF_STMT(BPF_LD | BPF_W | BPF_ABS, (unsigned)(CHANNEL_AT + w));
            if (mask != 0xffffffffu) ins[i++] = (struct sock_filter)BPF_STMT(BPF_ALU | BPF_AND | BPF_K, mask);
            ins[i] = (struct sock_filter)BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, value,
                                                  (unsigned char)(w + 4 >= len ? accept - i - 1 : 0),
                                                  (unsigned char)(next - i - 1));
            ++i;
        }
    }
    ins[i++] = (struct sock_filter)BPF_STMT(BPF_RET | BPF_K, 0);
    ins[i++] = (struct sock_filter)BPF_STMT(BPF_RET | BPF_K, 0xffffffffu);
    return (i == count && drop == count - 2) ? count : -1;
}

int lcm_channel_filter_attach(const char *const *channels, int n)
{
    struct sock_filter ins[MAX_INS];
    struct sock_fprog prog;
    int count = build(channels, n, ins), fd, attached = 0;
    if (count < 0) return -1;
    prog.len = (unsigned short)count;
    prog.filter = ins;
    for (fd = 0; fd < 1024; ++fd) {
        struct sockaddr_in a;
        socklen_t alen = sizeof a;
        int type = 0;
        socklen_t tlen = sizeof type;
        if (getsockname(fd, (struct sockaddr *)&a, &alen) != 0 || a.sin_family != AF_INET) continue;
        if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &tlen) != 0 || type != SOCK_DGRAM) continue;
        if (!IN_MULTICAST(ntohl(a.sin_addr.s_addr))) continue; /* LCM's send socket is bound to INADDR_ANY */
        if (setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog) != 0) return -1;
        ++attached;
    }
    return attached;
}
