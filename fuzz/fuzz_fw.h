/* Shared by the firmware harnesses: the robot the firmware drives (humanoid.urdf's
 * CRC-32 as its identity, 17 joints, as exemplar-fw has it) and FZ_CHECK, an
 * invariant that stops the run (libFuzzer then keeps the input as a crash). */
#ifndef EXEMPLAR_FUZZ_FW_H
#define EXEMPLAR_FUZZ_FW_H

#include <stdio.h>
#include <stdlib.h>

#include "exemplar_fw/plan_crc.h"
#include "exemplar_fw/plan_table.h"

#define FZ_ROBOT_JOINTS 17

#define FZ_CHECK(cond)                                                                          \
    do {                                                                                        \
        if (!(cond)) {                                                                          \
            fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond);        \
            abort();                                                                            \
        }                                                                                       \
    } while (0)

static inline fw_robot_t fz_robot(void)
{
    static fw_robot_t robot;
    static int done;
    if (!done) {
        static uint8_t urdf[1u << 20];
        FILE *f = fopen(EXEMPLAR_FUZZ_URDF, "rb");
        size_t n;
        if (!f) {
            fprintf(stderr, "fuzz: cannot read %s\n", EXEMPLAR_FUZZ_URDF);
            abort();
        }
        n = fread(urdf, 1, sizeof urdf, f);
        fclose(f);
        robot.identity = plan_crc32(urdf, n);
        robot.joints = FZ_ROBOT_JOINTS;
        done = 1;
    }
    return robot;
}

#endif
