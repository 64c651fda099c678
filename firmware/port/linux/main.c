/* exemplar-fw: the servo loop on Linux (options, robot identity, transport:
 * LCM or CAN FD, optional plan preload, then the real-time or lockstep loop
 * until SIGINT/SIGTERM). */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "app.h"
#include "can_transport.h"
#include "clock.h"
#include "files.h"
#include "lcm_transport.h"
#include "options.h"

static volatile sig_atomic_t g_stop;
static app_t g_app;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

int main(int argc, char **argv)
{
    fw_options_t opt;
    fw_config_t cfg;
    fw_robot_t robot;
    app_transport_t tx;
    struct sigaction sa;
    int r, timing, can;
    uint32_t identity;

    r = fw_parse_options(argc, argv, &opt);
    if (r >= 0) return r;
    if (file_crc32(opt.robot_urdf, &identity) != 0) {
        fprintf(stderr, "exemplar-fw: --robot %s: cannot read the URDF (the robot identity is its CRC-32)\n",
                opt.robot_urdf);
        return 1;
    }
    robot.identity = identity;
    robot.joints = (uint16_t)opt.joints;
    fw_config_default(&cfg, &robot);
    cfg.period_ns = (int64_t)(1e9 / opt.rate_hz + 0.5);
    cfg.approach_ns = (int64_t)(opt.approach_s * 1e9 + 0.5);
    cfg.contact_ramp_ns = (int64_t)(opt.contact_ramp_s * 1e9 + 0.5);
    cfg.joint_stale_cycles = opt.joint_stale_cycles;

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    can = !strcmp(opt.transport, "can");
    timing = opt.lockstep ? APP_TIMING_LOCKSTEP : APP_TIMING_TIMER;
    /* SCHED_FIFO before the transport opens: LCM receives on a thread of its
     * own (created at subscribe), which inherits the policy only if it is set
     * first. With the receive thread left at normal priority, a real-time run
     * beside other load faulted joint_stale in 3 of 3 runs here while the
     * 1 kHz loop itself missed no deadline: the states waited in the socket. */
    if (!opt.lockstep && opt.realtime && clock_try_realtime()) timing = APP_TIMING_TIMER_FIFO;
    /* The CPU too before any thread starts (docs/realtime.md: on the simulator's CPU, a
     * vCPU the hypervisor pauses stops both sides at once instead of starving one). */
    if (opt.cpu >= 0 && clock_pin_cpu(opt.cpu) != 0) {
        fprintf(stderr, "exemplar-fw: --cpu %d: cannot run there (%s)\n", opt.cpu, strerror(errno));
        return 2;
    }
    memset(&tx, 0, sizeof tx);
    app_init(&g_app, &cfg, &tx, timing, opt.rate_hz);
    if (can ? can_transport_open(opt.can_ifs, &g_app, &tx, opt.lockstep, opt.can_step_timeout_s) != 0
            : lcm_transport_open(opt.lcm_url, &g_app, &tx) != 0)
        return 1;
    g_app.tx = tx;
    g_app.quiet = opt.quiet;
    g_app.stop = &g_stop;
    if (opt.plan_file && app_preload(&g_app, opt.plan_file) != 0) {
        if (can) can_transport_close();
        else lcm_transport_close();
        return 1;
    }
    if (!can) lcm_transport_subscribe();
    if (!opt.quiet)
        fprintf(stderr, "exemplar-fw: robot 0x%08x (%d joints), %s%s, %s at %g Hz%s\n", robot.identity, opt.joints,
                can ? "CAN FD on " : "LCM", can ? opt.can_ifs : "", opt.lockstep ? "lockstep" : "timer", opt.rate_hz,
                g_app.timing == APP_TIMING_TIMER_FIFO ? ", SCHED_FIFO" : "");
    app_publish_status(&g_app);
    r = opt.lockstep ? run_lockstep(&g_app, opt.rate_hz, opt.lockstep_timeout_s) : run_realtime(&g_app, opt.rate_hz);
    app_publish_status(&g_app);
    if (!opt.quiet) {
        fw_snapshot_t s;
        fw_get_snapshot(&g_app.fw, &s);
        fprintf(stderr, "exemplar-fw: stopped after %lld cycles (%lld overruns), state %d, faults 0x%x\n",
                (long long)s.cycles, (long long)g_app.stats.overruns, (int)s.state, s.fault_bits);
    }
    if (can) {
        if (!opt.quiet) can_transport_report();
        can_transport_close();
    } else {
        lcm_transport_close();
    }
    return r;
}
