/* exemplar-fw-plan-check: the firmware core's verdict on plan table files,
 * without a transport. Each file is uploaded to the core chunk by chunk, as
 * exemplar-fw --plan and the LCM/CAN uploads do (fw_upload_chunk, which ends
 * in fw_plan_parse), and, as a cross-check, fw_plan_parse is run on the whole
 * file; the two must agree. Prints the reason name (docs/plan-format.md) of
 * each file; --expect checks a list of "FILE REASON" lines (the conformance
 * corpus's reasons.txt, tests/data/plan-conformance/). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exemplar_fw/plan_crc.h"
#include "exemplar_fw/plan_table.h"
#include "exemplar_fw/upload.h"

#define MAX_FILE_BYTES (16u * 1024u * 1024u)

static void usage(FILE *f)
{
    fprintf(f,
            "usage: exemplar-fw-plan-check [--robot URDF] [--joints N] [--buffer-bytes N] FILE...\n"
            "       exemplar-fw-plan-check [--robot URDF] [--joints N] --expect LIST\n"
            "\n"
            "The firmware core's verdict on plan tables (docs/plan-format.md): each FILE is\n"
            "uploaded to the core in 1024-byte chunks, as exemplar-fw --plan does, and also\n"
            "parsed whole; prints 'REASON FILE' per file (REASON: ok, bad_magic, ...).\n"
            "\n"
            "  --robot URDF        robot whose plans are accepted: identity = CRC-32 of the\n"
            "                      file (default %s)\n"
            "  --joints N          the robot's actuated joints, a count (default 17)\n"
            "  --buffer-bytes N    the plan buffer, bytes (default %u, exemplar-fw's)\n"
            "  --expect LIST       LIST has lines 'FILE REASON' (FILE relative to LIST's\n"
            "                      folder; '#' comments): check each, print a table\n"
            "  -h, --help          this text\n"
            "\n"
            "Exit: 0 every file ok (--expect: every reason as expected), 2 a file refused\n"
            "(--expect: 1 a reason not as expected), 1 a file unreadable or the upload\n"
            "and the whole-file parse disagree.\n",
            EXEMPLAR_FW_DEFAULT_URDF, (unsigned)FW_PLAN_BUFFER_BYTES);
}

static int read_file(const char *path, uint8_t **data, uint32_t *len)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf;
    size_t n;
    if (!f) return -1;
    buf = malloc(MAX_FILE_BYTES + 1u);
    if (!buf) {
        fclose(f);
        return -1;
    }
    n = fread(buf, 1, MAX_FILE_BYTES + 1u, f);
    if (ferror(f) || n > MAX_FILE_BYTES) {
        fclose(f);
        free(buf);
        return -1;
    }
    fclose(f);
    *data = buf;
    *len = (uint32_t)n;
    return 0;
}

/* The core's reason for `n` bytes; -1 when the upload and the whole-file parse disagree. */
static int verdict(const uint8_t *d, uint32_t n, const fw_robot_t *robot, uint32_t capacity, int *upload_reason,
                   int *parse_reason)
{
    static fw_upload_t up; /* holds a fw_plan_t: too big for the stack of small targets */
    static fw_plan_t plan;
    uint8_t *buf = malloc(capacity ? capacity : 1u);
    fw_chunk_t c;
    fw_ack_t a;
    uint32_t off = 0;
    int r;
    if (!buf) return -1;
    fw_upload_init(&up, buf, capacity);
    memset(&c, 0, sizeof c);
    c.upload_id = 1;
    c.total_size = (int32_t)n;
    c.plan_crc = n >= 4u ? fw_rd_u32(d + n - 4u) : 0u;
    do { /* a file of 0 bytes is one chunk of length 0 */
        c.offset = (int32_t)off;
        c.length = (int32_t)(n - off < FW_UPLOAD_CHUNK_MAX ? n - off : FW_UPLOAD_CHUNK_MAX);
        c.data = n ? d + off : NULL;
        a = fw_upload_chunk(&up, &c, robot);
        off += (uint32_t)c.length;
    } while (off < n && a.status == FW_UPLOAD_OK);
    *upload_reason = a.status == FW_UPLOAD_COMPLETE ? FW_PLAN_OK
                     : a.status == FW_UPLOAD_REFUSED ? a.reason
                                                     : FW_PLAN_SIZE_MISMATCH; /* never completed: too short */
    free(buf);
    /* The whole file; "total_size <= the buffer" is row 4 of the document (after magic, version). */
    r = fw_plan_parse(&plan, d, n, robot, NULL);
    if (n > capacity && r != FW_PLAN_BAD_MAGIC && r != FW_PLAN_UNSUPPORTED_VERSION) r = FW_PLAN_SIZE_MISMATCH;
    *parse_reason = r;
    return *upload_reason == r ? r : -1;
}

static int check_one(const char *path, const char *shown, const fw_robot_t *robot, uint32_t capacity, int *reason)
{
    uint8_t *d = NULL;
    uint32_t n = 0;
    int up = 0, whole = 0;
    if (read_file(path, &d, &n) != 0) {
        fprintf(stderr, "exemplar-fw-plan-check: %s: cannot read the file (or larger than %u bytes)\n", path,
                MAX_FILE_BYTES);
        return 1;
    }
    *reason = verdict(d, n, robot, capacity, &up, &whole);
    free(d);
    if (*reason < 0) {
        fprintf(stderr, "exemplar-fw-plan-check: %s: the upload says %s, the whole-file parse %s\n", shown,
                fw_plan_reason_name(up), fw_plan_reason_name(whole));
        return 1;
    }
    return 0;
}

static int run_expect(const char *list, const fw_robot_t *robot, uint32_t capacity)
{
    char line[1024], dir[1024], path[2304], name[1024], want[64];
    const char *slash = strrchr(list, '/');
    int total = 0, agree = 0, failed = 0;
    FILE *f = fopen(list, "r");
    if (!f) {
        fprintf(stderr, "exemplar-fw-plan-check: --expect %s: cannot read the file\n", list);
        return 1;
    }
    if (slash) {
        size_t k = (size_t)(slash - list);
        if (k >= sizeof dir) k = sizeof dir - 1u;
        memcpy(dir, list, k);
        dir[k] = '\0';
    } else {
        strcpy(dir, ".");
    }
    printf("%-48s %-22s %-22s\n", "file", "expected", "firmware");
    while (fgets(line, sizeof line, f)) {
        int got = 0;
        if (line[0] == '#' || line[0] == '\n') continue;
        if (sscanf(line, "%1023s %63s", name, want) != 2) {
            fprintf(stderr, "exemplar-fw-plan-check: --expect %s: bad line '%s' (want 'FILE REASON')\n", list, line);
            fclose(f);
            return 1;
        }
        snprintf(path, sizeof path, "%s/%s", dir, name);
        ++total;
        if (check_one(path, name, robot, capacity, &got) != 0) {
            ++failed;
            printf("%-48s %-22s %-22s MISMATCH\n", name, want, "(disagrees with itself)");
            continue;
        }
        if (!strcmp(want, fw_plan_reason_name(got))) {
            ++agree;
            printf("%-48s %-22s %-22s\n", name, want, fw_plan_reason_name(got));
        } else {
            ++failed;
            printf("%-48s %-22s %-22s MISMATCH\n", name, want, fw_plan_reason_name(got));
        }
    }
    fclose(f);
    printf("%d of %d files as expected\n", agree, total);
    return failed || total == 0 ? 1 : 0;
}

int main(int argc, char **argv)
{
    const char *urdf = EXEMPLAR_FW_DEFAULT_URDF, *expect = NULL;
    uint32_t capacity = FW_PLAN_BUFFER_BYTES, identity = 0;
    long joints = 17;
    fw_robot_t robot;
    int i, first = 0, refused = 0, broken = 0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *next = i + 1 < argc ? argv[i + 1] : NULL;
        char *end = NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--robot") && next) {
            urdf = argv[++i];
        } else if (!strcmp(a, "--joints") && next) {
            joints = strtol(argv[++i], &end, 10);
            if (*end || joints < 1 || joints > FW_MAX_JOINTS) {
                fprintf(stderr, "exemplar-fw-plan-check: --joints needs a count in [1, %d], got '%s'\n",
                        FW_MAX_JOINTS, argv[i]);
                return 2;
            }
        } else if (!strcmp(a, "--buffer-bytes") && next) {
            const long v = strtol(argv[++i], &end, 10);
            if (*end || v < 96 || v > (long)MAX_FILE_BYTES) {
                fprintf(stderr, "exemplar-fw-plan-check: --buffer-bytes needs a size in [96, %u], got '%s'\n",
                        MAX_FILE_BYTES, argv[i]);
                return 2;
            }
            capacity = (uint32_t)v;
        } else if (!strcmp(a, "--expect") && next) {
            expect = argv[++i];
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "exemplar-fw-plan-check: unknown or incomplete option '%s' (see --help)\n", a);
            return 2;
        } else {
            first = i;
            break;
        }
    }
    if (!expect && !first) {
        usage(stderr);
        return 2;
    }
    {
        uint8_t *u = NULL;
        uint32_t n = 0;
        if (read_file(urdf, &u, &n) != 0) {
            fprintf(stderr, "exemplar-fw-plan-check: --robot %s: cannot read the URDF (the robot identity is its "
                            "CRC-32)\n", urdf);
            return 2;
        }
        identity = plan_crc32(u, n);
        free(u);
    }
    robot.identity = identity;
    robot.joints = (uint16_t)joints;
    if (expect) return run_expect(expect, &robot, capacity);
    for (i = first; i < argc; ++i) {
        int r = 0;
        if (check_one(argv[i], argv[i], &robot, capacity, &r) != 0) {
            broken = 1;
            continue;
        }
        printf("%s %s\n", fw_plan_reason_name(r), argv[i]);
        if (r != FW_PLAN_OK) refused = 1;
    }
    return broken ? 1 : refused ? 2 : 0;
}
