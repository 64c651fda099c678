/* Linux time for the port: the monotonic clock the core runs on, the wall
 * clock messages are stamped with, absolute-time sleeps, and the real-time
 * scheduling request. */
#ifndef EXEMPLAR_FW_CLOCK_H
#define EXEMPLAR_FW_CLOCK_H

#include <stdint.h>

int64_t clock_mono_ns(void);
int64_t clock_wall_us(void);
/* Sleeps until the monotonic time t_ns (clock_nanosleep, TIMER_ABSTIME). */
void clock_sleep_until(int64_t t_ns);
/* SCHED_FIFO (priority 80) and mlockall; returns 1 if SCHED_FIFO is in effect,
 * 0 if not permitted (silently: the loop runs with normal scheduling). */
int clock_try_realtime(void);
/* Every thread of the process, and those it creates later, on CPU `cpu`
 * (sched_setaffinity); returns 0, or -1 with errno set (no such CPU, not allowed). */
int clock_pin_cpu(int cpu);

#endif
