/* The plan table parser (docs/plan-format.md): validates a whole table in the
 * document's order, stops at the first failure with its reason code, and on
 * success indexes the channels the controller needs (the standard layout's).
 * The table bytes are not copied: fw_plan_t points into them. */
#ifndef EXEMPLAR_FW_PLAN_TABLE_H
#define EXEMPLAR_FW_PLAN_TABLE_H

#include <stdint.h>

#include "exemplar_fw/fw_codes.h"
#include "exemplar_fw/fw_limits.h"

/* The robot this firmware drives. */
typedef struct {
    uint32_t identity; /* CRC-32 of its URDF file's bytes */
    uint16_t joints;   /* actuated joints, 1..FW_MAX_JOINTS */
} fw_robot_t;

typedef struct {
    float lower, upper; /* rad */
    float velocity;     /* rad/s, limit on |qd| */
    float effort;       /* N m, limit on |tau| */
    float kp, kd;       /* joint PD gains of the table */
} fw_joint_record_t;

/* Slots: the channels the controller reads, in a fixed order. */
#define FW_SLOT_Q(j)           (j)
#define FW_SLOT_QD(j)          (FW_MAX_JOINTS + (j))
#define FW_SLOT_TAU_ID(j)      (2 * FW_MAX_JOINTS + (j))
#define FW_SLOT_TAU_CONTACT(j) (3 * FW_MAX_JOINTS + (j))
#define FW_SLOT_BOX_THETA      (4 * FW_MAX_JOINTS)
#define FW_SLOT_BOX_THETAD     (4 * FW_MAX_JOINTS + 1)
#define FW_SLOT_HAND_FORCE(i)  (4 * FW_MAX_JOINTS + 2 + (i)) /* i = h*3 + axis < 6 */
#define FW_SLOT_BOX_TORQUE     (4 * FW_MAX_JOINTS + 8)
#define FW_SLOT_RATIO(h)       (4 * FW_MAX_JOINTS + 9 + (h))
#define FW_SLOT_CONTACT(h)     (4 * FW_MAX_JOINTS + 11 + (h))
#define FW_SLOTS               (4 * FW_MAX_JOINTS + 13)

typedef struct {
    uint16_t column; /* channel (column) in the table */
    float scale;     /* value = offset + scale * raw */
    float offset;
} fw_slot_t;

typedef struct {
    const uint8_t *bytes; /* the validated table; NULL: no plan */
    uint32_t total_size;
    uint32_t crc;         /* its CRC-32 (the last 4 bytes) */
    uint32_t identity;
    uint32_t period_us;
    uint32_t sample_count;
    uint32_t header_size;
    uint32_t row_bytes;
    uint16_t joint_count;
    uint16_t channel_count;
    float box_kp, box_kd;
    fw_joint_record_t joint[FW_MAX_JOINTS];
    fw_slot_t slot[FW_SLOTS]; /* slots of joints >= joint_count are unused */
} fw_plan_t;

/* Validates `length` bytes at `bytes` (4-byte alignment not required) for
 * `robot`. prefix_crc: the CRC-32 of bytes [0, length-4) when the caller has
 * already computed it (the upload does, chunk by chunk), else NULL. On
 * FW_PLAN_OK fills *out; otherwise *out is cleared (out->bytes == NULL). */
fw_plan_reason_t fw_plan_parse(fw_plan_t *out, const uint8_t *bytes, uint32_t length,
                               const fw_robot_t *robot, const uint32_t *prefix_crc);

/* Rows 2-3 of the document's validation (magic, format version) on the first
 * `available` bytes of a table, for a caller that has only its start (the
 * upload's first chunk): FW_PLAN_BAD_MAGIC, FW_PLAN_UNSUPPORTED_VERSION, or
 * FW_PLAN_OK when both are right or fewer than 6 bytes are given. */
fw_plan_reason_t fw_plan_check_start(const uint8_t *bytes, uint32_t available);

/* "ok", "bad_magic", ... as in the document; "unknown" otherwise. */
const char *fw_plan_reason_name(int reason);

/* Little-endian field access (any alignment, any host byte order). */
uint16_t fw_rd_u16(const uint8_t *p);
uint32_t fw_rd_u32(const uint8_t *p);
int16_t fw_rd_i16(const uint8_t *p);
float fw_rd_f32(const uint8_t *p);

#endif
