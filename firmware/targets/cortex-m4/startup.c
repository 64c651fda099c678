/* Reset and exceptions of the bare-metal image: the vector table (initial
 * stack pointer, reset, and every fault to one handler that ends the run),
 * .data copied from flash, .bss zeroed, the FPU switched on (CP10/CP11 full
 * access) before any float instruction, then main's return value is the
 * exit status QEMU returns (semihosting). */
#include <stdint.h>

#include "semihost.h"

extern uint32_t _data_start, _data_end, _data_load, _bss_start, _bss_end, _stack_top;
int main(void);
void reset_handler(void);
void fault_handler(void);

#define CPACR (*(volatile uint32_t *)0xE000ED88u)

void reset_handler(void)
{
    uint32_t *src = &_data_load, *dst;
    CPACR |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
    for (dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
    for (dst = &_bss_start; dst < &_bss_end;) *dst++ = 0u;
    sh_exit(main());
}

void fault_handler(void)
{
    sh_puts("cortex-m4: fault exception\n");
    sh_exit(3);
}

typedef void (*vector_t)(void);

/* Initial SP, reset, NMI, HardFault, MemManage, BusFault, UsageFault. */
__attribute__((section(".vectors"), used)) static const vector_t g_vectors[7] = {
    (vector_t)(uintptr_t)&_stack_top, reset_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, fault_handler,
};
