/* exemplar-fw's command line: defaults, parsing, --help. */
#include "options.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef EXEMPLAR_FW_DEFAULT_URDF
#define EXEMPLAR_FW_DEFAULT_URDF "data/robot/humanoid.urdf"
#endif
#ifndef EXEMPLAR_FW_ROBOT_JOINTS
#define EXEMPLAR_FW_ROBOT_JOINTS 17
#endif

static void usage(FILE *f)
{
    fprintf(f,
            "usage: exemplar-fw --transport lcm [--lcm-url URL] [--rate-hz 1000] [--lockstep] [--plan FILE]\n"
            "       exemplar-fw --transport can [--can-if IF0,IF1,IF2,IF3,IF4] [--rate-hz 1000] [--lockstep] ...\n"
            "\n"
            "The Exemplar servo loop (Fig 11) on Linux: the portable C99 core with an LCM\n"
            "or a SocketCAN (CAN FD) transport, on its own absolute-time timer (SCHED_FIFO\n"
            "when allowed) or in lockstep with a simulator. Channels and messages:\n"
            "lcmtypes/README.md, can/README.md; states, faults, control law: firmware/README.md.\n"
            "\n"
            "  --transport T           lcm or can\n"
            "  --lcm-url URL           LCM provider URL (default: LCM's, or $LCM_DEFAULT_URL)\n"
            "  --can-if LIST           the five CAN FD interfaces in the DBC's bus order (torso,\n"
            "                          r_shoulder, r_forearm, l_shoulder, l_forearm)\n"
            "                          (default vcan0,vcan1,vcan2,vcan3,vcan4)\n"
            "  --can-step-timeout-s S  can lockstep: a step whose FEEDBACK frames stay\n"
            "                          incomplete this long (s) runs without a joint state\n"
            "                          (default 0.05)\n"
            "  --rate-hz HZ            control rate in Hz (default 1000)\n"
            "  --lockstep              one control step per joint_state_t received (can: per\n"
            "                          complete set of FEEDBACK frames), answered with the\n"
            "                          joint_command_t (can: SERVO frames) of the same step\n"
            "  --plan FILE             load this plan table at start (state LOADED)\n"
            "  --robot URDF            robot whose plans are accepted: identity = CRC-32 of the\n"
            "                          file (default %s)\n"
            "  --joints N              the robot's actuated joints, a count (default %d)\n"
            "  --approach-s S          ARMED: seconds to move to the plan's first pose (default 1)\n"
            "  --contact-ramp-s S      ARMED, then: seconds over which the first contact forces ramp in (default 0.3)\n"
            "  --joint-stale-cycles N  cycles in a row without a joint state that fault the\n"
            "                          loop, a count (default 3)\n"
            "  --lockstep-timeout-s S  lockstep: without a joint state for S seconds while\n"
            "                          driving, step on the timer (faults follow) (default 0.5)\n"
            "  --cpu N                 run every thread on CPU N (sched_setaffinity), e.g. the\n"
            "                          simulator's CPU in real time (docs/realtime.md) (default: any)\n"
            "  --no-realtime           do not try SCHED_FIFO / mlockall\n"
            "  --quiet                 no progress lines on stderr\n"
            "  -h, --help              this text\n",
            EXEMPLAR_FW_DEFAULT_URDF, EXEMPLAR_FW_ROBOT_JOINTS);
}

static int number(const char *name, const char *s, double lo, double hi, double *out)
{
    char *end = NULL;
    const double v = s ? strtod(s, &end) : 0.0;
    if (!s || end == s || *end != '\0' || !(v >= lo && v <= hi)) {
        fprintf(stderr, "exemplar-fw: %s needs a number in [%g, %g], got '%s'\n", name, lo, hi, s ? s : "");
        return 0;
    }
    *out = v;
    return 1;
}

int fw_parse_options(int argc, char **argv, fw_options_t *o)
{
    int i;
    double v;
    memset(o, 0, sizeof *o);
    o->transport = NULL;
    o->rate_hz = 1000.0;
    o->robot_urdf = EXEMPLAR_FW_DEFAULT_URDF;
    o->joints = EXEMPLAR_FW_ROBOT_JOINTS;
    o->approach_s = 1.0;
    o->contact_ramp_s = 0.3;
    o->joint_stale_cycles = 3;
    o->lockstep_timeout_s = 0.5;
    o->can_ifs = "vcan0,vcan1,vcan2,vcan3,vcan4";
    o->can_step_timeout_s = 0.05;
    o->realtime = 1;
    o->cpu = -1;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *next = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--transport") && next) {
            o->transport = argv[++i];
        } else if (!strcmp(a, "--lcm-url") && next) {
            o->lcm_url = argv[++i];
        } else if (!strcmp(a, "--can-if") && next) {
            o->can_ifs = argv[++i];
        } else if (!strcmp(a, "--can-step-timeout-s")) {
            if (!number(a, next, 0.0001, 60.0, &o->can_step_timeout_s)) return 2;
            ++i;
        } else if (!strcmp(a, "--rate-hz")) {
            if (!number(a, next, 1.0, 20000.0, &o->rate_hz)) return 2;
            ++i;
        } else if (!strcmp(a, "--lockstep")) {
            o->lockstep = 1;
        } else if (!strcmp(a, "--plan") && next) {
            o->plan_file = argv[++i];
        } else if (!strcmp(a, "--robot") && next) {
            o->robot_urdf = argv[++i];
        } else if (!strcmp(a, "--joints")) {
            if (!number(a, next, 1.0, 24.0, &v)) return 2;
            o->joints = (int)v;
            ++i;
        } else if (!strcmp(a, "--approach-s")) {
            if (!number(a, next, 0.0, 60.0, &o->approach_s)) return 2;
            ++i;
        } else if (!strcmp(a, "--contact-ramp-s")) {
            if (!number(a, next, 0.0, 10.0, &o->contact_ramp_s)) return 2;
            ++i;
        } else if (!strcmp(a, "--joint-stale-cycles")) {
            if (!number(a, next, 1.0, 1000.0, &v)) return 2;
            o->joint_stale_cycles = (int)v;
            ++i;
        } else if (!strcmp(a, "--lockstep-timeout-s")) {
            if (!number(a, next, 0.001, 3600.0, &o->lockstep_timeout_s)) return 2;
            ++i;
        } else if (!strcmp(a, "--cpu")) {
            if (!number(a, next, 0.0, 4095.0, &v)) return 2;
            o->cpu = (int)v;
            ++i;
        } else if (!strcmp(a, "--no-realtime")) {
            o->realtime = 0;
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
        } else {
            fprintf(stderr, "exemplar-fw: unknown or incomplete option '%s' (see --help)\n", a);
            return 2;
        }
    }
    if (!o->transport) {
        fprintf(stderr, "exemplar-fw: --transport is required (lcm or can; see --help)\n");
        return 2;
    }
    if (strcmp(o->transport, "lcm") != 0 && strcmp(o->transport, "can") != 0) {
        fprintf(stderr, "exemplar-fw: unknown transport '%s' (lcm or can)\n", o->transport);
        return 2;
    }
    if (!strcmp(o->transport, "can") && o->joints != EXEMPLAR_FW_ROBOT_JOINTS) {
        fprintf(stderr, "exemplar-fw: --transport can: the bus layout has %d joints, not %d\n",
                EXEMPLAR_FW_ROBOT_JOINTS, o->joints);
        return 2;
    }
    return -1;
}
