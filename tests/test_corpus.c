/*
 * test_corpus.c - the malformed-input corpus in tests/data/bad.
 *
 * tests/data/bad/EXPECTED has one row per file: FILE, the skeleton an AMC
 * file is read against ("-" for an ASF file), and the exact
 * amcik_error_format() output, whose path is "tests/data/bad/FILE": the test
 * runs from the top of the tree ($AMCIK_TOP) so that paths in messages are
 * relative.  Every row must fail with AMCIK_E_DATA and that message, and
 * every file in the folder must have a row.  Then the same readers are run
 * on every truncation and on single-byte mutations of the small fixtures:
 * whatever the bytes, a clean AMCIK_OK or AMCIK_E_DATA, never a crash (the
 * suite runs under ASan/UBSan), and a motion that reads is written back
 * byte for byte.
 */
#include "helpers.h"

#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/io.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define BAD_DIR "tests/data/bad"

static int setup(void **state)
{
    (void)state;
    const char *top = getenv("AMCIK_TOP");
    if (top && *top && chdir(top) != 0)
        return -1;
    return 0;
}

static int check_row(const char *file, const char *skel, const char *want)
{
    char path[512], got[1024];
    snprintf(path, sizeof path, BAD_DIR "/%.400s", file);
    amcik_error err;
    amcik_error_clear(&err);
    int rc;
    if (strcmp(skel, "-") == 0) {
        amcik_skeleton sk;
        rc = amcik_asf_load(&sk, path, NULL, NULL, &err);
        if (rc == AMCIK_OK)
            amcik_skeleton_release(&sk);
    } else {
        amcik_skeleton sk;
        amcik_motion m;
        if (amcik_asf_load(&sk, skel, NULL, NULL, &err) != AMCIK_OK) {
            print_error("%s: its skeleton %s does not load: %s\n", file, skel, err.msg);
            return 0;
        }
        rc = amcik_amc_load(&m, &sk, path, &err);
        if (rc == AMCIK_OK)
            amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
    amcik_error_format(&err, got, sizeof got);
    if (rc != AMCIK_E_DATA || err.code != AMCIK_E_DATA || strcmp(got, want) != 0) {
        print_error("%s: status %d\n   got: %s\n  want: %s\n", file, rc, got, want);
        return 0;
    }
    if (err.line < 1 || err.column < 1) {
        print_error("%s: no line and column\n", file);
        return 0;
    }
    return 1;
}

static void test_expected_table(void **state)
{
    (void)state;
    FILE *fp = fopen(BAD_DIR "/EXPECTED", "r");
    assert_non_null(fp);
    char line[2048];
    char (*names)[128] = calloc(256, sizeof *names);
    assert_non_null(names);
    int rows = 0, bad = 0;
    while (fgets(line, sizeof line, fp)) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '#' || line[0] == '\0')
            continue;
        char *tab1 = strchr(line, '\t'), *tab2 = tab1 ? strchr(tab1 + 1, '\t') : NULL;
        if (!tab2) {
            print_error("EXPECTED: malformed row '%s'\n", line);
            bad++;
            continue;
        }
        *tab1 = *tab2 = '\0';
        if (rows < 256)
            snprintf(names[rows], sizeof names[rows], "%.127s", line);
        rows++;
        bad += !check_row(line, tab1 + 1, tab2 + 1);
    }
    fclose(fp);
    /* Every file in the folder is in the table. */
    bad += amcik_test_unlisted(BAD_DIR, names, rows);
    free(names);
    print_message("%d malformed files checked\n", rows);
    assert_int_equal(bad, 0);
    assert_true(rows >= 30);
}

static void expect_asf_error(const char *text, size_t len, long line, long col, const char *msg)
{
    amcik_skeleton sk;
    amcik_error err;
    assert_int_equal(amcik_asf_parse(&sk, text, len, "m.asf", NULL, NULL, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, msg);
    assert_int_equal(err.line, line);
    assert_int_equal(err.column, col);
    assert_int_equal(sk.n_bones, 0);   /* released on failure */
    assert_null(sk.bones);
}

static void expect_amc_error(const amcik_skeleton *sk, const char *text, size_t len, long line,
                             long col, const char *msg)
{
    char *copy = malloc(len + 1);
    assert_non_null(copy);
    memcpy(copy, text, len);
    copy[len] = '\0';
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_amc_parse(&m, sk, copy, len, "m.amc", &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, msg);
    assert_int_equal(err.line, line);
    assert_int_equal(err.column, col);
    assert_null(m.text);   /* taken, and freed with the rest */
    assert_null(m.values);
    assert_int_equal(m.n_frames, 0);
}

/* NUL bytes cannot live in the text table; they are tested here. */
static void test_nul_bytes(void **state)
{
    (void)state;
    static const char asf[] = ":root\n  order TX\0TY\n";
    expect_asf_error(asf, sizeof asf - 1, 2, 11, "unexpected NUL byte");
    amcik_skeleton sk;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("tiny.asf"), NULL, NULL, &err), AMCIK_OK);
    static const char in_value[] = "1\nroot 1 2 3 4 5 6\nleg 1 2\0 3\nfoot 1 2\n";
    expect_amc_error(&sk, in_value, sizeof in_value - 1, 3, 8, "unexpected NUL byte");
    static const char in_name[] = "1\nroot 1 2 3 4 5 6\nl\0g 1 2 3\nfoot 1 2\n";
    expect_amc_error(&sk, in_name, sizeof in_name - 1, 3, 2, "unexpected NUL byte");
    static const char alone[] = "1\n\0\n";
    expect_amc_error(&sk, alone, sizeof alone - 1, 2, 1, "unexpected NUL byte");
    amcik_skeleton_release(&sk);
}

static void test_misc_errors(void **state)
{
    (void)state;
    static const char empty[] = "";
    expect_asf_error(empty, 0, 1, 1, "missing ':root' section");
    static const char no_eol[] = ":root\n:bonedata\n begin\n name a";
    expect_asf_error(no_eol, sizeof no_eol - 1, 4, 8,
                     "unexpected end of file: expected 'end' for the 'begin' on line 3");
    static const char dup_root_key[] = ":root\n axis XYZ\n axis ZYX\n";
    expect_asf_error(dup_root_key, sizeof dup_root_key - 1, 3, 2, "duplicate 'axis' (first on line 2)");
    static const char trailing[] = ":root\n position 1 2 3 4\n";
    expect_asf_error(trailing, sizeof trailing - 1, 2, 17,
                     "expected end of line after 'position', found '4'");
    static const char too_many[] =
        ":root\n:bonedata\n begin\n name a\n dof rx\n limits (1 2) (1 2) (1 2) (1 2) (1 2) (1 2) (1 2) (1 2)\n";
    expect_asf_error(too_many, sizeof too_many - 1, 6, 52, "too many limits (at most 7 pairs)");

    /* A name is data, never a format: '%' in it must come out as it is. */
    static const char pct_asf[] =
        ":root\n order TX\n:bonedata\n begin\n name x%s%n\n direction 1 0 0\n length 1\n"
        " dof rx\n end\n:hierarchy\n begin\n root x%s%n\n end\n";
    amcik_skeleton pct;
    amcik_error err;
    assert_int_equal(amcik_asf_parse(&pct, pct_asf, sizeof pct_asf - 1, "p.asf", NULL, NULL, &err),
                     AMCIK_OK);
    static const char pct_amc[] = "1\nroot 0\nx%s%n abc\n";
    expect_amc_error(&pct, pct_amc, sizeof pct_amc - 1, 3, 7,
                     "expected a number for bone 'x%s%n', found 'abc'");
    static const char pct_amc2[] = "1\nroot 0\nx%s%n 1 2\n";
    expect_amc_error(&pct, pct_amc2, sizeof pct_amc2 - 1, 3, 9,
                     "bone 'x%s%n' has 2 values but its dof lists 1");
    amcik_skeleton_release(&pct);

    amcik_skeleton sk;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("tiny.asf"), NULL, NULL, &err), AMCIK_OK);
    static const char no_line_end[] = "1\nroot 1 2 3 4 5 6\nleg 1 2 3";
    expect_amc_error(&sk, no_line_end, sizeof no_line_end - 1, 3, 10,
                     "file ends inside frame 1: truncated? (no line for bone 'foot')");
    amcik_motion m;
    assert_int_equal(amcik_amc_load(&m, &sk, amcik_test_data("no-such.amc"), &err), AMCIK_E_IO);
    assert_null(m.text);

    /* A motion written against another skeleton is refused, not garbled. */
    amcik_skeleton other;
    assert_int_equal(amcik_asf_load(&other, amcik_test_data("odd.asf"), NULL, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_load(&m, &sk, amcik_test_data("tiny.amc"), &err), AMCIK_OK);
    FILE *fp = fopen("/dev/null", "w");
    assert_non_null(fp);
    assert_int_equal(amcik_amc_write(&m, &other, fp, 0, &err), AMCIK_E_ARG);
    fclose(fp);
    amcik_motion_release(&m);
    amcik_skeleton_release(&other);
    amcik_skeleton_release(&sk);
}

/* Every prefix and many one-byte changes of the fixtures: no crash, a clean
 * status, and exact write-back of whatever reads. */
static void test_mutations(void **state)
{
    (void)state;
    static const char subst[] = {'\0', ' ', '\t', '\n', '\r', 'x', '(', '-', '9', '.', ':', '#', 'e'};
    size_t alen, mlen;
    char *asf = amcik_test_slurp(amcik_test_data("tiny.asf"), &alen);
    char *amc = amcik_test_slurp(amcik_test_data("tiny.amc"), &mlen);
    amcik_skeleton good;
    amcik_error err;
    assert_int_equal(amcik_asf_parse(&good, asf, alen, "t.asf", NULL, NULL, &err), AMCIK_OK);
    char *buf = malloc(alen > mlen ? alen + 1 : mlen + 1);
    assert_non_null(buf);
    long ok = 0, failed = 0;
    for (size_t pos = 0; pos <= alen; pos++) {
        for (size_t s = 0; s <= sizeof subst; s++) {
            size_t len = alen;
            memcpy(buf, asf, alen);
            if (s == sizeof subst)
                len = pos;   /* truncation */
            else if (pos < alen)
                buf[pos] = subst[s];
            else
                continue;
            amcik_skeleton sk;
            int rc = amcik_asf_parse(&sk, buf, len, "t.asf", NULL, NULL, &err);
            assert_true(rc == AMCIK_OK || rc == AMCIK_E_DATA);
            if (rc == AMCIK_E_DATA)
                assert_true(err.line >= 1 && err.column >= 1);
            rc == AMCIK_OK ? ok++ : failed++;
            amcik_skeleton_release(&sk);
        }
    }
    for (size_t pos = 0; pos <= mlen; pos++) {
        for (size_t s = 0; s <= sizeof subst; s++) {
            size_t len = mlen;
            char *text = malloc(mlen + 1);
            assert_non_null(text);
            memcpy(text, amc, mlen + 1);
            if (s == sizeof subst) {
                len = pos;
                text[len] = '\0';
            } else if (pos < mlen) {
                text[pos] = subst[s];
            } else {
                free(text);
                continue;
            }
            memcpy(buf, text, len);
            amcik_motion m;
            int rc = amcik_amc_parse(&m, &good, text, len, "t.amc", &err);
            assert_true(rc == AMCIK_OK || rc == AMCIK_E_DATA);
            if (rc == AMCIK_OK) {
                char *out = NULL;
                size_t outlen;
                FILE *fp = open_memstream(&out, &outlen);
                assert_non_null(fp);
                assert_int_equal(amcik_amc_write(&m, &good, fp, 0, &err), AMCIK_OK);
                fclose(fp);
                assert_int_equal(outlen, len);
                assert_memory_equal(out, buf, len);
                free(out);
                ok++;
            } else {
                assert_true(err.line >= 1 && err.column >= 1);
                failed++;
            }
            amcik_motion_release(&m);
        }
    }
    print_message("mutations: %ld read, %ld refused\n", ok, failed);
    free(buf);
    free(asf);
    free(amc);
    amcik_skeleton_release(&good);
}

/* The reader's limits: a regular file larger than the limit is refused
 * before it is read, a stream as soon as it passes it; compressed files are
 * named with the command that decompresses them. */
static void test_read_limits(void **state)
{
    (void)state;
    char dir[] = "/tmp/amcik-corpus-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[64], fifo[64];
    snprintf(path, sizeof path, "%s/big.amc", dir);
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    for (int i = 0; i < 1000; i++)
        fputc('a', fp);
    assert_int_equal(fclose(fp), 0);
    char *data;
    size_t len;
    amcik_error err;
    assert_int_equal(amcik_read_file_max(path, 1000, &data, &len, &err), AMCIK_OK);
    assert_int_equal(len, 1000);
    free(data);
    assert_int_equal(amcik_read_file_max(path, 999, &data, &len, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "input is larger than 999 bytes (the most amcik reads)");
    assert_null(data);
    /* A stream that does not end: a child writes until the reader stops. */
    assert_int_equal(mkfifo(fifo, 0600), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        FILE *w = fopen(fifo, "wb");
        char block[4096];
        memset(block, 'a', sizeof block);
        while (w && fwrite(block, 1, sizeof block, w) == sizeof block)
            ;
        _exit(0);
    }
    assert_int_equal(amcik_read_file_max(fifo, 100000, &data, &len, &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "input is larger than 100000 bytes (the most amcik reads)");
    assert_string_equal(err.path, fifo);
    waitpid(pid, NULL, 0);   /* the writer ends on SIGPIPE or EPIPE */
    static const struct {
        const char *bytes, *what;
    } magic[] = {
        {"\x1f\x8b\x08\x00\x00\x00\x00\x00", "looks gzip-compressed, not text (decompress it first: gunzip -c "},
        {"BZh91AY&SY", "looks bzip2-compressed, not text (decompress it first: bunzip2 -c "},
        {"\xfd" "7zXZ", "looks xz-compressed, not text (decompress it first: unxz -c "},
        {"\x28\xb5\x2f\xfd\x04", "looks zstd-compressed, not text (decompress it first: unzstd -c "},
        {"PK\x03\x04\x14", "looks like a zip archive, not text (decompress it first: unzip -p "},
    };
    for (size_t i = 0; i < sizeof magic / sizeof magic[0]; i++) {
        fp = fopen(path, "wb");
        assert_non_null(fp);
        fwrite(magic[i].bytes, 1, strlen(magic[i].bytes) + 1, fp);
        assert_int_equal(fclose(fp), 0);
        char want[256];
        snprintf(want, sizeof want, "%s%s | amcik ... -)", magic[i].what, path);
        assert_int_equal(amcik_read_file(path, &data, &len, &err), AMCIK_E_DATA);
        assert_string_equal(err.msg, want);
        assert_int_equal(err.line, 0);
    }
    unlink(path);
    unlink(fifo);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_expected_table),
        cmocka_unit_test(test_nul_bytes),
        cmocka_unit_test(test_misc_errors),
        cmocka_unit_test(test_mutations),
        cmocka_unit_test(test_read_limits),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
