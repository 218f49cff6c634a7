// fuzz-seeds: tests/data/*.amc tests/data/bad/*.amc motions/*.amc tests/data/retarget/*.amc
/*
 * fuzz_amc.c - the AMC reader against two skeletons (tests/data/tiny.asf,
 * which the malformed corpus is written for, and the bundled sample), and
 * its promises: a motion that reads writes back as the input byte for
 * byte; with allow_truncated a file that reads is the same motion, and a
 * cut file writes back as a prefix of the input; the index a solve reads
 * (amcik_amc_index_values_unkept) fails with the same message at the same
 * place, or has the same frames, whose window holds the same values; and
 * read in two parts, cut at a frame line from a place the input picks, it
 * is the index of one pass, with allow_truncated or not.
 */
#include "fuzz.h"
#include "amcik/pool.h"

#include <stdint.h>

static amcik_skeleton skeletons[2];
static amcik_pool *pool;   /* the two parts' second thread */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_load_skeleton(&skeletons[0], "tests/data/tiny.asf");
    fuzz_load_skeleton(&skeletons[1], "motions/sample.asf");
    amcik_error err;
    if (amcik_pool_new(&pool, 2, &err) != AMCIK_OK)
        abort();
    return 0;
}

/* The index of a copy of the input, in two parts cut after byte split_at
 * when not 0. */
static int index_copy(amcik_motion *ix, const amcik_skeleton *sk, const uint8_t *data, size_t size,
                      int allow_truncated, size_t split_at, amcik_error *err)
{
    char *text = malloc(size + 1);
    if (!text)
        abort();
    memcpy(text, data, size);
    text[size] = '\0';
    amcik_amc_read_options o = {NULL, NULL, allow_truncated, split_at ? pool : NULL, split_at};
    return amcik_amc_index_values_unkept(ix, sk, text, size, 0, "fuzz.amc", &o, 2, err);
}

/* One pass and two parts give the same index. */
static void check_split(const amcik_skeleton *sk, const uint8_t *data, size_t size, int allow_truncated)
{
    if (size < 2)
        return;
    size_t split_at = 1 + (data[0] | (size_t)data[size - 1] << 8) % (size - 1);
    amcik_motion a, b;
    amcik_error ea, eb;
    int ra = index_copy(&a, sk, data, size, allow_truncated, 0, &ea);
    int rb = index_copy(&b, sk, data, size, allow_truncated, split_at, &eb);
    FUZZ_REQUIRE(ra == rb, "two parts cut after byte %zu say %d where one pass says %d", split_at, rb, ra);
    if (ra != AMCIK_OK) {
        FUZZ_REQUIRE(strcmp(ea.msg, eb.msg) == 0 && ea.line == eb.line && ea.column == eb.column,
                     "two parts cut after byte %zu say %ld:%ld '%s' where one pass says %ld:%ld '%s'",
                     split_at, eb.line, eb.column, eb.msg, ea.line, ea.column, ea.msg);
        return;
    }
    long n = a.n_frames;
    FUZZ_REQUIRE(b.n_frames == n && a.header_len == b.header_len &&
                 (n == 0 || memcmp(a.frame_number, b.frame_number, (size_t)n * sizeof *a.frame_number) == 0) &&
                 memcmp(a.frame_off, b.frame_off, (size_t)(n + 1) * sizeof *a.frame_off) == 0,
                 "two parts cut after byte %zu have other frames", split_at);
    amcik_motion_release(&a);
    amcik_motion_release(&b);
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
    amcik_amc_read_options o = {NULL, NULL, allow_truncated, NULL, 0};
    return amcik_amc_parse_with(m, sk, text, size, "fuzz.amc", &o, err);
}

/* The index of the same input against what the parse gave (rc, err, m). */
static void check_index(const amcik_skeleton *sk, const uint8_t *data, size_t size, int rc,
                        const amcik_error *err, const amcik_motion *m)
{
    char *text = malloc(size + 1);
    if (!text)
        abort();
    memcpy(text, data, size);
    text[size] = '\0';
    amcik_motion ix;
    amcik_error e;
    int ri = amcik_amc_index_values_unkept(&ix, sk, text, size, 0, "fuzz.amc", NULL, 2, &e);
    FUZZ_REQUIRE(ri == rc, "the index says %d where the parse says %d", ri, rc);
    if (rc != AMCIK_OK) {
        FUZZ_REQUIRE(strcmp(e.msg, err->msg) == 0 && e.line == err->line && e.column == err->column,
                     "the index says %ld:%ld '%s' where the parse says %ld:%ld '%s'", e.line,
                     e.column, e.msg, err->line, err->column, err->msg);
        return;
    }
    FUZZ_REQUIRE(ix.n_frames == m->n_frames && ix.values == NULL, "the index has other frames");
    long n = m->n_frames;
    size_t nc = (size_t)sk->n_channels, nl = (size_t)m->n_lines;
    amcik_amc_window_reader r;
    amcik_motion w;
    amcik_motion_init(&w);
    w.frame_number = malloc((size_t)(n + 1) * sizeof *w.frame_number);
    w.frame_off = malloc((size_t)(n + 1) * sizeof *w.frame_off);
    w.line_off = malloc((size_t)(n + 1) * (nl + 1) * sizeof *w.line_off);
    w.line_bone = malloc((size_t)(n + 1) * (nl + 1) * sizeof *w.line_bone);
    double *values = malloc(((size_t)n + 1) * (nc + 1) * sizeof *values);
    if (!w.frame_number || !w.frame_off || !w.line_off || !w.line_bone || !values ||
        amcik_amc_window_reader_init(&r, &ix, sk, &e) != AMCIK_OK)
        abort();
    w.values = values;
    FUZZ_REQUIRE(amcik_amc_read_window(&r, 0, n, &w) == AMCIK_OK && w.n_frames == n,
                 "the index's window does not read");
    FUZZ_REQUIRE(n == 0 || memcmp(values, m->values, (size_t)n * nc * sizeof *values) == 0,
                 "the index's window has other values");
    amcik_amc_window_reader_release(&r);
    free(w.frame_number);
    free(w.frame_off);
    free(w.line_off);
    free(w.line_bone);
    free(values);
    amcik_motion_release(&ix);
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
        check_index(sk, data, size, rc, &err, &m);
        check_split(sk, data, size, 0);
        check_split(sk, data, size, 1);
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
