/*
 * cmd_asf.c - `amcik asf`: writes a skeleton with some bone lengths scaled,
 * to make retargeting targets ("the same subject with legs 20% shorter" is
 * `amcik asf -s a.asf --scale-legs 0.8 -o short.asf`).  Directions, axes,
 * dofs and limits stay; only lengths (and, with --scale, the :root position)
 * change.  Factors of several options multiply.  The output is the
 * canonical ASF of amcik_asf_write() with a :documentation line saying what
 * was done, so the file tells where it came from.
 */
#include "cli.h"
#include "amcik/asf.h"
#include "amcik/retarget.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Parses a factor: a finite number > 0. */
static int factor_of(const char *opt, const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !isfinite(v) || !(v > 0))
        return cli_usage_error(&cli_cmd_asf, "%s needs a factor > 0, not '%s'", opt, text);
    *out = v;
    return 0;
}

static int find_bone(const amcik_skeleton *sk, const char *opt, const char *name, int *b)
{
    *b = amcik_skeleton_find_bone(sk, name);
    if (*b >= 0)
        return 0;
    const char *near = amcik_nearest_name(name, sk->bones[0].name, (size_t)sk->n_bones,
                                          sizeof sk->bones[0]);
    if (near)
        return cli_usage_error(&cli_cmd_asf, "%s: no bone '%s' (did you mean '%s'?)", opt, name,
                               near);
    return cli_usage_error(&cli_cmd_asf, "%s: no bone '%s' in the skeleton", opt, name);
}

/* "NAME=F,NAME=F,...": each named bone (and with below, every bone under
 * it) times F. */
static int scale_list(const amcik_skeleton *sk, const char *opt, const char *list, int below,
                      double *factor)
{
    const char *p = list;
    while (*p) {
        const char *comma = strchr(p, ','), *end = comma ? comma : p + strlen(p);
        const char *eq = memchr(p, '=', (size_t)(end - p));
        char name[AMCIK_NAME_MAX], num[64];
        if (!eq || eq == p || (size_t)(eq - p) >= sizeof name || (size_t)(end - eq - 1) >= sizeof num)
            return cli_usage_error(&cli_cmd_asf, "%s: expected NAME=FACTOR[,NAME=FACTOR...], not '%s'",
                                   opt, list);
        memcpy(name, p, (size_t)(eq - p));
        name[eq - p] = '\0';
        memcpy(num, eq + 1, (size_t)(end - eq - 1));
        num[end - eq - 1] = '\0';
        int b, rc;
        double f = 1.0;
        if ((rc = find_bone(sk, opt, name, &b)) || (rc = factor_of(opt, num, &f)))
            return rc;
        for (int c = 0; c < sk->n_bones; c++)
            if (c == b || (below && amcik_skeleton_is_descendant(sk, c, b)))
                factor[c] *= f;
        p = comma ? comma + 1 : end;
        if (comma && !*p)
            return cli_usage_error(&cli_cmd_asf, "%s: expected NAME=FACTOR after ','", opt);
    }
    return 0;
}

/* Appends line to the skeleton's documentation. */
static int document(amcik_skeleton *sk, const char *line)
{
    size_t old = sk->documentation ? strlen(sk->documentation) : 0;
    char *doc = realloc(sk->documentation, old + strlen(line) + 2);
    if (!doc)
        return -1;
    if (old && doc[old - 1] != '\n')
        doc[old++] = '\n';
    strcpy(doc + old, line);
    sk->documentation = doc;
    return 0;
}

static int run(int argc, char **argv)
{
    const char *skel = NULL, *out_path = "-", *all = NULL, *legs = NULL, *bones = NULL,
               *below = NULL;
    const cli_opt opts[] = {
        {"skeleton", 's', &skel, NULL},      {"output", 'o', &out_path, NULL},
        {"scale", 0, &all, NULL},            {"scale-legs", 0, &legs, NULL},
        {"scale-bones", 0, &bones, NULL},    {"scale-below", 0, &below, NULL},
    };
    const char *pos[1];
    int n_pos;
    int rc = cli_parse(&cli_cmd_asf, argc, argv, opts, (int)(sizeof opts / sizeof opts[0]), pos, 1,
                       &n_pos);
    if (rc)
        return rc;
    if (n_pos == 1 && !skel)
        skel = pos[0];
    else if (n_pos == 1)
        return cli_usage_error(&cli_cmd_asf, "give the skeleton once (-s or an argument)");
    if (!skel)
        return cli_usage_error(&cli_cmd_asf, "needs a skeleton: amcik asf -s SKEL.asf ...");
    double f_all = 1, f_legs = 1;
    if ((all && (rc = factor_of("--scale", all, &f_all))) ||
        (legs && (rc = factor_of("--scale-legs", legs, &f_legs))))
        return rc;
    amcik_skeleton sk;
    amcik_outset set;
    FILE *out = NULL;
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(&sk);
    double *factor = NULL;
    unsigned char *leg = NULL;
    cli_outputs_begin(&set);
    rc = cli_input(&cli_cmd_asf, &set, "-s", skel);
    if (!rc)
        rc = cli_output(&cli_cmd_asf, &set, "-o", out_path, &out);
    if (!rc)
        rc = cli_load_skeleton(&sk, skel);
    if (!rc) {
        factor = malloc((size_t)sk.n_bones * sizeof *factor);
        leg = calloc((size_t)sk.n_bones, 1);
        if (!factor || !leg)
            rc = cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    }
    double hip_before = 0;
    if (!rc) {
        hip_before = amcik_hip_height(&sk, NULL, 0);
        amcik_skeleton_legs(&sk, leg);
        for (int b = 0; b < sk.n_bones; b++)
            factor[b] = f_all * (leg[b] ? f_legs : 1.0);
        if (legs) {
            int n_legs = 0;
            for (int b = 0; b < sk.n_bones; b++)
                n_legs += leg[b];
            if (n_legs == 0)
                rc = cli_usage_error(&cli_cmd_asf, "--scale-legs: no bone of %s hangs below its root",
                                     skel);
        }
    }
    if (!rc && bones)
        rc = scale_list(&sk, "--scale-bones", bones, 0, factor);
    if (!rc && below)
        rc = scale_list(&sk, "--scale-below", below, 1, factor);
    if (!rc && amcik_skeleton_scale(&sk, factor, &err) != AMCIK_OK)
        rc = cli_report(&err);
    if (!rc) {
        char line[1024];
        snprintf(line, sizeof line, "amcik %s asf: from %.400s%s%s%s%s%s%s%s%s", AMCIK_VERSION, skel,
                 all ? ", --scale " : "", all ? all : "", legs ? ", --scale-legs " : "",
                 legs ? legs : "", bones ? ", --scale-bones " : "", bones ? bones : "",
                 below ? ", --scale-below " : "", below ? below : "");
        for (char *c = line; *c; c++)
            if ((unsigned char)*c < 0x20)
                *c = '?';
        if (document(&sk, line) != 0)
            rc = cli_report(&(amcik_error){.code = AMCIK_E_NOMEM, .msg = "out of memory"});
    }
    if (!rc && amcik_asf_write(&sk, out, &err) != AMCIK_OK)
        rc = cli_write_failed(&set, &err);
    rc = cli_outputs_end(&set, rc);
    if (!rc && !cli_quiet)
        fprintf(stderr, "amcik asf: hip height %.6g -> %.6g\n", hip_before,
                amcik_hip_height(&sk, NULL, 0));
    free(factor);
    free(leg);
    amcik_skeleton_release(&sk);
    return rc;
}

const cli_cmd cli_cmd_asf = {
    "asf", run, "write a skeleton with bone lengths scaled (retargeting targets)",
    "Usage: amcik asf -s SKEL.asf [-o OUT.asf] [--scale F] [--scale-legs F]\n"
    "                 [--scale-bones NAME=F,...] [--scale-below NAME=F,...] [--quiet]\n"
    "\n"
    "Writes the skeleton with bone lengths multiplied, directions, axes, dofs and\n"
    "limits unchanged: a target to retarget onto (amcik solve --to).  Factors of\n"
    "several options multiply.  The output records the command in :documentation;\n"
    "the hip height before and after (the rest-pose height of the root above the\n"
    "lowest bone end) goes to stderr.\n"
    "\n"
    "  -s, --skeleton FILE     the ASF skeleton (or give it as the argument)\n"
    "  -o, --output FILE       where to write (default '-', stdout)\n"
    "      --scale F           every bone, and the :root position\n"
    "      --scale-legs F      the legs: every bone with channels below the root's\n"
    "                          children that reach below the root (lfemur .. ltoes and\n"
    "                          rfemur .. rtoes on CMU skeletons; the hip joints stay)\n"
    "      --scale-bones LIST  single bones, e.g. lradius=0.8,rradius=0.8\n"
    "      --scale-below LIST  bones and everything below them, e.g. lhumerus=1.1\n"
    "  -q, --quiet             no hip-height line on stderr, no warnings\n",
};
