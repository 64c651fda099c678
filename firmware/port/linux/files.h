/* Files the port reads at start: the robot's URDF (its CRC-32 is the robot
 * identity plans must carry) and an optional plan table to preload. */
#ifndef EXEMPLAR_FW_FILES_H
#define EXEMPLAR_FW_FILES_H

#include <stdint.h>

/* CRC-32 of the file's bytes into *crc; 0 on success, -1 (errno set) on failure. */
int file_crc32(const char *path, uint32_t *crc);
/* Reads the whole file into buf (capacity cap); 0 ok, -1 error, -2 too large. */
int file_read(const char *path, uint8_t *buf, uint32_t cap, uint32_t *len);

#endif
