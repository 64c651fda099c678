/* Writes plan tables (docs/plan-format.md) in the standard layout from values
 * given in SI units, for the firmware's unit tests and benchmark: small
 * hand-computed plans with exactly representable values, and bit-level edits
 * of a table followed by a fresh CRC. Not part of the core. */
#ifndef EXEMPLAR_FW_PLAN_BUILDER_H
#define EXEMPLAR_FW_PLAN_BUILDER_H

#include <stdint.h>

#include "exemplar_fw/fw_limits.h"

/* Standard layout column of each quantity (J joints). */
#define PB_Q(J, j) (j)
#define PB_QD(J, j) ((J) + (j))
#define PB_TAU_ID(J, j) (2 * (J) + (j))
#define PB_TAU_CONTACT(J, j) (3 * (J) + (j))
#define PB_BOX_THETA(J) (4 * (J))
#define PB_BOX_THETAD(J) (4 * (J) + 1)
#define PB_HAND_FORCE(J, i) (4 * (J) + 2 + (i))
#define PB_BOX_TORQUE(J) (4 * (J) + 8)
#define PB_RATIO(J, h) (4 * (J) + 9 + (h))
#define PB_CONTACT(J, h) (4 * (J) + 11 + (h))
#define PB_CHANNELS(J) (4 * (J) + 13)

typedef struct {
    int joints;
    uint32_t samples;
    uint32_t period_us;
    uint32_t identity;
    const char *robot_name;
    float box_kp, box_kd;
    float lower[FW_MAX_JOINTS], upper[FW_MAX_JOINTS], velocity[FW_MAX_JOINTS], effort[FW_MAX_JOINTS];
    float kp[FW_MAX_JOINTS], kd[FW_MAX_JOINTS];
    float scale; /* the quantisation step of every channel but contact_active (offset 0) */
} pb_spec_t;

/* A spec with J joints, N samples at 100 Hz, limits +-3 rad, +-10 rad/s,
 * effort 100 N m, kp 100, kd 10, box gains 20 and 4, scale 2^-10. */
void pb_spec_default(pb_spec_t *s, int joints, uint32_t samples, uint32_t identity);

/* Bytes of a table of this spec. */
uint32_t pb_size(const pb_spec_t *s);

/* Writes the table: values[k * PB_CHANNELS(J) + c] is channel c of sample k in
 * SI units (raw = round-half-away(value / scale)). Returns the size, or 0 if
 * cap is too small. */
uint32_t pb_write(const pb_spec_t *s, const float *values, uint8_t *out, uint32_t cap);

/* Recomputes the CRC (the last 4 bytes) after an edit. */
void pb_fix_crc(uint8_t *table, uint32_t size);

void pb_put_u16(uint8_t *p, uint16_t v);
void pb_put_u32(uint8_t *p, uint32_t v);
void pb_put_f32(uint8_t *p, float v);

#endif
