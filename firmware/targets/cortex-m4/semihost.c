/* ARM semihosting calls (semihost.h): r0 = operation, r1 = its argument
 * block, BKPT 0xAB, result in r0. */
#include "semihost.h"

#define SYS_OPEN 0x01
#define SYS_CLOSE 0x02
#define SYS_WRITE0 0x04
#define SYS_READ 0x06
#define SYS_GET_CMDLINE 0x15
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUN_TIME_ERROR 0x20023u

static int32_t call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

static uint32_t strlen32(const char *s)
{
    uint32_t n = 0;
    while (s[n] != '\0') ++n;
    return n;
}

void sh_puts(const char *s) { (void)call(SYS_WRITE0, s); }

void sh_put_u32(uint32_t v)
{
    char b[11];
    int i = 10;
    b[i] = '\0';
    do {
        b[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    sh_puts(b + i);
}

void sh_put_hex32(uint32_t v)
{
    static const char digits[] = "0123456789abcdef";
    char b[11];
    int i;
    b[0] = '0';
    b[1] = 'x';
    for (i = 0; i < 8; ++i) b[2 + i] = digits[(v >> (28 - 4 * i)) & 0xFu];
    b[10] = '\0';
    sh_puts(b);
}

int sh_cmdline(char *buf, uint32_t size)
{
    uint32_t block[2];
    block[0] = (uint32_t)(uintptr_t)buf;
    block[1] = size;
    return call(SYS_GET_CMDLINE, block) == 0 ? 0 : -1;
}

int sh_open_read(const char *path)
{
    uint32_t block[3];
    block[0] = (uint32_t)(uintptr_t)path;
    block[1] = 1u; /* "rb" */
    block[2] = strlen32(path);
    return call(SYS_OPEN, block);
}

int sh_read(int fd, void *buf, uint32_t n)
{
    uint32_t block[3];
    block[0] = (uint32_t)fd;
    block[1] = (uint32_t)(uintptr_t)buf;
    block[2] = n;
    return call(SYS_READ, block) == 0 ? 0 : -1; /* returns the bytes NOT read */
}

void sh_close(int fd)
{
    uint32_t block[1];
    block[0] = (uint32_t)fd;
    (void)call(SYS_CLOSE, block);
}

void sh_exit(int status)
{
    (void)call(SYS_EXIT, (const void *)(uintptr_t)(status == 0 ? ADP_STOPPED_APPLICATION_EXIT
                                                                 : ADP_STOPPED_RUN_TIME_ERROR));
    for (;;) {
    }
}
