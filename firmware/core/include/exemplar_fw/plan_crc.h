/* CRC-32 of the plan table (IEEE 802.3 / zlib): reflected 0xEDB88320, init and
 * final XOR 0xFFFFFFFF. Incremental: crc = plan_crc32_update(crc, p, n) from
 * PLAN_CRC32_INIT, then plan_crc32_final(crc). */
#ifndef EXEMPLAR_FW_PLAN_CRC_H
#define EXEMPLAR_FW_PLAN_CRC_H

#include <stddef.h>
#include <stdint.h>

#define PLAN_CRC32_INIT 0xFFFFFFFFu

uint32_t plan_crc32_update(uint32_t crc, const uint8_t *p, size_t n);
uint32_t plan_crc32_final(uint32_t crc);
uint32_t plan_crc32(const uint8_t *p, size_t n); /* the whole thing at once */

#endif
