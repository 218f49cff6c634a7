/*
 * cli.c - option parsing, error reporting and common loading steps of the
 * subcommands (cli.h).  Modeled on jq's main.c: a usage error names the
 * command, says what is wrong, points at `amcik help CMD` and exits 2.
 */
#include "cli.h"
#include "amcik/asf.h"
#include "amcik/bvh.h"
#include "amcik/clip.h"
#include "amcik/io.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int cli_quiet;

int cli_usage_error(const cli_cmd *cmd, const char *fmt, ...)
{
    va_list ap;
    if (cmd)
        fprintf(stderr, "amcik %s: ", cmd->name);
    else
        fputs("amcik: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    if (cmd)
        fprintf(stderr, "\nTry 'amcik help %s' for more information.\n", cmd->name);
    else
        fputs("\nTry 'amcik --help' for more information.\n", stderr);
    return EXIT_USAGE;
}

/* The options every command takes (cli.h); -h/--help is answered by main. */
static int help_flag;
static const cli_opt common_opts[] = {
    {"quiet", 'q', NULL, &cli_quiet},
    {"help", 'h', NULL, &help_flag},
};
#define N_COMMON ((int)(sizeof common_opts / sizeof common_opts[0]))

static const cli_opt *find_long(const cli_opt *opts, int n, const char *name, size_t len)
{
    for (int i = 0; i < n; i++)
        if (strlen(opts[i].long_name) == len && strncmp(opts[i].long_name, name, len) == 0)
            return &opts[i];
    return NULL;
}

static const cli_opt *find_short(const cli_opt *opts, int n, char c)
{
    for (int i = 0; i < n; i++)
        if (opts[i].short_name == c)
            return &opts[i];
    return NULL;
}

/* "unknown option", with the nearest long option when one is close: to
 * "--thread", or to "-threads" written with one dash (a word of three
 * letters or more: "-tx" is more likely -t with a value). */
static int unknown_option(const cli_cmd *cmd, const cli_opt *opts, int n_opts, const char *arg,
                          const char *shown)
{
    const char *names[64];
    size_t n = 0;
    for (int i = 0; i < n_opts && n < 64; i++)
        names[n++] = opts[i].long_name;
    for (int i = 0; i < N_COMMON && n < 64; i++)
        names[n++] = common_opts[i].long_name;
    const char *near = NULL;
    if (shown[1] == '-')
        near = amcik_nearest_of(shown + 2, names, n);
    else if (strlen(arg + 1) >= 3)
        near = amcik_nearest_of(arg + 1, names, n);
    if (near)
        return cli_usage_error(cmd, "unknown option '%s' (did you mean '--%s'?)",
                               shown[1] == '-' ? shown : arg, near);
    return cli_usage_error(cmd, "unknown option '%s'", shown);
}

int cli_parse(const cli_cmd *cmd, int argc, char **argv, const cli_opt *opts, int n_opts,
              const char **pos, int max_pos, int *n_pos)
{
    return cli_parse_each(cmd, argc, argv, opts, n_opts, pos, max_pos, n_pos, NULL, NULL);
}

int cli_parse_each(const cli_cmd *cmd, int argc, char **argv, const cli_opt *opts, int n_opts,
                   const char **pos, int max_pos, int *n_pos, cli_seen_fn seen, void *ctx)
{
    int only_pos = 0;
    *n_pos = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const cli_opt *o = NULL;
        const char *val = NULL;
        char shown[128];
        if (!only_pos && strcmp(a, "--") == 0) {
            only_pos = 1;
            continue;
        }
        if (only_pos || a[0] != '-' || a[1] == '\0') {
            if (*n_pos >= max_pos)
                return cli_usage_error(cmd, "unexpected argument '%s'", a);
            pos[(*n_pos)++] = a;
            continue;
        }
        if (a[1] == '-') {
            const char *eq = strchr(a + 2, '=');
            size_t len = eq ? (size_t)(eq - (a + 2)) : strlen(a + 2);
            if (!(o = find_long(opts, n_opts, a + 2, len)))
                o = find_long(common_opts, N_COMMON, a + 2, len);
            snprintf(shown, sizeof shown, "--%.*s", (int)len, a + 2);
            if (eq)
                val = eq + 1;
        } else {
            if (!(o = find_short(opts, n_opts, a[1])))
                o = find_short(common_opts, N_COMMON, a[1]);
            snprintf(shown, sizeof shown, "-%c", a[1]);
            if (a[2])
                val = a + 2;
        }
        if (!o)
            return unknown_option(cmd, opts, n_opts, a, shown);
        if (o->flag) {
            if (val)
                return cli_usage_error(cmd, "option '%s' takes no value", shown);
            *o->flag = 1;
            if (seen && o >= opts && o < opts + n_opts && seen(ctx, o, NULL))
                return EXIT_USAGE;
            continue;
        }
        if (!val) {
            if (i + 1 >= argc)
                return cli_usage_error(cmd, "option '%s' needs a value", shown);
            val = argv[++i];
        }
        *o->value = val;
        if (seen && o >= opts && o < opts + n_opts && seen(ctx, o, val))
            return EXIT_USAGE;
    }
    return 0;
}

int cli_report(const amcik_error *err)
{
    char buf[1024];
    amcik_error_format(err, buf, sizeof buf);
    fprintf(stderr, "amcik: %s\n", buf);
    if (err->context[0] && isatty(STDERR_FILENO)) {
        fprintf(stderr, "  %s\n", err->context);
        if (err->column > 0 && err->column <= (long)strlen(err->context))
            fprintf(stderr, "  %*s^\n", (int)err->column - 1, "");
    }
    switch (err->code) {
    case AMCIK_E_DATA:
        return EXIT_DATA;
    case AMCIK_E_ARG:
        return EXIT_USAGE;
    default:
        return EXIT_IO;
    }
}

void cli_warn(void *ctx, const amcik_error *w)
{
    (void)ctx;
    if (cli_quiet)
        return;
    char buf[1024];
    amcik_error_format(w, buf, sizeof buf);
    fprintf(stderr, "amcik: warning: %s\n", buf);
}

int cli_int(const cli_cmd *cmd, const char *opt, const char *text, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < lo || v > hi)
        return cli_usage_error(cmd, "option '%s' needs an integer from %ld to %ld, not '%s'", opt,
                               lo, hi, text);
    *out = v;
    return 0;
}

int cli_double(const cli_cmd *cmd, const char *opt, const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !isfinite(v))
        return cli_usage_error(cmd, "option '%s' needs a finite number, not '%s'", opt, text);
    *out = v;
    return 0;
}

int cli_units(const cli_cmd *cmd, const char *opt, const char *text, amcik_unit *u)
{
    if (amcik_unit_find(text, strlen(text), u))
        return 0;
    const char *near = amcik_nearest_of(text, amcik_unit_names, AMCIK_UNIT_COUNT);
    if (near)
        return cli_usage_error(cmd, "%s must be file, m, cm, mm or in, not '%s' (did you mean "
                                    "'%s'?)", opt, text, near);
    return cli_usage_error(cmd, "%s must be file, m, cm, mm or in, not '%s'", opt, text);
}

int cli_units_known(const cli_cmd *cmd, const char *opt, amcik_unit u, const amcik_skeleton *sk,
                    const char *path)
{
    if (u == AMCIK_UNIT_FILE || !sk->length_unit_unknown)
        return 0;
    return cli_usage_error(cmd, "%s %s needs the skeleton's length unit, and '%s' (BVH) does not "
                                "give it", opt, amcik_unit_name(u), path);
}

int cli_provenance(const cli_cmd *cmd, const char *text, amcik_provenance *p)
{
    for (int i = 0; i < 3; i++)
        if (strcmp(text, amcik_provenance_names[i]) == 0) {
            *p = (amcik_provenance)i;
            return 0;
        }
    const char *near = amcik_nearest_of(text, amcik_provenance_names, 3);
    if (near)
        return cli_usage_error(cmd, "--provenance must be name, full or none, not '%s' (did you "
                                    "mean '%s'?)", text, near);
    return cli_usage_error(cmd, "--provenance must be name, full or none, not '%s'", text);
}

int cli_load_skeleton(amcik_skeleton *sk, const char *path)
{
    amcik_error err;
    amcik_error_clear(&err);
    if (amcik_asf_load(sk, path, cli_warn, NULL, &err) != AMCIK_OK)
        return cli_report(&err);
    return 0;
}

static int motion_failed(const amcik_error *err)
{
    int rc = cli_report(err);
    if (strncmp(err->msg, "file ends inside frame ", 23) == 0)
        fprintf(stderr, "amcik: hint: --allow-truncated reads the complete frames before it\n");
    return rc;
}

int cli_parse_motion(amcik_motion *m, const amcik_skeleton *sk, char *text, size_t len, size_t map,
                     const char *path, int allow_truncated)
{
    amcik_error err;
    amcik_error_clear(&err);
    amcik_amc_read_options o = {cli_warn, NULL, allow_truncated, NULL, 0};
    if (amcik_amc_parse_text(m, sk, text, len, map, path, &o, &err) != AMCIK_OK)
        return motion_failed(&err);
    return 0;
}

int cli_parse_clip(amcik_skeleton *sk, amcik_motion *m, const char *skel, char *text, size_t len,
                   size_t map, const char *motion, int allow_truncated, int *format)
{
    amcik_error err;
    amcik_error_clear(&err);
    amcik_amc_read_options o = {cli_warn, NULL, allow_truncated, NULL, 0};
    if (amcik_clip_parse_text(sk, m, skel, text, len, map, motion, format, &o, &err) != AMCIK_OK)
        return motion_failed(&err);
    return 0;
}

int cli_load_clip(amcik_skeleton *sk, amcik_motion *m, const char *skel, const char *motion,
                  int allow_truncated, int *format)
{
    amcik_error err;
    amcik_error_clear(&err);
    amcik_amc_read_options o = {cli_warn, NULL, allow_truncated, NULL, 0};
    if (amcik_clip_load_with(sk, m, skel, motion, format, &o, &err) != AMCIK_OK)
        return motion_failed(&err);
    return 0;
}

int cli_index_clip(amcik_skeleton *sk, amcik_motion *m, const char *skel, const char *motion,
                   int allow_truncated, amcik_pool *pool, int *format)
{
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(sk);
    amcik_motion_init(m);
    char *text;
    size_t len, map;
    if (amcik_read_file_big(motion, &text, &len, &map, &err) != AMCIK_OK)
        return motion_failed(&err);
    if (!skel || amcik_text_is_bvh(text, len) || amcik_format_of_path(motion) == AMCIK_FORMAT_BVH) {
        /* Not an AMC to index: read whole, as cli_load_clip() does. */
        return cli_parse_clip(sk, m, skel, text, len, map, motion, allow_truncated, format);
    }
    if (format)
        *format = AMCIK_FORMAT_AMC;
    amcik_amc_read_options o = {cli_warn, NULL, allow_truncated, pool, 0};
    if (amcik_asf_load(sk, skel, cli_warn, NULL, &err) != AMCIK_OK) {
        amcik_read_free(text, map);
        return motion_failed(&err);
    }
    if (amcik_amc_index_values_unkept(m, sk, text, len, map, motion, &o, amcik_pool_size(pool),
                                      &err) != AMCIK_OK) {
        amcik_skeleton_release(sk);
        return motion_failed(&err);
    }
    return 0;
}

int cli_load_rig(amcik_skeleton *sk, amcik_motion *layout, const char *path, int *format)
{
    amcik_error err;
    amcik_error_clear(&err);
    amcik_skeleton_init(sk);
    amcik_motion_init(layout);
    char *text;
    size_t len;
    if (amcik_read_file(path, &text, &len, &err) != AMCIK_OK)
        return cli_report(&err);
    int bvh = amcik_text_is_bvh(text, len) || amcik_format_of_path(path) == AMCIK_FORMAT_BVH;
    if (format)
        *format = bvh ? AMCIK_FORMAT_BVH : AMCIK_FORMAT_ASF;
    int rc;
    if (bvh) {
        amcik_amc_read_options o = {cli_warn, NULL, 0, NULL, 0};
        rc = amcik_bvh_parse_with(sk, layout, text, len, path, &o, &err);
    } else {
        rc = amcik_asf_parse(sk, text, len, path, cli_warn, NULL, &err);
        free(text);
    }
    return rc != AMCIK_OK ? cli_report(&err) : 0;
}

int cli_frames(const cli_cmd *cmd, amcik_frameset *fs, const char *text)
{
    amcik_error err;
    amcik_error_clear(&err);
    if (amcik_frameset_parse(fs, text, NULL, 0, 0, &err) != AMCIK_OK)
        return cli_usage_error(cmd, "--frames: %s", err.msg);
    return 0;
}

int cli_frames_inside(const cli_cmd *cmd, const amcik_frameset *fs, const amcik_motion *m)
{
    if (fs->all)
        return 0;
    long first = m->n_frames ? m->frame_number[0] : 0;
    long last = m->n_frames ? m->frame_number[m->n_frames - 1] : -1;
    for (int i = 0; i < fs->n; i++) {
        const amcik_frame_range *r = &fs->ranges[i];
        if (r->first >= first && r->last <= last)
            continue;
        if (r->first == r->last)
            return cli_usage_error(cmd, "--frames: frame %ld is outside the motion (frames %ld-%ld)",
                                   r->first, first, last);
        return cli_usage_error(cmd, "--frames: frames %ld-%ld are outside the motion (frames %ld-%ld)",
                               r->first, r->last, first, last);
    }
    return 0;
}

void cli_outputs_begin(amcik_outset *set)
{
    amcik_outset_init(set, getenv("TMPDIR"), 0);
    cli_signals_watch(set);
}

int cli_clip_inputs(const cli_cmd *cmd, amcik_outset *set, const char *skel, const char *motion)
{
    cli_outputs_begin(set);
    int rc = cli_input(cmd, set, "-s", skel);
    return rc ? rc : cli_input(cmd, set, "-m", motion);
}

/* A set's refusal is a usage error of the command; anything else is reported
 * as it is. */
static int set_failed(const cli_cmd *cmd, const amcik_error *err)
{
    if (err->code == AMCIK_E_ARG)
        return cli_usage_error(cmd, "%s", err->msg);
    return cli_report(err);
}

int cli_input(const cli_cmd *cmd, amcik_outset *set, const char *label, const char *path)
{
    amcik_error err;
    amcik_error_clear(&err);
    if (amcik_outset_input(set, label, path, &err) != AMCIK_OK)
        return set_failed(cmd, &err);
    return 0;
}

int cli_output(const cli_cmd *cmd, amcik_outset *set, const char *label, const char *path,
               FILE **fp)
{
    amcik_error err;
    amcik_error_clear(&err);
    if (amcik_outset_add(set, label, path, fp, &err) != AMCIK_OK)
        return set_failed(cmd, &err);
    return 0;
}

int cli_write_failed(amcik_outset *set, const amcik_error *err)
{
    amcik_error mine;
    amcik_error_clear(&mine);
    if (err->code == AMCIK_E_IO && amcik_outset_check(set, &mine) != AMCIK_OK)
        return cli_report(&mine);
    return cli_report(err);
}

int cli_outputs_end(amcik_outset *set, int status)
{
    int rc = status;
    if (status != 0) {
        amcik_outset_abort(set);
    } else {
        amcik_error err;
        amcik_error_clear(&err);
        if (amcik_outset_commit(set, &err) != AMCIK_OK)
            rc = set->broken_pipe ? EXIT_SIGNAL(SIGPIPE) : cli_report(&err);
    }
    cli_signals_watch(NULL);
    return rc;
}

int cli_bone_list(const cli_cmd *cmd, const char *opt, const amcik_skeleton *sk, const char *list,
                  int *bones, int max, int *n)
{
    const char *p = list;
    *n = 0;
    while (*p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char name[AMCIK_NAME_MAX];
        if (len == 0 || len >= sizeof name)
            return cli_usage_error(cmd, "%s: expected bone names separated by commas", opt);
        memcpy(name, p, len);
        name[len] = '\0';
        int b = amcik_skeleton_find_bone(sk, name);
        if (b < 0) {
            const char *near = amcik_nearest_name(name, sk->bones[0].name, (size_t)sk->n_bones,
                                                  sizeof sk->bones[0]);
            if (near)
                return cli_usage_error(cmd, "%s: no bone '%s' (did you mean '%s'?)", opt, name, near);
            return cli_usage_error(cmd, "%s: no bone '%s' in the skeleton", opt, name);
        }
        for (int i = 0; i < *n; i++)
            if (bones[i] == b)
                return cli_usage_error(cmd, "%s: '%s' is listed twice", opt, name);
        if (*n >= max)
            return cli_usage_error(cmd, "%s: at most %d bones", opt, max);
        bones[(*n)++] = b;
        p += len + (comma ? 1 : 0);
        if (comma && !*p)
            return cli_usage_error(cmd, "%s: expected a bone name after ','", opt);
    }
    return 0;
}
