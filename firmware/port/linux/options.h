/* Command line of exemplar-fw (see --help). */
#ifndef EXEMPLAR_FW_OPTIONS_H
#define EXEMPLAR_FW_OPTIONS_H

typedef struct {
    const char *transport;      /* "lcm" or "can" */
    const char *lcm_url;        /* NULL: LCM's default */
    const char *can_ifs;        /* --transport can: the five buses' interfaces, comma-separated */
    double can_step_timeout_s;  /* can lockstep: an incomplete step runs without a joint state after this */
    double rate_hz;             /* control rate, 1000 */
    int lockstep;               /* one step per joint state received */
    const char *plan_file;      /* preload and LOAD this plan */
    const char *robot_urdf;     /* the robot identity is the CRC-32 of this file */
    int joints;                 /* the robot's actuated joints */
    double approach_s;          /* ARMED: time to reach q(0) */
    double contact_ramp_s;      /* ARMED, then: the guarded close (row 0's contact forces ramp in) */
    int joint_stale_cycles;     /* cycles without a joint state that fault the loop (3) */
    double lockstep_timeout_s;  /* lockstep: no joint state this long while driving -> step on the timer */
    int realtime;               /* try SCHED_FIFO + mlockall */
    int cpu;                    /* >= 0: run every thread on this CPU (--cpu); -1: wherever */
    int quiet;
} fw_options_t;

/* Returns -1 to go on, else the exit code (0 after --help, 2 on a usage error). */
int fw_parse_options(int argc, char **argv, fw_options_t *o);

#endif
