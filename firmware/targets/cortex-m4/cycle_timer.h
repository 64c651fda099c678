/* Counting instructions on QEMU's mps2-an386: the CMSDK APB timer 0 counts
 * down at the board's clock; under `-icount shift=0` QEMU's virtual clock
 * advances exactly 1 ns per executed instruction, so timer ticks are a fixed
 * number of instructions, measured at start (a loop of known length). QEMU is
 * not cycle accurate: these are instructions executed, not M4 cycles (a real
 * M4 takes >= 1 cycle each; loads, branches, divisions and FPU divides more). */
#ifndef EXEMPLAR_FW_CYCLE_TIMER_H
#define EXEMPLAR_FW_CYCLE_TIMER_H

#include <stdint.h>

void ct_start(void);
uint32_t ct_now(void);              /* ticks, counting down */
/* Instructions per tick as num/den: a timed loop of *num instructions took *den ticks. */
void ct_calibrate(uint32_t *num, uint32_t *den);

#endif
