/*
 * stats.c - the statistics of a solve (stats.h): per-constraint summaries
 * (mean, RMS, 95th percentile by nearest rank, maximum of the final error;
 * iterations; the worst frame) and their CSV, JSON and human renderings.
 *
 * The figures cannot overflow where the errors do not: the mean is a
 * running mean, the RMS is scaled by the largest error (as hypot is), so
 * errors near 1e308 give finite figures.  What is written is always valid:
 * a JSON number that is not finite is written null (RFC 8259 has no
 * infinity), a CSV field holding a comma, a quote or a line break is
 * quoted with its quotes doubled (RFC 4180).
 */
#include "amcik/stats.h"
#include "amcik/num.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The k-th smallest of v[0 .. n) (k from 0), v reordered: Hoare's
 * selection with the median of three as pivot, linear on average where a
 * sort for one rank costs n log n (2% of a whole solve, with callgrind).
 * The errors are finite, so the order is total. */
static double select_kth(double *v, long n, long k)
{
    long lo = 0, hi = n - 1;
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        double a = v[lo], b = v[mid], c = v[hi];
        double pivot = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
        long i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                double t = v[i];
                v[i++] = v[j];
                v[j--] = t;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break;
    }
    return v[k];
}

void amcik_stats_acc_release(amcik_stats_acc *a)
{
    if (!a)
        return;
    for (int i = 0; a->errs && i < a->n_eff; i++)
        free(a->errs[i]);
    free(a->errs);
    free(a->cap);
    free(a->mean);
    free(a->iters);
    memset(a, 0, sizeof *a);
}

int amcik_stats_acc_init(amcik_stats_acc *a, const amcik_plan *plan, amcik_constraint_summary *out,
                         amcik_error *err)
{
    size_t n = (size_t)(plan->n_eff > 0 ? plan->n_eff : 1);
    memset(a, 0, sizeof *a);
    a->n_eff = plan->n_eff;
    a->sum = out;
    a->errs = calloc(n, sizeof *a->errs);
    a->cap = calloc(n, sizeof *a->cap);
    a->mean = calloc(n, sizeof *a->mean);
    a->iters = calloc(n, sizeof *a->iters);
    if (!a->errs || !a->cap || !a->mean || !a->iters) {
        amcik_stats_acc_release(a);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    for (int i = 0; i < plan->n_eff; i++) {
        memset(&out[i], 0, sizeof out[i]);
        snprintf(out[i].name, sizeof out[i].name, "%s", plan->eff[i].name);
    }
    return AMCIK_OK;
}

int amcik_stats_acc_rows(amcik_stats_acc *a, const amcik_solve_row *rows, long n_rows,
                         amcik_error *err)
{
    for (long r = 0; r < n_rows; r++) {
        const amcik_solve_row *row = &rows[r];
        int i = row->eff;
        amcik_constraint_summary *s = &a->sum[i];
        if (s->frames == a->cap[i]) {
            long cap = a->cap[i] ? 2 * a->cap[i] : 256;
            double *e = realloc(a->errs[i], (size_t)cap * sizeof *e);
            if (!e)
                return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
            a->errs[i] = e;
            a->cap[i] = cap;
        }
        long n = ++s->frames;
        a->errs[i][n - 1] = row->error_after;
        a->mean[i] += (row->error_after - a->mean[i]) / (double)n;
        s->rot_error_mean_deg += (row->rot_error_after_deg - s->rot_error_mean_deg) / (double)n;
        if (row->rot_error_after_deg > s->rot_error_max_deg)
            s->rot_error_max_deg = row->rot_error_after_deg;
        a->iters[i] += row->iterations;
        if (row->iterations > s->iterations_max)
            s->iterations_max = row->iterations;
        if (n == 1 || row->error_after > s->error_max) {
            s->error_max = row->error_after;
            s->worst_frame = row->frame;
        }
        switch (row->status) {
        case AMCIK_IK_CONVERGED:
            s->converged++;
            break;
        case AMCIK_IK_UNREACHABLE:
            s->unreachable++;
            break;
        case AMCIK_IK_MAX_ITERATIONS:
            s->max_iterations++;
            break;
        default:
            s->singular++;
            break;
        }
    }
    return AMCIK_OK;
}

void amcik_stats_acc_finish(amcik_stats_acc *a)
{
    for (int i = 0; i < a->n_eff; i++) {
        amcik_constraint_summary *s = &a->sum[i];
        long n = s->frames;
        if (n == 0)
            continue;
        double *errs = a->errs[i];
        s->error_mean = a->mean[i];
        double ms = 0;
        if (s->error_max > 0) {
            for (long k = 0; k < n; k++) {
                double q = errs[k] / s->error_max;
                ms += q * q;
            }
            s->error_rms = s->error_max * sqrt(ms / (double)n);
        }
        s->iterations_mean = a->iters[i] / (double)n;
        long rank = (long)ceil(0.95 * (double)n);
        s->error_p95 = select_kth(errs, n, rank > 0 ? rank - 1 : 0);
    }
    amcik_stats_acc_release(a);
}

int amcik_stats_summarize(const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_constraint_summary *out, amcik_error *err)
{
    amcik_stats_acc a;
    int rc = amcik_stats_acc_init(&a, plan, out, err);
    if (rc == AMCIK_OK && (rc = amcik_stats_acc_rows(&a, rep->rows, rep->n_rows, err)) != AMCIK_OK)
        amcik_stats_acc_release(&a);
    if (rc == AMCIK_OK)
        amcik_stats_acc_finish(&a);
    return rc;
}

static int check(FILE *fp, amcik_error *err)
{
    if (ferror(fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the statistics");
    return AMCIK_OK;
}

void amcik_csv_field(FILE *fp, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, fp);
        return;
    }
    fputc('"', fp);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', fp);
        fputc(*s, fp);
    }
    fputc('"', fp);
}

void amcik_csv_number(FILE *fp, double x)
{
    if (isfinite(x))
        fprintf(fp, "%.10g", x + 0.0);   /* + 0.0: a negative zero is written 0 */
}

void amcik_stats_write_csv_header(FILE *fp)
{
    fputs("frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,"
          "error_before,error_after,iterations,status,at_limits,max_delta_deg,"
          "orientation_error_before_deg,orientation_error_after_deg\n", fp);
}

/* A CSV number at p ("%.10g", nothing when not finite) with num.h's exact
 * formatter: a row of fprintf() calls cost more than the solve of its
 * frame.  The few values within 1e-10 of DBL_MAX keep snprintf's spelling. */
static char *put_number(char *p, double x)
{
    if (!isfinite(x))
        return p;
    if (fabs(x) < 1e308)
        return p + amcik_format_g(p, x, 10);
    return p + snprintf(p, AMCIK_NUM_BUF, "%.10g", x);
}

static char *put_long(char *p, long v)
{
    char tmp[24];
    int n = 0;
    unsigned long u = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;
    do
        tmp[n++] = (char)('0' + u % 10);
    while ((u /= 10) != 0);
    if (v < 0)
        *p++ = '-';
    while (n)
        *p++ = tmp[--n];
    return p;
}

void amcik_stats_write_csv_rows(FILE *fp, const amcik_plan *plan, const amcik_solve_row *rows,
                                long n_rows)
{
    /* A row: 11 numbers, 3 integers, a status name and the separators. */
    char buf[16 * AMCIK_NUM_BUF + 64];
    for (long r = 0; r < n_rows; r++) {
        const amcik_solve_row *row = &rows[r];
        const amcik_plan_effector *e = &plan->eff[row->eff];
        const double *v[8] = {&row->target[0],   &row->target[1],   &row->target[2],
                              &row->achieved[0], &row->achieved[1], &row->achieved[2],
                              &row->error_before, &row->error_after};
        char *p = put_long(buf, row->frame);
        *p++ = ',';
        fwrite(buf, 1, (size_t)(p - buf), fp);
        amcik_csv_field(fp, e->name);
        p = buf;
        for (int k = 0; k < 8; k++) {
            *p++ = ',';
            p = put_number(p, *v[k]);
        }
        *p++ = ',';
        p = put_long(p, row->iterations);
        *p++ = ',';
        const char *status = amcik_ik_status_name(row->status);
        size_t sl = strlen(status);
        memcpy(p, status, sl);
        p += sl;
        *p++ = ',';
        p = put_long(p, row->at_limits);
        *p++ = ',';
        p = put_number(p, row->max_delta_deg);
        /* Empty for a constraint without orientation: there is none to err. */
        *p++ = ',';
        if (e->orientation)
            p = put_number(p, row->rot_error_before_deg);
        *p++ = ',';
        if (e->orientation)
            p = put_number(p, row->rot_error_after_deg);
        *p++ = '\n';
        fwrite(buf, 1, (size_t)(p - buf), fp);
    }
}

int amcik_stats_write_csv(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_error *err)
{
    amcik_stats_write_csv_header(fp);
    amcik_stats_write_csv_rows(fp, plan, rep->rows, rep->n_rows);
    return check(fp, err);
}

void amcik_json_string(FILE *fp, const char *s)
{
    fputc('"', fp);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(fp, "\\%c", c);
        else if (c < 0x20)
            fprintf(fp, "\\u%04x", c);
        else
            fputc(c, fp);
    }
    fputc('"', fp);
}

void amcik_json_number(FILE *fp, double x, int digits)
{
    if (isfinite(x))
        fprintf(fp, "%.*g", digits, x + 0.0);
    else
        fputs("null", fp);
}

int amcik_stats_write_json(FILE *fp, const amcik_skeleton *sk, const amcik_plan *plan,
                           const amcik_solve_report *rep, const amcik_constraint_summary *sum,
                           const char *extra, amcik_error *err)
{
    double fps = rep->wall_seconds > 0 ? (double)rep->frames_solved / rep->wall_seconds : 0;
    fprintf(fp, "{\n  \"frames\": %ld,\n  \"frames_solved\": %ld,\n", rep->frames, rep->frames_solved);
    fprintf(fp, "  \"wall_seconds\": %.6f,\n  \"frames_per_second\": %.1f,\n", rep->wall_seconds, fps);
    fprintf(fp, "  \"status\": {\"converged\": %ld, \"unreachable\": %ld, \"max_iterations\": %ld, "
                "\"singular\": %ld},\n",
            rep->status_count[AMCIK_IK_CONVERGED], rep->status_count[AMCIK_IK_UNREACHABLE],
            rep->status_count[AMCIK_IK_MAX_ITERATIONS], rep->status_count[AMCIK_IK_SINGULAR]);
    fprintf(fp, "  \"precision\": %d,\n  \"frames_more_digits\": %ld,\n", rep->precision,
            rep->frames_more_digits);
    fputs("  \"max_extra_jump_deg\": ", fp);
    amcik_json_number(fp, rep->max_extra_jump_deg, 6);
    fputs(",\n  \"max_extra_jump_at\": ", fp);
    if (rep->jump_bone >= 0) {
        fprintf(fp, "{\"frame\": %ld, \"bone\": ", rep->jump_frame);
        amcik_json_string(fp, sk->bones[rep->jump_bone].name);
        fputs(", \"channel\": ", fp);
        amcik_json_string(fp, amcik_channel_name(sk->bones[rep->jump_bone].dof[rep->jump_dof]));
        fputs("},\n", fp);
    } else {
        fputs("null,\n", fp);
    }
    fputs("  \"max_extra_accel_deg\": ", fp);
    amcik_json_number(fp, rep->max_extra_accel_deg, 6);
    fputs(",\n  \"max_extra_accel_at\": ", fp);
    if (rep->accel_bone >= 0) {
        fprintf(fp, "{\"frame\": %ld, \"bone\": ", rep->accel_frame);
        amcik_json_string(fp, sk->bones[rep->accel_bone].name);
        fputs(", \"channel\": ", fp);
        amcik_json_string(fp, amcik_channel_name(sk->bones[rep->accel_bone].dof[rep->accel_dof]));
        fputs("},\n", fp);
    } else {
        fputs("null,\n", fp);
    }
    fputs("  \"constraints\": [", fp);
    for (int i = 0; i < plan->n_eff; i++) {
        const amcik_constraint_summary *s = &sum[i];
        fputs(i ? ",\n    {" : "\n    {", fp);
        fputs("\"name\": ", fp);
        amcik_json_string(fp, s->name);
        fprintf(fp, ", \"frames\": %ld, \"converged\": %ld, \"unreachable\": %ld, "
                    "\"max_iterations\": %ld, \"singular\": %ld",
                s->frames, s->converged, s->unreachable, s->max_iterations, s->singular);
        const char *names[4] = {"error_mean", "error_rms", "error_p95", "error_max"};
        const double v[4] = {s->error_mean, s->error_rms, s->error_p95, s->error_max};
        for (int k = 0; k < 4; k++) {
            fprintf(fp, ", \"%s\": ", names[k]);
            amcik_json_number(fp, v[k], 6);
        }
        fputs(", \"orientation_error_mean_deg\": ", fp);
        amcik_json_number(fp, plan->eff[i].orientation && s->frames ? s->rot_error_mean_deg : NAN, 6);
        fputs(", \"orientation_error_max_deg\": ", fp);
        amcik_json_number(fp, plan->eff[i].orientation && s->frames ? s->rot_error_max_deg : NAN, 6);
        fputs(", \"iterations_mean\": ", fp);
        amcik_json_number(fp, s->iterations_mean, 4);
        fprintf(fp, ", \"iterations_max\": %d, \"worst_frame\": %ld}", s->iterations_max,
                s->worst_frame);
    }
    fputs(plan->n_eff ? "\n  ]" : "]", fp);
    if (extra && *extra)
        fprintf(fp, ",\n  %s", extra);
    fputs("\n}\n", fp);
    return check(fp, err);
}

/* A figure of the table: "%*.3g", or "-" where it is not finite. */
static void table_number(FILE *fp, int width, double x)
{
    if (isfinite(x))
        fprintf(fp, " %*.3g", width, x + 0.0);
    else
        fprintf(fp, " %*s", width, "-");
}

void amcik_stats_write_table(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                             const amcik_constraint_summary *sum)
{
    fprintf(fp, "%ld frames, %ld solved in %.3f s; max extra jump ", rep->frames, rep->frames_solved,
            rep->wall_seconds);
    if (isfinite(rep->max_extra_jump_deg))
        fprintf(fp, "%.3g deg", rep->max_extra_jump_deg);
    else
        fputs("- deg", fp);
    if (isfinite(rep->max_extra_accel_deg))
        fprintf(fp, ", max extra acceleration %.3g deg\n", rep->max_extra_accel_deg);
    else
        fputs(", max extra acceleration - deg\n", fp);
    if (plan->n_eff == 0)
        return;
    fprintf(fp, "%-20s %7s %7s %7s %7s %7s %10s %10s %10s %6s %7s\n", "constraint", "frames", "conv",
            "unreach", "maxiter", "singul", "err_mean", "err_p95", "err_max", "iters", "worst");
    for (int i = 0; i < plan->n_eff; i++) {
        const amcik_constraint_summary *s = &sum[i];
        /* A line break or another control character in a name would break
         * the table's lines: shown as '?'. */
        char name[AMCIK_NAME_MAX];
        size_t k = 0;
        for (; s->name[k] && k + 1 < sizeof name; k++)
            name[k] = (unsigned char)s->name[k] < 0x20 || s->name[k] == 0x7f ? '?' : s->name[k];
        name[k] = '\0';
        fprintf(fp, "%-20s %7ld %7ld %7ld %7ld %7ld", name, s->frames, s->converged, s->unreachable,
                s->max_iterations, s->singular);
        table_number(fp, 10, s->error_mean);
        table_number(fp, 10, s->error_p95);
        table_number(fp, 10, s->error_max);
        fprintf(fp, " %6.2f %7ld\n", s->iterations_mean, s->worst_frame);
    }
}

long amcik_stats_unsolved(char *buf, size_t size, const amcik_solve_report *rep)
{
    static const amcik_ik_status order[3] = {AMCIK_IK_UNREACHABLE, AMCIK_IK_MAX_ITERATIONS,
                                             AMCIK_IK_SINGULAR};
    size_t n = 0;
    if (size)
        buf[0] = '\0';
    for (int k = 0; k < 3; k++) {
        long c = rep->status_count[order[k]];
        if (c > 0 && n < size)
            n += (size_t)snprintf(buf + n, size - n, "%s%ld %s", n ? ", " : "", c,
                                  amcik_ik_status_name(order[k]));
    }
    return rep->frames_solved - rep->status_count[AMCIK_IK_CONVERGED];
}
