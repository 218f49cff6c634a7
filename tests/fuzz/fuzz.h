/*
 * fuzz.h - what the libFuzzer harnesses share (tests/fuzz/fuzz_NAME.c).
 *
 * A harness is one file: LLVMFuzzerTestOneInput() and a first-line comment
 * "fuzz-seeds: GLOB ..." naming its seed files relative to the top of the
 * tree (tests/fuzz/run.sh copies them into the corpus).  The harnesses run
 * from the top of the tree, so fixtures are read by relative path.  A
 * contract break found by a harness (a round trip that does not hold, an
 * error record without a message) is an abort(): libFuzzer then keeps the
 * input as a crash.
 */
#ifndef AMCIK_FUZZ_H
#define AMCIK_FUZZ_H

#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/io.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_REQUIRE(cond, ...)                                                       \
    do {                                                                              \
        if (!(cond)) {                                                                \
            fprintf(stderr, "fuzz: contract broken at %s:%d: ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                                             \
            fputc('\n', stderr);                                                      \
            abort();                                                                  \
        }                                                                             \
    } while (0)

/* A fixture the harness cannot run without. */
static inline void fuzz_load_skeleton(amcik_skeleton *sk, const char *path)
{
    amcik_error err;
    if (amcik_asf_load(sk, path, NULL, NULL, &err) != AMCIK_OK) {
        fprintf(stderr, "fuzz: cannot load %s (run from the top of the tree): %s\n", path, err.msg);
        exit(2);
    }
}

/* The first n frames of a motion file, as a motion read from text. */
static inline void fuzz_load_clip(amcik_motion *m, const amcik_skeleton *sk, const char *path,
                                  long n)
{
    amcik_error err;
    char *text;
    size_t len;
    if (amcik_read_file(path, &text, &len, &err) != AMCIK_OK) {
        fprintf(stderr, "fuzz: cannot read %s: %s\n", path, err.msg);
        exit(2);
    }
    char key[32];
    snprintf(key, sizeof key, "\n%ld\n", n + 1);
    char *cut = strstr(text, key);
    if (cut) {
        len = (size_t)(cut - text) + 1;
        text[len] = '\0';
    }
    if (amcik_amc_parse(m, sk, text, len, path, &err) != AMCIK_OK) {
        fprintf(stderr, "fuzz: cannot parse %s: %s\n", path, err.msg);
        exit(2);
    }
}

/* A failed call leaves a complete error record; a reader's data errors
 * say where (fuzz_check_error); later steps may name only a file. */
static inline void fuzz_check_failure(int rc, const amcik_error *err)
{
    FUZZ_REQUIRE(rc == AMCIK_E_DATA || rc == AMCIK_E_NOMEM || rc == AMCIK_E_ARG,
                 "unexpected status %d", rc);
    FUZZ_REQUIRE(err->code == rc, "status %d but the record says %d", rc, err->code);
    FUZZ_REQUIRE(err->msg[0] != '\0', "an error without a message");
}

static inline void fuzz_check_error(int rc, const amcik_error *err)
{
    FUZZ_REQUIRE(rc == AMCIK_E_DATA || rc == AMCIK_E_NOMEM || rc == AMCIK_E_ARG,
                 "unexpected status %d", rc);
    FUZZ_REQUIRE(err->code == rc, "status %d but the record says %d", rc, err->code);
    FUZZ_REQUIRE(err->msg[0] != '\0', "an error without a message");
    FUZZ_REQUIRE(rc != AMCIK_E_DATA || err->line >= 1, "a data error without a line: %s", err->msg);
}

/* What a stream wrote, as a new buffer. */
typedef struct fuzz_buf {
    char *data;
    size_t len;
    FILE *fp;
} fuzz_buf;

static inline void fuzz_buf_open(fuzz_buf *b)
{
    b->data = NULL;
    b->len = 0;
    b->fp = open_memstream(&b->data, &b->len);
    if (!b->fp)
        abort();
}

static inline void fuzz_buf_close(fuzz_buf *b)
{
    if (fclose(b->fp) != 0)
        abort();
    b->fp = NULL;
}

#endif
