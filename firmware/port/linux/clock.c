/* CLOCK_MONOTONIC / CLOCK_REALTIME, clock_nanosleep, SCHED_FIFO and CPU affinity. */
#define _GNU_SOURCE /* cpu_set_t, sched_setaffinity */
#include "clock.h"

#include <errno.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

int64_t clock_mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t clock_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

void clock_sleep_until(int64_t t_ns)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(t_ns / 1000000000);
    ts.tv_nsec = (long)(t_ns % 1000000000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

int clock_try_realtime(void)
{
    struct sched_param p;
    p.sched_priority = 80;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) return 0;
    (void)mlockall(MCL_CURRENT | MCL_FUTURE);
    return 1;
}

int clock_pin_cpu(int cpu)
{
    cpu_set_t set;
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
        errno = EINVAL;
        return -1;
    }
    CPU_ZERO(&set);
    CPU_SET((size_t)cpu, &set);
    return sched_setaffinity(0, sizeof set, &set);
}
