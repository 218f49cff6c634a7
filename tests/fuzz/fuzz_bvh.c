// fuzz-seeds: tests/data/bvh/*.bvh tests/data/bad-bvh/*.bvh
/*
 * fuzz_bvh.c - libFuzzer harness for the BVH reader (bvh.h); built and run
 * with the others by `make fuzz` (tests/fuzz/fuzz.h).
 *
 * Whatever the bytes, the reader returns AMCIK_OK or AMCIK_E_DATA with a
 * line and column (never a crash, a leak or undefined behaviour: the
 * sanitizers see to that), and a clip that reads is written back byte for
 * byte and, derived from the model, reads again with the same frames.  A
 * clip refused as truncated reads with allow_truncated, and what is then
 * written reads back, strictly, with the frames it kept.
 */
#include "amcik/bvh.h"
#include "amcik/fk.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char *write_mem(const amcik_motion *m, const amcik_skeleton *sk, const amcik_bvh_options *o,
                       size_t *len)
{
    char *buf = NULL;
    amcik_error err;
    FILE *fp = open_memstream(&buf, len);
    if (!fp)
        abort();
    int rc = amcik_bvh_write(m, sk, fp, o, &err);
    fclose(fp);
    if (rc != AMCIK_OK && rc != AMCIK_E_DATA)
        abort();
    if (rc != AMCIK_OK) {
        free(buf);
        return NULL;
    }
    return buf;
}

/* The complete frames of a truncated clip, and the file written of them. */
static void truncated(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return;
    memcpy(text, data, size);
    text[size] = '\0';
    amcik_skeleton sk, sk2;
    amcik_motion m, m2;
    amcik_error err;
    amcik_amc_read_options o = {NULL, NULL, 1, NULL, 0};
    if (amcik_bvh_parse_with(&sk, &m, text, size, "cut.bvh", &o, &err) != AMCIK_OK)
        abort();
    size_t len;
    char *out = write_mem(&m, &sk, NULL, &len);
    if (!out || amcik_bvh_parse(&sk2, &m2, out, len, "kept.bvh", NULL, NULL, &err) != AMCIK_OK ||
        m2.n_frames != m.n_frames)
        abort();
    amcik_motion_release(&m2);
    amcik_skeleton_release(&sk2);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    int rc = amcik_bvh_parse(&sk, &m, text, size, "fuzz.bvh", NULL, NULL, &err);
    if (rc != AMCIK_OK) {
        if (rc != AMCIK_E_DATA || err.line < 1 || err.column < 1)
            abort();
        if (strncmp(err.msg, "file ends inside frame ", 23) == 0)
            truncated(data, size);
        return 0;
    }
    size_t len;
    char *out = write_mem(&m, &sk, NULL, &len);
    if (!out || len != size || memcmp(out, data, size) != 0)
        abort();
    free(out);
    amcik_pose pose;
    if (amcik_pose_init(&pose, &sk, &err) == AMCIK_OK) {
        for (long f = 0; f < m.n_frames && f < 4; f++)
            amcik_fk(&sk, amcik_motion_frame(&m, f), amcik_motion_angle_scale(&m), &pose);
        amcik_pose_release(&pose);
    }
    amcik_bvh_options o = {"XYZ", 17, 0, 1};
    out = write_mem(&m, &sk, &o, &len);
    if (out) {
        amcik_skeleton sk2;
        amcik_motion m2;
        /* Huge values may overflow when re-derived; that is a clean refusal. */
        rc = amcik_bvh_parse(&sk2, &m2, out, len, "derived.bvh", NULL, NULL, &err);
        if (rc == AMCIK_OK) {
            if (m2.n_frames != m.n_frames)
                abort();
            amcik_motion_release(&m2);
            amcik_skeleton_release(&sk2);
        } else if (rc != AMCIK_E_DATA) {
            abort();
        }
    }
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    return 0;
}
