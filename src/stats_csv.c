/*
 * stats_csv.c - the statistics CSV read back (grammar in stats_csv.h).
 * A field is cut out first (quoted or not, RFC 4180), then read by its
 * column's rule, so every message points at the field's first byte.
 */
#include "amcik/stats_csv.h"
#include "amcik/frames.h"
#include "amcik/io.h"
#include "amcik/num.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

/* The normative columns, then the appended ones this reader knows; a file
 * of an older amcik stops after the normative ones. */
#define N_NORMATIVE 14
#define N_FIELDS 16

static const char *const header_names[N_FIELDS] = {
    "frame", "constraint", "target_x", "target_y", "target_z", "achieved_x", "achieved_y",
    "achieved_z", "error_before", "error_after", "iterations", "status", "at_limits",
    "max_delta_deg", "orientation_error_before_deg", "orientation_error_after_deg",
};

void amcik_stats_table_init(amcik_stats_table *t)
{
    memset(t, 0, sizeof *t);
}

void amcik_stats_table_release(amcik_stats_table *t)
{
    if (!t)
        return;
    free(t->names);
    free(t->rows);
    free(t->line);
    amcik_stats_table_init(t);
}

int amcik_stats_table_find(const amcik_stats_table *t, const char *name)
{
    for (int i = 0; i < t->n_names; i++)
        if (strcmp(t->names[i], name) == 0)
            return i;
    return -1;
}

typedef struct reader {
    const char *p, *end, *line_start;
    long line;
    const char *path;
    amcik_error *err;
} reader;

/* One field, unquoted into buf (at most size - 1 bytes; longer is an
 * error), with the line and column of its first byte.  *last is set when
 * the field ends its record. */
static int field(reader *r, char *buf, size_t size, long *line, long *col, int *last)
{
    *line = r->line;
    *col = (long)(r->p - r->line_start) + 1;
    size_t n = 0;
    int too_long = 0;
    if (r->p < r->end && *r->p == '"') {
        r->p++;
        for (;;) {
            if (r->p >= r->end)
                return amcik_fail(r->err, AMCIK_E_DATA, r->path, *line, *col,
                                  "quoted field has no closing '\"'");
            char c = *r->p++;
            if (c == '"') {
                if (r->p < r->end && *r->p == '"') {
                    r->p++;
                } else {
                    break;
                }
            } else if (c == '\n') {
                r->line++;
                r->line_start = r->p;
            }
            if (n + 1 < size)
                buf[n++] = c;
            else
                too_long = 1;
        }
        if (r->p < r->end && *r->p != ',' && *r->p != '\n' && *r->p != '\r')
            return amcik_fail(r->err, AMCIK_E_DATA, r->path, r->line,
                              (long)(r->p - r->line_start) + 1,
                              "expected ',' or the end of the line after a quoted field");
    } else {
        while (r->p < r->end && *r->p != ',' && *r->p != '\n' && *r->p != '\r') {
            if (*r->p == '"')
                return amcik_fail(r->err, AMCIK_E_DATA, r->path, r->line,
                                  (long)(r->p - r->line_start) + 1,
                                  "'\"' inside an unquoted field");
            if (n + 1 < size)
                buf[n++] = *r->p;
            else
                too_long = 1;
            r->p++;
        }
    }
    buf[n] = '\0';
    if (too_long)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, *line, *col, "field longer than %zu bytes",
                          size - 1);
    if (r->p < r->end && *r->p == ',') {
        r->p++;
        *last = 0;
        return AMCIK_OK;
    }
    *last = 1;
    if (r->p < r->end && *r->p == '\r') {
        if (r->p + 1 >= r->end || r->p[1] != '\n')
            return amcik_fail(r->err, AMCIK_E_DATA, r->path, r->line,
                              (long)(r->p - r->line_start) + 1, "carriage return not followed by a line feed");
        r->p++;
    }
    if (r->p < r->end) {
        r->p++;
        r->line++;
        r->line_start = r->p;
    }
    return AMCIK_OK;
}

static int read_number(reader *r, const char *s, long line, long col, const char *what, int nonneg,
                       double *out)
{
    const char *stop;
    size_t n = strlen(s);
    int st = amcik_scan_double(s, s + n, &stop, out);
    if (st != AMCIK_NUM_OK || stop != s + n)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, line, col, "%s '%s' is not a number", what,
                          amcik_show(s, n).s);
    if (nonneg && *out < 0)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, line, col, "%s %s is negative", what, s);
    return AMCIK_OK;
}

static int read_count(reader *r, const char *s, long line, long col, const char *what, long hi,
                      long *out)
{
    size_t n = strlen(s);
    if (n == 0 || n > 10 || strspn(s, "0123456789") != n)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, line, col,
                          "%s '%s' is not a whole number >= 0", what, amcik_show(s, n).s);
    long v = strtol(s, NULL, 10);
    if (v > hi)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, line, col, "%s %ld is larger than %ld",
                          what, v, hi);
    *out = v;
    return AMCIK_OK;
}

static int add_name(amcik_stats_table *t, const char *name, amcik_error *err)
{
    if (t->n_names % 16 == 0) {
        void *p = realloc(t->names, (size_t)(t->n_names + 16) * sizeof *t->names);
        if (!p)
            return amcik_fail(err, AMCIK_E_NOMEM, t->path, 0, 0, "out of memory");
        t->names = p;
    }
    snprintf(t->names[t->n_names], AMCIK_NAME_MAX, "%s", name);
    return t->n_names++;
}

static int parse_row(reader *r, amcik_stats_table *t, int n_fields, amcik_solve_row *row,
                     long *row_line, long *name_col)
{
    char f[N_FIELDS][AMCIK_NAME_MAX];
    long line[N_FIELDS], col[N_FIELDS];
    int last = 0, rc;
    for (int i = 0; i < n_fields; i++) {
        if (last)
            return amcik_fail(r->err, AMCIK_E_DATA, r->path, line[i - 1], col[i - 1] + (long)strlen(f[i - 1]),
                              "row has %d fields, expected %d (%s missing)", i, n_fields, header_names[i]);
        if ((rc = field(r, f[i], sizeof f[i], &line[i], &col[i], &last)) != AMCIK_OK)
            return rc;
    }
    if (!last)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, r->line, (long)(r->p - r->line_start) + 1,
                          "row has more than %d fields", n_fields);
    *row_line = line[0];
    *name_col = col[1];
    memset(row, 0, sizeof *row);
    long v;
    if ((rc = read_count(r, f[0], line[0], col[0], "frame", AMCIK_FRAME_MAX, &v)) != AMCIK_OK)
        return rc;
    row->frame = v;
    if (!f[1][0])
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, line[1], col[1], "empty constraint name");
    int c = amcik_stats_table_find(t, f[1]);
    if (c < 0 && (c = add_name(t, f[1], r->err)) < 0)
        return c;
    row->eff = c;
    static const char *const xyz[6] = {"target_x", "target_y", "target_z",
                                       "achieved_x", "achieved_y", "achieved_z"};
    for (int k = 0; k < 6; k++) {
        double *dst = k < 3 ? &row->target[k] : &row->achieved[k - 3];
        if ((rc = read_number(r, f[2 + k], line[2 + k], col[2 + k], xyz[k], 0, dst)) != AMCIK_OK)
            return rc;
    }
    if ((rc = read_number(r, f[8], line[8], col[8], "error_before", 1, &row->error_before)) ||
        (rc = read_number(r, f[9], line[9], col[9], "error_after", 1, &row->error_after)))
        return rc;
    if ((rc = read_count(r, f[10], line[10], col[10], "iterations", INT_MAX, &v)) != AMCIK_OK)
        return rc;
    row->iterations = (int)v;
    int st = -1;
    for (int s = 0; s < 4; s++)
        if (strcmp(f[11], amcik_ik_status_name((amcik_ik_status)s)) == 0)
            st = s;
    if (st < 0)
        return amcik_fail(r->err, AMCIK_E_DATA, r->path, line[11], col[11],
                          "status '%s' is not converged, unreachable, max_iterations or singular",
                          amcik_show(f[11], strlen(f[11])).s);
    row->status = (amcik_ik_status)st;
    if ((rc = read_count(r, f[12], line[12], col[12], "at_limits", INT_MAX, &v)) != AMCIK_OK)
        return rc;
    row->at_limits = (int)v;
    if ((rc = read_number(r, f[13], line[13], col[13], "max_delta_deg", 1, &row->max_delta_deg)))
        return rc;
    /* Orientation errors: empty for a constraint without orientation. */
    double *rot[2] = {&row->rot_error_before_deg, &row->rot_error_after_deg};
    for (int k = 0; k < 2 && N_NORMATIVE + k < n_fields; k++)
        if (f[N_NORMATIVE + k][0] &&
            (rc = read_number(r, f[N_NORMATIVE + k], line[N_NORMATIVE + k], col[N_NORMATIVE + k],
                              header_names[N_NORMATIVE + k], 1, rot[k])) != AMCIK_OK)
            return rc;
    return AMCIK_OK;
}

/* The constraints in the order of the solve's plan, which the CSV gives
 * only frame by frame (each frame lists its active constraints in plan
 * order): a topological sort of "a comes before b in some frame", ties
 * (and any inconsistency) broken by first appearance.  Rows are renumbered
 * to the new order. */
static int plan_order(amcik_stats_table *t, amcik_error *err)
{
    int n = t->n_names;
    if (n < 2)
        return AMCIK_OK;
    unsigned char *before = calloc((size_t)n * (size_t)n, 1);
    int *indeg = calloc((size_t)n, sizeof *indeg), *map = malloc((size_t)n * sizeof *map);
    unsigned char *done = calloc((size_t)n, 1);
    char (*names)[AMCIK_NAME_MAX] = malloc((size_t)n * sizeof *names);
    if (!before || !indeg || !map || !done || !names) {
        free(before);
        free(indeg);
        free(map);
        free(done);
        free(names);
        return amcik_fail(err, AMCIK_E_NOMEM, t->path, 0, 0, "out of memory");
    }
    for (long r = 1; r < t->n_rows; r++) {
        const amcik_solve_row *a = &t->rows[r - 1], *b = &t->rows[r];
        if (a->frame == b->frame && !before[(size_t)a->eff * (size_t)n + (size_t)b->eff]) {
            before[(size_t)a->eff * (size_t)n + (size_t)b->eff] = 1;
            indeg[b->eff]++;
        }
    }
    for (int k = 0; k < n; k++) {
        int pick = -1;
        for (int i = 0; i < n && pick < 0; i++)
            if (!done[i] && indeg[i] == 0)
                pick = i;
        for (int i = 0; i < n && pick < 0; i++)   /* a cycle: first appearance */
            if (!done[i])
                pick = i;
        done[pick] = 1;
        map[pick] = k;
        memcpy(names[k], t->names[pick], AMCIK_NAME_MAX);
        for (int j = 0; j < n; j++)
            if (before[(size_t)pick * (size_t)n + (size_t)j])
                indeg[j]--;
    }
    memcpy(t->names, names, (size_t)n * sizeof *names);
    for (long r = 0; r < t->n_rows; r++)
        t->rows[r].eff = map[t->rows[r].eff];
    free(before);
    free(indeg);
    free(map);
    free(done);
    free(names);
    return AMCIK_OK;
}

int amcik_stats_csv_parse(amcik_stats_table *t, const char *text, size_t len, const char *path,
                          amcik_error *err)
{
    amcik_stats_table_init(t);
    snprintf(t->path, sizeof t->path, "%s", path ? path : "");
    reader r = {text, text + len, text, 1, t->path, err};
    /* The header, field by field, so a wrong name is pointed at. */
    int last = 0, rc = AMCIK_OK;
    char buf[AMCIK_NAME_MAX];
    long line, col;
    if (len == 0)
        return amcik_fail(err, AMCIK_E_DATA, t->path, 1, 1, "empty file: expected the header 'frame,constraint,...'");
    int n_fields = N_FIELDS;
    for (int i = 0; i < N_FIELDS && rc == AMCIK_OK; i++) {
        if (last && i == N_NORMATIVE) {
            n_fields = N_NORMATIVE;
            break;
        }
        if (last) {
            rc = amcik_fail(err, AMCIK_E_DATA, t->path, 1, col + (long)strlen(buf),
                            "header ends after '%s'; expected ',%s'", header_names[i - 1], header_names[i]);
            break;
        }
        rc = field(&r, buf, sizeof buf, &line, &col, &last);
        if (rc == AMCIK_OK && strcmp(buf, header_names[i]) != 0)
            rc = amcik_fail(err, AMCIK_E_DATA, t->path, line, col,
                            "header field %d is '%s', expected '%s'", i + 1,
                            amcik_show(buf, strlen(buf)).s, header_names[i]);
    }
    if (rc == AMCIK_OK && !last)
        rc = amcik_fail(err, AMCIK_E_DATA, t->path, 1, (long)(r.p - r.line_start) + 1,
                        "header has more than %d fields", N_FIELDS);
    long cap = 0;
    while (rc == AMCIK_OK && r.p < r.end) {
        if (*r.p == '\n' || *r.p == '\r') {
            rc = amcik_fail(err, AMCIK_E_DATA, t->path, r.line, 1, "blank line");
            break;
        }
        if (t->n_rows == cap) {
            cap = cap ? cap * 2 : 256;
            amcik_solve_row *nr = realloc(t->rows, (size_t)cap * sizeof *nr);
            if (nr)
                t->rows = nr;
            long *nl = realloc(t->line, (size_t)cap * sizeof *nl);
            if (nl)
                t->line = nl;
            if (!nr || !nl) {
                rc = amcik_fail(err, AMCIK_E_NOMEM, t->path, 0, 0, "out of memory");
                break;
            }
        }
        amcik_solve_row *row = &t->rows[t->n_rows];
        long row_line = 0, name_col = 0;
        if ((rc = parse_row(&r, t, n_fields, row, &row_line, &name_col)) != AMCIK_OK)
            break;
        /* Frame order, and each constraint once per frame: the rows of one
         * frame are contiguous, so the check looks back within it. */
        if (t->n_rows > 0 && row->frame < t->rows[t->n_rows - 1].frame) {
            rc = amcik_fail(err, AMCIK_E_DATA, t->path, row_line, 1,
                            "frame %ld after frame %ld: rows must be in frame order", row->frame,
                            t->rows[t->n_rows - 1].frame);
            break;
        }
        for (long k = t->n_rows - 1; k >= 0 && t->rows[k].frame == row->frame; k--)
            if (t->rows[k].eff == row->eff) {
                rc = amcik_fail(err, AMCIK_E_DATA, t->path, row_line, name_col,
                                "constraint '%s' appears twice in frame %ld (first at line %ld)",
                                t->names[row->eff], row->frame, t->line[k]);
                break;
            }
        if (rc != AMCIK_OK)
            break;
        t->line[t->n_rows++] = row_line;
    }
    if (rc == AMCIK_OK)
        rc = plan_order(t, err);
    if (rc != AMCIK_OK)
        amcik_stats_table_release(t);
    return rc;
}

int amcik_stats_csv_load(amcik_stats_table *t, const char *path, amcik_error *err)
{
    char *text;
    size_t len;
    amcik_stats_table_init(t);
    int rc = amcik_read_file(path, &text, &len, err);
    if (rc != AMCIK_OK)
        return rc;
    rc = amcik_stats_csv_parse(t, text, len, path, err);
    free(text);
    return rc;
}
