// fuzz-seeds: tests/data/*.amc tests/data/bad/*.amc motions/*.amc tests/data/retarget/*.amc
/*
 * fuzz_amc.c - the AMC reader against two skeletons (tests/data/tiny.asf,
 * which the malformed corpus is written for, and the bundled sample), and
 * its promises: a motion that reads writes back as the input byte for
 * byte; with allow_truncated a file that reads is the same motion, and a
 * cut file writes back as a prefix of the input.
 */
#include "fuzz.h"

#include <stdint.h>

static amcik_skeleton skeletons[2];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_load_skeleton(&skeletons[0], "tests/data/tiny.asf");
    fuzz_load_skeleton(&skeletons[1], "motions/sample.asf");
    return 0;
}

/* Parses a NUL-terminated copy of the input (the reader's contract). */
static int parse(amcik_motion *m, const amcik_skeleton *sk, const uint8_t *data, size_t size,
                 int allow_truncated, amcik_error *err)
{
    char *text = malloc(size + 1);
    if (!text)
        abort();
    memcpy(text, data, size);
    text[size] = '\0';
    amcik_amc_read_options o = {NULL, NULL, allow_truncated};
    return amcik_amc_parse_with(m, sk, text, size, "fuzz.amc", &o, err);
}

static void write_back(const amcik_motion *m, const amcik_skeleton *sk, fuzz_buf *out)
{
    amcik_error err;
    fuzz_buf_open(out);
    int rc = amcik_amc_write(m, sk, out->fp, 0, &err);
    FUZZ_REQUIRE(rc == AMCIK_OK, "the writer failed: %s", err.msg);
    fuzz_buf_close(out);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (int s = 0; s < 2; s++) {
        const amcik_skeleton *sk = &skeletons[s];
        amcik_motion m, t;
        amcik_error err;
        fuzz_buf w;
        int rc = parse(&m, sk, data, size, 0, &err);
        if (rc != AMCIK_OK) {
            fuzz_check_error(rc, &err);
            FUZZ_REQUIRE(m.text == NULL && m.values == NULL && m.n_frames == 0,
                         "a failed parse left data");
        }
        int rt = parse(&t, sk, data, size, 1, &err);
        if (rc == AMCIK_OK) {
            write_back(&m, sk, &w);
            FUZZ_REQUIRE(w.len == size && memcmp(w.data, data, size) == 0,
                         "an unchanged motion does not write back byte for byte");
            free(w.data);
            FUZZ_REQUIRE(rt == AMCIK_OK && t.n_frames == m.n_frames,
                         "allow_truncated changed a complete motion");
        }
        if (rt != AMCIK_OK) {
            fuzz_check_error(rt, &err);
        } else {
            write_back(&t, sk, &w);
            FUZZ_REQUIRE(w.len <= size && memcmp(w.data, data, w.len) == 0,
                         "a truncated motion does not write back as a prefix of its file");
            free(w.data);
        }
        amcik_motion_release(&m);
        amcik_motion_release(&t);
    }
    return 0;
}
