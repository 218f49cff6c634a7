/*
 * test_output.c - the output set: commit and abort, nothing visible before
 * the commit, existing files untouched on failure, devices and FIFOs and
 * stdout, the same path twice, outputs over inputs, the first write error's
 * reason, the mkstemp fallback and its signal-safe cleanup, a pending
 * signal stopping the commit.  Every test works in its own scratch folder
 * and checks what is left in it, byte for byte.
 */
#include "helpers.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "amcik/output.h"

static char dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/amcik-test-output.XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *e;
    char p[600];
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    closedir(d);
    rmdir(dir);
    return 0;
}

static const char *at(const char *name)
{
    static char bufs[4][600];
    static int k;
    char *b = bufs[k++ % 4];
    snprintf(b, 600, "%s/%s", dir, name);
    return b;
}

/* The names in the scratch folder, sorted, joined by spaces. */
static const char *listing(void)
{
    static char out[2048];
    char names[32][256];
    int n = 0;
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d)) != NULL && n < 32)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    closedir(d);
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char t[256];
            memcpy(t, names[j], sizeof t);
            memcpy(names[j], names[j - 1], sizeof t);
            memcpy(names[j - 1], t, sizeof t);
        }
    out[0] = '\0';
    for (int i = 0; i < n; i++) {
        if (i)
            strcat(out, " ");
        strcat(out, names[i]);
    }
    return out;
}

static void put(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    assert_int_equal(fclose(fp), 0);
}

static void assert_content(const char *path, const char *want)
{
    size_t len;
    char *got = amcik_test_slurp(path, &len);
    assert_string_equal(got, want);
    free(got);
}

static void test_commit_puts_every_file_in_place(void **state)
{
    (void)state;
    amcik_outset set;
    amcik_error err;
    FILE *a, *b;
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("a.amc"), &a, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--stats", at("b.csv"), &b, &err), AMCIK_OK);
    fputs("motion\n", a);
    fputs("stats\n", b);
    /* O_TMPFILE: nothing in the folder before the commit, not even a temporary. */
    assert_string_equal(listing(), "");
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_OK);
    assert_string_equal(listing(), "a.amc b.csv");
    assert_content(at("a.amc"), "motion\n");
    assert_content(at("b.csv"), "stats\n");
    struct stat st;
    assert_int_equal(stat(at("a.amc"), &st), 0);
    mode_t mask = umask(0);
    umask(mask);
    assert_int_equal(st.st_mode & 07777, 0666 & ~mask);
    amcik_outset_abort(&set);   /* harmless after a commit */
    assert_string_equal(listing(), "a.amc b.csv");
}

static void test_abort_leaves_existing_file(void **state)
{
    (void)state;
    for (unsigned flags = 0; flags <= AMCIK_OUTSET_NAMED_TEMPS; flags += AMCIK_OUTSET_NAMED_TEMPS) {
        put(at("keep.amc"), "old\n");
        amcik_outset set;
        amcik_error err;
        FILE *fp;
        amcik_outset_init(&set, NULL, flags);
        assert_int_equal(amcik_outset_add(&set, "-o", at("keep.amc"), &fp, &err), AMCIK_OK);
        fputs("new and longer\n", fp);
        amcik_outset_abort(&set);
        assert_string_equal(listing(), "keep.amc");
        assert_content(at("keep.amc"), "old\n");
        amcik_outset_abort(&set);
    }
}

static void test_replaced_file_keeps_its_mode(void **state)
{
    (void)state;
    put(at("x.csv"), "old\n");
    chmod(at("x.csv"), 0640);
    struct stat before, after;
    assert_int_equal(stat(at("x.csv"), &before), 0);
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("x.csv"), &fp, &err), AMCIK_OK);
    fputs("new\n", fp);
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_OK);
    assert_int_equal(stat(at("x.csv"), &after), 0);
    assert_int_equal(after.st_mode & 07777, 0640);
    /* Replaced, not rewritten: a reader holding the old file keeps it whole. */
    assert_true(after.st_ino != before.st_ino);
    assert_content(at("x.csv"), "new\n");
}

static void test_named_temps_fallback(void **state)
{
    (void)state;
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, AMCIK_OUTSET_NAMED_TEMPS);
    assert_int_equal(amcik_outset_add(&set, "-o", at("walk.amc"), &fp, &err), AMCIK_OK);
    fputs("x\n", fp);
    const char *l = listing();
    assert_int_equal(strncmp(l, ".walk.amc.", 10), 0);
    assert_int_equal(strlen(l), strlen(".walk.amc.XXXXXX"));
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_OK);
    assert_string_equal(listing(), "walk.amc");
    assert_content(at("walk.amc"), "x\n");
}

static void test_device_failure_aborts_files(void **state)
{
    (void)state;
    if (access("/dev/full", W_OK) != 0)
        skip();
    put(at("keep.csv"), "old\n");
    amcik_outset set;
    amcik_error err;
    FILE *a, *b, *c;
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("new.amc"), &a, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--stats", at("keep.csv"), &b, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--summary", "/dev/full", &c, &err), AMCIK_OK);
    assert_int_equal(set.out[2].kind, AMCIK_OUTPUT_STREAM);
    fputs("motion\n", a);
    fputs("new stats\n", b);
    fputs("{}\n", c);
    /* Staged in tmpdir: the check finds nothing wrong yet. */
    assert_int_equal(amcik_outset_check(&set, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_E_IO);
    char msg[512];
    amcik_error_format(&err, msg, sizeof msg);
    assert_string_equal(msg, "/dev/full: write error: No space left on device");
    assert_int_equal(set.broken_pipe, 0);
    assert_string_equal(listing(), "keep.csv");
    assert_content(at("keep.csv"), "old\n");
}

static void test_fifo_output(void **state)
{
    (void)state;
    assert_int_equal(mkfifo(at("fifo"), 0600), 0);
    pid_t reader = fork();
    assert_true(reader >= 0);
    if (reader == 0) {
        /* The child copies what comes through the FIFO into a file. */
        int in = open(at("fifo"), O_RDONLY);
        int out = open(at("got"), O_WRONLY | O_CREAT | O_TRUNC, 0600);
        char buf[4096];
        ssize_t n;
        while ((n = read(in, buf, sizeof buf)) > 0)
            if (write(out, buf, (size_t)n) != n)
                _exit(1);
        _exit(n == 0 && close(out) == 0 ? 0 : 1);
    }
    amcik_outset set;
    amcik_error err;
    FILE *a, *f;
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("a.amc"), &a, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--stats", at("fifo"), &f, &err), AMCIK_OK);
    for (int i = 0; i < 20000; i++)
        fprintf(f, "row %d\n", i);
    fputs("motion\n", a);
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_OK);
    int status;
    assert_int_equal(waitpid(reader, &status, 0), reader);
    assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    size_t len;
    char *got = amcik_test_slurp(at("got"), &len);
    assert_int_equal(strncmp(got, "row 0\nrow 1\n", 12), 0);
    assert_int_equal(strcmp(got + len - 10, "row 19999\n"), 0);
    free(got);
    assert_string_equal(listing(), "a.amc fifo got");
    struct stat st;
    assert_int_equal(stat(at("fifo"), &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
}

/* Runs body in a child with stdout on fd; returns the child's exit status. */
static int in_child_with_stdout(int fd, int (*body)(void))
{
    fflush(stdout);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        dup2(fd, STDOUT_FILENO);
        _exit(body());
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static int stdout_body(void)
{
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, 0);
    if (amcik_outset_add(&set, "-o", "-", &fp, &err) != AMCIK_OK)
        return 10;
    if (set.out[0].kind != AMCIK_OUTPUT_STDOUT)
        return 11;
    fputs("to stdout\n", fp);
    return amcik_outset_commit(&set, &err) == AMCIK_OK ? 0 : 12;
}

static void test_stdout_output(void **state)
{
    (void)state;
    int fd = open(at("captured"), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_true(fd >= 0);
    assert_int_equal(in_child_with_stdout(fd, stdout_body), 0);
    close(fd);
    assert_content(at("captured"), "to stdout\n");
}

static int broken_pipe_body(void)
{
    signal(SIGPIPE, SIG_IGN);
    amcik_outset set;
    amcik_error err;
    FILE *out, *file;
    amcik_outset_init(&set, NULL, 0);
    if (amcik_outset_add(&set, "-o", "-", &out, &err) != AMCIK_OK ||
        amcik_outset_add(&set, "--stats", at("s.csv"), &file, &err) != AMCIK_OK)
        return 10;
    fputs("lost\n", out);
    fputs("stats\n", file);
    if (amcik_outset_commit(&set, &err) != AMCIK_E_IO)
        return 11;
    if (!set.broken_pipe || strcmp(err.path, "standard output") != 0 ||
        strcmp(err.msg, "write error: Broken pipe") != 0)
        return 12;
    return access(at("s.csv"), F_OK) == 0 ? 13 : 0;
}

static void test_broken_pipe(void **state)
{
    (void)state;
    int p[2];
    assert_int_equal(pipe(p), 0);
    close(p[0]);
    assert_int_equal(in_child_with_stdout(p[1], broken_pipe_body), 0);
    close(p[1]);
    assert_string_equal(listing(), "");
}

static void test_same_output_twice(void **state)
{
    (void)state;
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("a.amc"), &fp, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--stats", at("a.amc"), &fp, &err), AMCIK_E_ARG);
    char want[700];
    snprintf(want, sizeof want, "'%s' is given for both -o and --stats", at("a.amc"));
    assert_string_equal(err.msg, want);
    assert_null(fp);
    /* Another spelling of the same (new) file. */
    char other[600];
    snprintf(other, sizeof other, "%s/./../%s/a.amc", dir, strrchr(dir, '/') + 1);
    assert_int_equal(amcik_outset_add(&set, "--summary", other, &fp, &err), AMCIK_E_ARG);
    snprintf(want, sizeof want, "-o '%s' and --summary '%s' are the same file", at("a.amc"), other);
    assert_string_equal(err.msg, want);
    /* Standard output twice. */
    assert_int_equal(amcik_outset_add(&set, "--stats", "-", &fp, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--summary", "-", &fp, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "'-' (standard output) is given for both --stats and --summary");
    /* The null device can take several outputs. */
    assert_int_equal(amcik_outset_add(&set, "--contacts", "/dev/null", &fp, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--summary", "/dev/null", &fp, &err), AMCIK_OK);
    amcik_outset_abort(&set);
    assert_string_equal(listing(), "");

    /* An existing file under two names (a hard link): the same file. */
    put(at("b.amc"), "old\n");
    assert_int_equal(link(at("b.amc"), at("c.amc")), 0);
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("b.amc"), &fp, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_add(&set, "--stats", at("c.amc"), &fp, &err), AMCIK_E_ARG);
    amcik_outset_abort(&set);
    assert_content(at("b.amc"), "old\n");
}

static void test_inputs(void **state)
{
    (void)state;
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    put(at("in.amc"), "input\n");
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_input(&set, "-s", "-", &err), AMCIK_OK);
    assert_int_equal(amcik_outset_input(&set, "-m", "-", &err), AMCIK_E_ARG);
    assert_string_equal(err.msg,
                        "'-' (standard input) is given for both -s and -m; it can be read only once");
    assert_int_equal(amcik_outset_input(&set, "-m", at("in.amc"), &err), AMCIK_OK);
    assert_int_equal(amcik_outset_input(&set, "-c", at("in.amc"), &err), AMCIK_OK); /* a file reads twice */
    assert_int_equal(amcik_outset_input(&set, "-c", at("none.yaml"), &err), AMCIK_OK);
    assert_int_equal(amcik_outset_input(&set, "-x", NULL, &err), AMCIK_OK);
    /* An output over an input, whatever the spelling. */
    char other[600];
    snprintf(other, sizeof other, "%s//in.amc", dir);
    assert_int_equal(amcik_outset_add(&set, "-o", other, &fp, &err), AMCIK_E_ARG);
    char want[700];
    snprintf(want, sizeof want, "-o: refusing to write over the input -m '%s'", at("in.amc"));
    assert_string_equal(err.msg, want);
    /* ... and an input registered after the output. */
    assert_int_equal(amcik_outset_add(&set, "-o", at("out.amc"), &fp, &err), AMCIK_OK);
    fputs("x", fp);
    amcik_outset_commit(&set, &err);
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("out.amc"), &fp, &err), AMCIK_OK);
    assert_int_equal(amcik_outset_input(&set, "--to", at("out.amc"), &err), AMCIK_E_ARG);
    snprintf(want, sizeof want, "-o: refusing to write over the input --to '%s'", at("out.amc"));
    assert_string_equal(err.msg, want);
    amcik_outset_abort(&set);
    assert_content(at("in.amc"), "input\n");
    assert_content(at("out.amc"), "x");

    /* The same FIFO as two inputs: a stream reads once. */
    assert_int_equal(mkfifo(at("pipe"), 0600), 0);
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_input(&set, "A", at("pipe"), &err), AMCIK_OK);
    assert_int_equal(amcik_outset_input(&set, "B", at("pipe"), &err), AMCIK_E_ARG);
    snprintf(want, sizeof want, "A '%s' and B '%s' are the same stream; it can be read only once",
             at("pipe"), at("pipe"));
    assert_string_equal(err.msg, want);
    amcik_outset_abort(&set);
}

static void test_paths_that_cannot_be_written(void **state)
{
    (void)state;
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    char msg[700], want[700];
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("no/such/x.amc"), &fp, &err), AMCIK_E_IO);
    amcik_error_format(&err, msg, sizeof msg);
    snprintf(want, sizeof want, "%s: cannot create output: No such file or directory",
             at("no/such/x.amc"));
    assert_string_equal(msg, want);
    assert_int_equal(amcik_outset_add(&set, "-o", dir, &fp, &err), AMCIK_E_IO);
    assert_string_equal(err.msg, "cannot create output: Is a directory");
    assert_int_equal(amcik_outset_add(&set, "-o", at("sub/"), &fp, &err), AMCIK_E_IO);
    assert_string_equal(err.msg, "cannot create output: Is a directory");
    if (geteuid() != 0) {
        put(at("ro.amc"), "old\n");
        chmod(at("ro.amc"), 0444);
        assert_int_equal(amcik_outset_add(&set, "-o", at("ro.amc"), &fp, &err), AMCIK_E_IO);
        assert_string_equal(err.msg, "cannot create output: Permission denied");
        assert_content(at("ro.amc"), "old\n");
    }
    assert_int_equal(set.n_out, 0);
    /* Streams are staged in tmpdir: a missing one fails at once. */
    amcik_outset_init(&set, "/nonexistent-amcik-dir", 0);
    assert_int_equal(amcik_outset_add(&set, "-o", "-", &fp, &err), AMCIK_E_IO);
    amcik_error_format(&err, msg, sizeof msg);
    assert_string_equal(msg, "standard output: cannot stage output in /nonexistent-amcik-dir: "
                             "No such file or directory");
    /* Room for AMCIK_OUTSET_MAX outputs, no more. */
    amcik_outset_init(&set, NULL, 0);
    for (int i = 0; i < AMCIK_OUTSET_MAX; i++) {
        char name[32];
        snprintf(name, sizeof name, "o%02d", i);
        assert_int_equal(amcik_outset_add(&set, "-o", at(name), &fp, &err), AMCIK_OK);
    }
    assert_int_equal(amcik_outset_add(&set, "-o", at("one-more"), &fp, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "more than 16 outputs");
    amcik_outset_abort(&set);
    assert_string_equal(listing(), geteuid() != 0 ? "ro.amc" : "");
    unlink(at("ro.amc"));
}

static void test_symlink_written_through(void **state)
{
    (void)state;
    put(at("target.amc"), "old\n");
    assert_int_equal(symlink("target.amc", at("link.amc")), 0);
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, 0);
    assert_int_equal(amcik_outset_add(&set, "-o", at("link.amc"), &fp, &err), AMCIK_OK);
    fputs("new\n", fp);
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_OK);
    struct stat st;
    assert_int_equal(lstat(at("link.amc"), &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_content(at("target.amc"), "new\n");
    assert_string_equal(listing(), "link.amc target.amc");
}

/* The first write error's errno, however late stdio reports it: a file
 * size limit makes writes fail with EFBIG. */
static int fsize_body(void)
{
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit rl = {4096, 4096};
    if (setrlimit(RLIMIT_FSIZE, &rl) != 0)
        return 10;
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, 0);
    if (amcik_outset_add(&set, "-o", at("big.amc"), &fp, &err) != AMCIK_OK)
        return 11;
    for (int i = 0; i < 100000; i++)
        fputs("0123456789\n", fp);
    if (amcik_outset_check(&set, &err) != AMCIK_E_IO)
        return 12;
    char msg[700], want[700];
    amcik_error_format(&err, msg, sizeof msg);
    snprintf(want, sizeof want, "%s: write error: File too large", at("big.amc"));
    if (strcmp(msg, want) != 0)
        return 13;
    if (amcik_outset_commit(&set, &err) != AMCIK_E_IO)
        return 14;
    return access(at("big.amc"), F_OK) == 0 ? 15 : 0;
}

static void test_first_write_error_reason(void **state)
{
    (void)state;
    assert_int_equal(in_child_with_stdout(STDOUT_FILENO, fsize_body), 0);
    assert_string_equal(listing(), "");
}

/* A signal handler as a CLI has one: clean up, then die of the signal. */
static amcik_outset *handler_set;

static void on_term(int sig)
{
    amcik_outset_cleanup(handler_set);
    signal(sig, SIG_DFL);
    raise(sig);
}

static int signal_body(void)
{
    static amcik_outset set;
    amcik_error err;
    FILE *a, *b;
    handler_set = &set;
    signal(SIGTERM, on_term);
    amcik_outset_init(&set, NULL, AMCIK_OUTSET_NAMED_TEMPS);
    if (amcik_outset_add(&set, "-o", at("a.amc"), &a, &err) != AMCIK_OK ||
        amcik_outset_add(&set, "--stats", at("keep.csv"), &b, &err) != AMCIK_OK)
        return 10;
    fputs("partial", a);
    fflush(a);
    raise(SIGTERM);
    return 11;
}

static void test_cleanup_from_signal_handler(void **state)
{
    (void)state;
    put(at("keep.csv"), "old\n");
    assert_int_equal(in_child_with_stdout(STDOUT_FILENO, signal_body), 128 + SIGTERM);
    assert_string_equal(listing(), "keep.csv");
    assert_content(at("keep.csv"), "old\n");
}

static void test_pending_signal_stops_commit(void **state)
{
    (void)state;
    put(at("keep.amc"), "old\n");
    sigset_t term, old;
    sigemptyset(&term);
    sigaddset(&term, SIGTERM);
    sigprocmask(SIG_BLOCK, &term, &old);
    amcik_outset set;
    amcik_error err;
    FILE *fp;
    amcik_outset_init(&set, NULL, AMCIK_OUTSET_NAMED_TEMPS);
    assert_int_equal(amcik_outset_add(&set, "-o", at("keep.amc"), &fp, &err), AMCIK_OK);
    fputs("new\n", fp);
    raise(SIGTERM);
    assert_int_equal(amcik_outset_commit(&set, &err), AMCIK_E_IO);
    assert_string_equal(err.msg, "interrupted by a signal");
    struct timespec zero = {0, 0};
    assert_int_equal(sigtimedwait(&term, NULL, &zero), SIGTERM);
    sigprocmask(SIG_SETMASK, &old, NULL);
    assert_string_equal(listing(), "keep.amc");
    assert_content(at("keep.amc"), "old\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_commit_puts_every_file_in_place, setup, teardown),
        cmocka_unit_test_setup_teardown(test_abort_leaves_existing_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_replaced_file_keeps_its_mode, setup, teardown),
        cmocka_unit_test_setup_teardown(test_named_temps_fallback, setup, teardown),
        cmocka_unit_test_setup_teardown(test_device_failure_aborts_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fifo_output, setup, teardown),
        cmocka_unit_test_setup_teardown(test_stdout_output, setup, teardown),
        cmocka_unit_test_setup_teardown(test_broken_pipe, setup, teardown),
        cmocka_unit_test_setup_teardown(test_same_output_twice, setup, teardown),
        cmocka_unit_test_setup_teardown(test_inputs, setup, teardown),
        cmocka_unit_test_setup_teardown(test_paths_that_cannot_be_written, setup, teardown),
        cmocka_unit_test_setup_teardown(test_symlink_written_through, setup, teardown),
        cmocka_unit_test_setup_teardown(test_first_write_error_reason, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cleanup_from_signal_handler, setup, teardown),
        cmocka_unit_test_setup_teardown(test_pending_signal_stops_commit, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
