/* The stack high-water mark of stack_probe.h. */
#include "stack_probe.h"

#define PATTERN 0xA5A5A5A5u
#define MARGIN_WORDS 16u /* left alone below the current stack pointer */

extern uint32_t _stack_bottom, _stack_top;

void sp_paint(void)
{
    volatile uint32_t *p = &_stack_bottom;
    uint32_t *sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    while (p < (volatile uint32_t *)(sp - MARGIN_WORDS)) *p++ = PATTERN;
}

uint32_t sp_used_bytes(void)
{
    const volatile uint32_t *p = &_stack_bottom;
    while (p < &_stack_top && *p == PATTERN) ++p;
    return (uint32_t)((uintptr_t)&_stack_top - (uintptr_t)p);
}
