/* CRC-32 (zlib polynomial), four bits at a time from a 16-entry table: small
 * enough for flash, about four times the bitwise loop of docs/plan-format.md. */
#include "exemplar_fw/plan_crc.h"

static const uint32_t k_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
    0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
    0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};

uint32_t plan_crc32_update(uint32_t crc, const uint8_t *p, size_t n)
{
    while (n--) {
        crc ^= *p++;
        crc = (crc >> 4) ^ k_nibble[crc & 15u];
        crc = (crc >> 4) ^ k_nibble[crc & 15u];
    }
    return crc;
}

uint32_t plan_crc32_final(uint32_t crc) { return crc ^ 0xFFFFFFFFu; }

uint32_t plan_crc32(const uint8_t *p, size_t n)
{
    return plan_crc32_final(plan_crc32_update(PLAN_CRC32_INIT, p, n));
}
