/*
 * main.c - amcik's entry point: global options and the subcommand table
 * (after git's). Each subcommand lives in its own cmd_NAME.c and returns an
 * exit status; only the CLI prints or exits.  Before any command runs, the
 * standard descriptors are made safe, the signal handlers installed and
 * malloc told not to trim its heap (keep_heap()).
 */
#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

static const cli_cmd *const commands[] = {
    &cli_cmd_info, &cli_cmd_fk, &cli_cmd_cat, &cli_cmd_check, &cli_cmd_solve, &cli_cmd_diff,
    &cli_cmd_contacts, &cli_cmd_asf, &cli_cmd_convert, &cli_cmd_edit, &cli_cmd_report,
    &cli_cmd_plot,
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

const cli_cmd *cli_find(const char *name)
{
    for (size_t i = 0; i < N_COMMANDS; i++)
        if (strcmp(commands[i]->name, name) == 0)
            return commands[i];
    return NULL;
}

static void print_help(FILE *fp)
{
    fprintf(fp,
            "Usage: amcik COMMAND [OPTIONS] [ARGS]\n"
            "       amcik --help | --version | help COMMAND\n"
            "\n"
            "Batch motion processing for Acclaim ASF/AMC motion capture: forward and\n"
            "inverse kinematics over every frame, driven by a YAML constraint script.\n"
            "\n"
            "Commands:\n");
    for (size_t i = 0; i < N_COMMANDS; i++)
        fprintf(fp, "  %-9s %s\n", commands[i]->name, commands[i]->summary);
    fprintf(fp,
            "\n"
            "Every input may be '-' (stdin), every output '-' (stdout, the default).\n"
            "Every command takes -q (--quiet: no warnings or remarks) and -h (--help).\n"
            "Exit status: 0 success, 1 differences found (diff), 2 usage error,\n"
            "3 bad input data, 4 I/O error, 5 unsolved frames (solve --strict),\n"
            "128+N ended by signal N.\n"
            "See amcik(1) and amcik-script(5).\n");
}

/* What goes to stdout here goes through an output set too, so that a full
 * disk or a closed pipe is reported (or ends the run) as for any output. */
static int print_text(void (*print)(FILE *fp), const char *text)
{
    amcik_outset set;
    FILE *fp;
    cli_outputs_begin(&set);
    int rc = cli_output(NULL, &set, "stdout", "-", &fp);
    if (!rc && print)
        print(fp);
    else if (!rc)
        fputs(text, fp);
    return cli_outputs_end(&set, rc);
}

static void print_version(FILE *fp)
{
    fprintf(fp, "amcik %s\n", AMCIK_VERSION);
}

static int unknown_command(const char *name)
{
    const char *names[N_COMMANDS + 1];
    for (size_t i = 0; i < N_COMMANDS; i++)
        names[i] = commands[i]->name;
    names[N_COMMANDS] = "help";
    const char *near = amcik_nearest_of(name, names, N_COMMANDS + 1);
    if (near)
        fprintf(stderr, "amcik: unknown command '%s' (did you mean '%s'?); see 'amcik --help'\n",
                name, near);
    else
        fprintf(stderr, "amcik: unknown command '%s'; see 'amcik --help'\n", name);
    return EXIT_USAGE;
}

static int help_command(int argc, char **argv)
{
    if (argc < 2)
        return print_text(print_help, NULL);
    const cli_cmd *c = cli_find(argv[1]);
    if (!c)
        return unknown_command(argv[1]);
    return print_text(NULL, c->usage);
}

/* A standard descriptor that is closed would be taken by the next open(),
 * and a staged output written to it would land in the wrong place: each is
 * opened on /dev/null the wrong way round, so that using it fails (EBADF)
 * and is reported, as coreutils' stdopen does. */
static void keep_std_fds(void)
{
    for (int fd = 0; fd <= 2; fd++)
        if (fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
            int got = open("/dev/null", fd == 0 ? O_WRONLY : O_RDONLY);
            if (got >= 0 && got != fd) {
                dup2(got, fd);
                close(got);
            }
        }
}

/* A command frees its buffers as it ends, a few milliseconds before the
 * process exits, and glibc's malloc gave the top of its heap back to the
 * kernel on those frees (brk), which the exit would have done anyway: a
 * traced solve of acrobatics spent 0.4-0.9 ms more in its last steps that
 * way, and the whole process 0.5-0.9 ms more (68.9 against 68.0 ms on one
 * thread, 42.7 against 42.2 ms on two, medians of 25 rounds in turn).
 * Setting the threshold also fixes malloc's mmap threshold at 128 KiB;
 * the large buffers are bigmem.c's mappings anyway, and the page faults
 * did not change. */
static void keep_heap(void)
{
#if defined(__GLIBC__) && defined(M_TRIM_THRESHOLD)
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
#endif
}

int main(int argc, char **argv)
{
    keep_std_fds();
    keep_heap();
    cli_signals_install();
    if (argc < 2) {
        print_help(stderr);
        return EXIT_USAGE;
    }
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0)
        return print_text(print_help, NULL);
    if (strcmp(name, "--version") == 0)
        return print_text(print_version, NULL);
    if (strcmp(name, "help") == 0)
        return help_command(argc - 1, argv + 1);
    const cli_cmd *c = cli_find(name);
    if (!c) {
        if (name[0] == '-' && name[1]) {
            static const char *const globals[] = {"help", "version"};
            const char *near = amcik_nearest_of(name + (name[1] == '-' ? 2 : 1), globals, 2);
            if (near)
                return cli_usage_error(NULL, "unknown option '%s' (did you mean '--%s'?)", name, near);
            return cli_usage_error(NULL, "unknown option '%s' (options follow the command)", name);
        }
        return unknown_command(name);
    }
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            break;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0)
            return print_text(NULL, c->usage);
    }
    int rc = c->run(argc - 1, argv + 1);
    /* Every command writes through an output set; this catches what might
     * still sit in stdio's buffer. */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "amcik: standard output: write error: %s\n", strerror(errno));
        return rc ? rc : EXIT_IO;
    }
    return rc;
}
