/*
 * main.c - amcik's entry point: global options and the subcommand table
 * (after git's). Each subcommand lives in its own cmd_NAME.c and returns an
 * exit status; only the CLI prints or exits.
 */
#include "cli.h"

#include <stdio.h>
#include <string.h>

static const cli_cmd *const commands[] = {
    &cli_cmd_info, &cli_cmd_fk, &cli_cmd_cat, &cli_cmd_check, &cli_cmd_solve, &cli_cmd_diff,
    &cli_cmd_contacts, &cli_cmd_asf, &cli_cmd_report, &cli_cmd_plot,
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
            "Exit status: 0 success, 1 differences found (diff), 2 usage error,\n"
            "3 bad input data, 4 I/O error, 5 unsolved frames (solve --strict).\n"
            "See amcik(1) and amcik-script(5).\n");
}

static int help_command(int argc, char **argv)
{
    if (argc < 2) {
        print_help(stdout);
        return EXIT_OK;
    }
    const cli_cmd *c = cli_find(argv[1]);
    if (!c) {
        fprintf(stderr, "amcik: unknown command '%s'; see 'amcik --help'\n", argv[1]);
        return EXIT_USAGE;
    }
    fputs(c->usage, stdout);
    return EXIT_OK;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        print_help(stderr);
        return EXIT_USAGE;
    }
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
        print_help(stdout);
        return EXIT_OK;
    }
    if (strcmp(name, "--version") == 0) {
        printf("amcik %s\n", AMCIK_VERSION);
        return EXIT_OK;
    }
    if (strcmp(name, "help") == 0)
        return help_command(argc - 1, argv + 1);
    const cli_cmd *c = cli_find(name);
    if (!c) {
        fprintf(stderr, "amcik: unknown command '%s'; see 'amcik --help'\n", name);
        return EXIT_USAGE;
    }
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            break;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(c->usage, stdout);
            return EXIT_OK;
        }
    }
    int rc = c->run(argc - 1, argv + 1);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "amcik: error writing to standard output\n");
        return rc ? rc : EXIT_IO;
    }
    return rc;
}
