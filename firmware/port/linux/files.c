/* Reading the URDF (robot identity) and a plan table file. */
#include "files.h"

#include <stdio.h>

#include "exemplar_fw/plan_crc.h"

int file_crc32(const char *path, uint32_t *crc)
{
    uint8_t chunk[4096];
    size_t n;
    uint32_t c = PLAN_CRC32_INIT;
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    while ((n = fread(chunk, 1, sizeof chunk, f)) > 0) c = plan_crc32_update(c, chunk, n);
    if (ferror(f)) {
        fclose(f);
        return -1;
    }
    fclose(f);
    *crc = plan_crc32_final(c);
    return 0;
}

int file_read(const char *path, uint8_t *buf, uint32_t cap, uint32_t *len)
{
    size_t n;
    int extra;
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    n = fread(buf, 1, cap, f);
    extra = fgetc(f);
    if (ferror(f)) {
        fclose(f);
        return -1;
    }
    fclose(f);
    if (extra != EOF) return -2;
    *len = (uint32_t)n;
    return 0;
}
