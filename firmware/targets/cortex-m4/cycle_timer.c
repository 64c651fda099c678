/* The instruction counter of cycle_timer.h on the CMSDK APB timer 0. */
#include "cycle_timer.h"

#define TIMER0 0x40000000u
#define REG(off) (*(volatile uint32_t *)(TIMER0 + (off)))
#define CTRL 0x00u
#define VALUE 0x04u
#define RELOAD 0x08u
#define CALIBRATION_LOOPS 500000u /* 2 instructions each (subs, bne) */

void ct_start(void)
{
    REG(CTRL) = 0u;
    REG(RELOAD) = 0xFFFFFFFFu;
    REG(VALUE) = 0xFFFFFFFFu;
    REG(CTRL) = 1u; /* enable, no interrupt */
}

uint32_t ct_now(void) { return REG(VALUE); }

void ct_calibrate(uint32_t *num, uint32_t *den)
{
    uint32_t n = CALIBRATION_LOOPS;
    const uint32_t t0 = ct_now();
    __asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    *den = t0 - ct_now();
    *num = 2u * CALIBRATION_LOOPS;
}
