/*
 * written.h - the re-check of a solve from the bytes it wrote, shared by
 * test_solve.c and test_retarget.c: the output motion is written
 * (amcik_amc_write), the bytes are read back (amcik_amc_parse), posed by
 * forward kinematics, and every figure of the report is compared with what
 * that pose gives: the statistics CSV's achieved columns to their printed 10
 * digits, every converged row within the tolerance, error_after, the
 * per-frame max_delta_deg, the orientation errors (and converged rows
 * within the orientation tolerance), the extra jump, the summary.  Nothing
 * here reads
 * the solver's own motion after the writing: only the bytes.
 *
 * Header-only (static inline: a test program that uses part of it gets no
 * warning for the rest).
 */
#ifndef AMCIK_TEST_WRITTEN_H
#define AMCIK_TEST_WRITTEN_H

#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/fk.h"
#include "amcik/solve.h"
#include "amcik/stats.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* What a check found, for the real-data summaries. */
typedef struct written_check {
    long rows, converged_rows, frames_more_digits;
    double worst_achieved;   /* largest |achieved - FK(written)| */
    double worst_converged;  /* largest error of a converged row in the written file */
} written_check;

/* Writes m at precision into a new buffer (*len bytes, NUL-terminated). */
static inline char *written_bytes(const amcik_motion *m, const amcik_skeleton *sk, int precision, size_t *len)
{
    char *buf = NULL;
    FILE *fp = open_memstream(&buf, len);
    assert_non_null(fp);
    amcik_error err;
    assert_int_equal(amcik_amc_write(m, sk, fp, precision, &err), AMCIK_OK);
    assert_int_equal(fclose(fp), 0);
    return buf;
}

/* Reads the bytes back as a reader of the file would. */
static inline void written_read(amcik_motion *back, const amcik_skeleton *sk, const char *bytes, size_t len)
{
    char *text = malloc(len + 1);
    assert_non_null(text);
    memcpy(text, bytes, len + 1);
    amcik_error err;
    int rc = amcik_amc_parse(back, sk, text, len, "written.amc", &err);
    if (rc)
        print_error("the written motion does not read back: %s:%ld:%ld: %s\n", err.path, err.line,
                    err.column, err.msg);
    assert_int_equal(rc, AMCIK_OK);
}

/* Position of plan effector e in a posed frame: its bone's end plus its
 * point turned by the bone's rotation. */
static inline void written_effector(const amcik_plan *plan, int e, const amcik_pose *pose, double p[3])
{
    const amcik_plan_effector *ef = &plan->eff[e];
    const double *G = pose->G + 9 * ef->bone, *end = pose->end + 3 * ef->bone;
    for (int k = 0; k < 3; k++)
        p[k] = end[k] + G[3 * k] * ef->point[0] + G[3 * k + 1] * ef->point[1] + G[3 * k + 2] * ef->point[2];
}

/* |a - b| the plain way: the check must not share the solver's helper. */
static inline double written_dist(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* The printed figure v ("%.10g") stands for x: within half a unit of its
 * tenth digit, give or take the ulps that reading v back and the
 * subtraction cost (an x half-way between two printed values is otherwise
 * a coin toss). */
static inline void written_printed(double v, double x, const char *what, long frame)
{
    double unit = x == 0 ? 0 : pow(10, floor(log10(fabs(x))) - 9);
    if (fabs(v - x) > 0.5 * unit * (1 + 1e-9) + 4 * DBL_EPSILON * fabs(x) + 1e-300) {
        print_error("frame %ld: %s printed %.17g, the written file gives %.17g\n", frame, what, v, x);
        fail();
    }
}

/* The CSV's rows, parsed: frame, the three target and achieved columns,
 * error_after and status of every row, in order. */
typedef struct csv_row {
    long frame;
    double target[3], achieved[3], error_after, rot_after;
    int has_rot;               /* the orientation columns are not empty */
    char status[32];
} csv_row;

/* Splits one CSV record (RFC 4180; quoted fields may hold commas, quotes
 * and line breaks) into fields; returns the number of fields, *p moved
 * past the record. */
static inline int written_csv_record(const char **p, char fields[][128], int max)
{
    const char *s = *p;
    int n = 0;
    for (;;) {
        size_t k = 0;
        if (*s == '"') {
            s++;
            for (; *s && !(*s == '"' && s[1] != '"'); s++) {
                if (*s == '"')
                    s++;
                if (k + 1 < 128)
                    fields[n][k++] = *s;
            }
            s += *s == '"';
        } else {
            for (; *s && *s != ',' && *s != '\n'; s++)
                if (k + 1 < 128)
                    fields[n][k++] = *s;
        }
        fields[n][k] = '\0';
        if (n + 1 < max)
            n++;
        if (*s == ',') {
            s++;
            continue;
        }
        if (*s == '\n')
            s++;
        break;
    }
    *p = s;
    return n;
}

static inline csv_row *written_csv(const amcik_plan *plan, const amcik_solve_report *rep, long *n_rows)
{
    char *csv = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&csv, &len);
    amcik_error err;
    assert_int_equal(amcik_stats_write_csv(fp, plan, rep, &err), AMCIK_OK);
    fclose(fp);
    csv_row *rows = calloc((size_t)(rep->n_rows > 0 ? rep->n_rows : 1), sizeof *rows);
    char (*f)[128] = malloc(20 * sizeof *f);
    const char *p = csv;
    assert_int_equal(written_csv_record(&p, f, 20), 16);   /* the header */
    long n = 0;
    while (*p) {
        assert_int_equal(written_csv_record(&p, f, 20), 16);
        assert_true(n < rep->n_rows);
        csv_row *r = &rows[n++];
        r->frame = strtol(f[0], NULL, 10);
        assert_string_equal(f[1], plan->eff[rep->rows[n - 1].eff].name);
        for (int k = 0; k < 3; k++) {
            r->target[k] = strtod(f[2 + k], NULL);
            r->achieved[k] = strtod(f[5 + k], NULL);
        }
        r->error_after = strtod(f[9], NULL);
        snprintf(r->status, sizeof r->status, "%s", f[11]);
        r->has_rot = f[15][0] != '\0';
        r->rot_after = strtod(f[15], NULL);
        assert_int_equal(r->has_rot, plan->eff[rep->rows[n - 1].eff].orientation);
        assert_int_equal(f[14][0] != '\0', r->has_rot);
    }
    assert_int_equal(n, rep->n_rows);
    *n_rows = n;
    free(f);
    free(csv);
    return rows;
}

/* The check.  src is the motion the solve started from (the rows'
 * error_before and max_delta_deg refer to it), out the solved motion,
 * written at precision; tol the plan's tolerance. */
static inline written_check written_recheck(const amcik_skeleton *sk, const amcik_plan *plan,
                                     const amcik_motion *src, const amcik_motion *out,
                                     const amcik_solve_report *rep, int precision)
{
    written_check wc;
    memset(&wc, 0, sizeof wc);
    size_t len;
    char *bytes = written_bytes(out, sk, precision, &len);
    amcik_motion back;
    written_read(&back, sk, bytes, len);
    assert_int_equal(back.n_frames, src->n_frames);
    amcik_pose pose;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&pose, sk, &err), AMCIK_OK);
    long n_csv;
    csv_row *csv = written_csv(plan, rep, &n_csv);
    double tol = plan->opts.tolerance, to_deg = src->angle_rad ? 180 / 3.14159265358979323846 : 1;
    long posed = -1;
    /* Per constraint, the errors of the written file, for the summary. */
    double *emax = calloc((size_t)plan->n_eff + 1, sizeof *emax);
    double *esum = calloc((size_t)plan->n_eff + 1, sizeof *esum);
    long *ecount = calloc((size_t)plan->n_eff + 1, sizeof *ecount);
    for (long r = 0; r < rep->n_rows; r++) {
        const amcik_solve_row *row = &rep->rows[r];
        long f = amcik_motion_find_frame(&back, row->frame);
        assert_true(f >= 0);
        if (f != posed) {
            amcik_fk(sk, amcik_motion_frame(&back, f), amcik_motion_angle_scale(&back), &pose);
            posed = f;
        }
        double p[3];
        written_effector(plan, row->eff, &pose, p);
        for (int k = 0; k < 3; k++) {
            wc.worst_achieved = fmax(wc.worst_achieved, fabs(row->achieved[k] - p[k]));
            written_printed(csv[r].achieved[k], p[k], "achieved", row->frame);
            written_printed(csv[r].target[k], row->target[k], "target", row->frame);
        }
        double e = written_dist(row->target, p);
        assert_near(row->error_after, e, 1e-12 * (1 + e));
        written_printed(csv[r].error_after, e, "error_after", row->frame);
        double rot = 0;
        if (plan->eff[row->eff].orientation) {
            /* The angle of R_target G^T, from the trace, the plain way. */
            const double *R = plan->t[(size_t)f * plan->n_eff + row->eff].R;
            const double *G = pose.G + 9 * plan->eff[row->eff].bone;
            double tr = 0;
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++)
                    tr += R[3 * i + k] * G[3 * i + k];
            double c = (tr - 1) / 2;
            rot = acos(c > 1 ? 1 : (c < -1 ? -1 : c)) * (180 / 3.14159265358979323846);
            /* acos loses digits near 0: a few 1e-6 degrees. */
            assert_near(row->rot_error_after_deg, rot, 1e-5);
            assert_near(csv[r].rot_after, row->rot_error_after_deg,
                        5e-10 * fabs(row->rot_error_after_deg) + 1e-300);
        }
        if (row->status == AMCIK_IK_CONVERGED) {
            assert_string_equal(csv[r].status, "converged");
            wc.converged_rows++;
            wc.worst_converged = fmax(wc.worst_converged, e);
            if (e > tol) {
                print_error("frame %ld, %s: converged, but %.6g from its target in the written file\n",
                            row->frame, plan->eff[row->eff].name, e);
                fail();
            }
            double rot_tol = plan->opts.orientation_tolerance * (180 / 3.14159265358979323846);
            if (rot > rot_tol + 1e-5) {
                print_error("frame %ld, %s: converged, but %.6g degrees from its orientation in the "
                            "written file\n", row->frame, plan->eff[row->eff].name, rot);
                fail();
            }
        }
        /* The largest rotation change of the frame, written against the source. */
        double delta = 0;
        const double *a = amcik_motion_frame(src, f), *b = amcik_motion_frame(&back, f);
        for (int i = 0; i < sk->n_bones; i++)
            for (int k = 0; k < sk->bones[i].n_dof; k++) {
                int c = sk->bones[i].chan_offset + k, ch = sk->bones[i].dof[k];
                if (ch >= AMCIK_CH_RX && ch <= AMCIK_CH_RZ)
                    delta = fmax(delta, fabs(b[c] - a[c]) * to_deg);
            }
        assert_near(row->max_delta_deg, delta, 1e-9 * (1 + delta));
        emax[row->eff] = ecount[row->eff] ? fmax(emax[row->eff], e) : e;
        esum[row->eff] += e;
        ecount[row->eff]++;
        wc.rows++;
    }
    amcik_constraint_summary *sum = calloc((size_t)plan->n_eff + 1, sizeof *sum);
    assert_int_equal(amcik_stats_summarize(plan, rep, sum, &err), AMCIK_OK);
    for (int i = 0; i < plan->n_eff; i++) {
        assert_int_equal(sum[i].frames, ecount[i]);
        if (!ecount[i])
            continue;
        assert_near(sum[i].error_max, emax[i], 1e-12 * (1 + emax[i]));
        assert_near(sum[i].error_mean, esum[i] / (double)ecount[i], 1e-9 * (1 + emax[i]));
    }
    long jf;
    int jb, jd;
    double jump = amcik_extra_jump(sk, src, &back, &jf, &jb, &jd);
    assert_near(rep->max_extra_jump_deg, jump, 0);
    wc.frames_more_digits = rep->frames_more_digits;
    free(sum);
    free(emax);
    free(esum);
    free(ecount);
    free(csv);
    amcik_pose_release(&pose);
    amcik_motion_release(&back);
    free(bytes);
    return wc;
}

/* Every line of the written bytes that differs from the source's bytes
 * differs in a value at the line's written digits: no line is rewritten
 * for a change the file cannot show.  src_text is the source file's bytes;
 * returns how many lines changed. */
static inline long written_changed_lines(const char *src_text, const amcik_motion *out, const amcik_skeleton *sk,
                                  int precision)
{
    size_t len;
    char *bytes = written_bytes(out, sk, precision, &len);
    const char *a = src_text, *b = bytes;
    long changed = 0, f = -1;
    while (*a && *b) {
        const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
        size_t na = ea ? (size_t)(ea - a) : strlen(a), nb = eb ? (size_t)(eb - b) : strlen(b);
        char la[512], lb[512];
        snprintf(la, sizeof la, "%.*s", (int)na, a);
        snprintf(lb, sizeof lb, "%.*s", (int)nb, b);
        char *end;
        long num = strtol(la, &end, 10);
        if (end != la && (*end == '\0' || *end == '\r'))
            f = amcik_motion_find_frame(out, num);
        if (na != nb || memcmp(a, b, na) != 0) {
            char *sa, *sb;
            char *ta = strtok_r(la, " \t\r", &sa), *tb = strtok_r(lb, " \t\r", &sb);
            assert_non_null(ta);
            assert_non_null(tb);
            assert_string_equal(ta, tb);
            int bone = amcik_skeleton_find_bone(sk, tb);
            assert_true(bone >= 0 && f >= 0);
            int d = amcik_motion_line_digits(out, f, bone, precision), differs = 0;
            while ((ta = strtok_r(NULL, " \t\r", &sa)) && (tb = strtok_r(NULL, " \t\r", &sb))) {
                char px[40];
                snprintf(px, sizeof px, "%.*g", d, strtod(ta, NULL));
                differs |= strtod(px, NULL) != strtod(tb, NULL);
            }
            if (!differs) {
                print_error("frame %ld: line rewritten for nothing:\n  %.*s\n  %.*s\n",
                            out->frame_number[f], (int)na, a, (int)nb, b);
                fail();
            }
            changed++;
        }
        a = ea ? ea + 1 : a + na;
        b = eb ? eb + 1 : b + nb;
    }
    assert_true(*a == '\0' && *b == '\0');
    free(bytes);
    return changed;
}

#endif
