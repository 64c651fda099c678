/* ARM semihosting (the debugger, here QEMU, serves the target's I/O through
 * BKPT 0xAB): text to QEMU's console, the command line, files of the host, and
 * the exit status. */
#ifndef EXEMPLAR_FW_SEMIHOST_H
#define EXEMPLAR_FW_SEMIHOST_H

#include <stdint.h>

void sh_puts(const char *s);
void sh_put_u32(uint32_t v);      /* decimal */
void sh_put_hex32(uint32_t v);    /* 0x%08x */
/* The command line QEMU was given (-semihosting-config ...,arg=A,arg=B: "A B"),
 * NUL-terminated in buf: 0, or -1. */
int sh_cmdline(char *buf, uint32_t size);
/* A host file opened for reading (binary): a handle >= 0, or -1. */
int sh_open_read(const char *path);
/* Reads exactly n bytes: 0, or -1 (short read or error). */
int sh_read(int fd, void *buf, uint32_t n);
void sh_close(int fd);
/* Ends the run: QEMU exits with 0 for status 0, else 1. */
__attribute__((noreturn)) void sh_exit(int status);

#endif
