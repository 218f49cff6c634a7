/*
 * stats.c - the statistics of a solve (stats.h): per-constraint summaries
 * (mean, RMS, 95th percentile by nearest rank, maximum of the final error;
 * iterations; the worst frame) and their CSV, JSON and human renderings.
 */
#include "amcik/stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int amcik_stats_summarize(const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_constraint_summary *out, amcik_error *err)
{
    double *errs = malloc((size_t)(rep->n_rows > 0 ? rep->n_rows : 1) * sizeof *errs);
    if (!errs)
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    for (int i = 0; i < plan->n_eff; i++) {
        amcik_constraint_summary *s = &out[i];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "%s", plan->eff[i].name);
        double sum = 0, sum2 = 0, iters = 0;
        long n = 0;
        for (long r = 0; r < rep->n_rows; r++) {
            const amcik_solve_row *row = &rep->rows[r];
            if (row->eff != i)
                continue;
            errs[n++] = row->error_after;
            sum += row->error_after;
            sum2 += row->error_after * row->error_after;
            iters += row->iterations;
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
        s->frames = n;
        if (n == 0)
            continue;
        s->error_mean = sum / (double)n;
        s->error_rms = sqrt(sum2 / (double)n);
        s->iterations_mean = iters / (double)n;
        qsort(errs, (size_t)n, sizeof *errs, cmp_double);
        long rank = (long)ceil(0.95 * (double)n);
        s->error_p95 = errs[rank > 0 ? rank - 1 : 0];
    }
    free(errs);
    return AMCIK_OK;
}

static int check(FILE *fp, amcik_error *err)
{
    if (ferror(fp))
        return amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "error writing the statistics");
    return AMCIK_OK;
}

int amcik_stats_write_csv(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                          amcik_error *err)
{
    fputs("frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,"
          "error_before,error_after,iterations,status,at_limits,max_delta_deg\n", fp);
    for (long r = 0; r < rep->n_rows; r++) {
        const amcik_solve_row *row = &rep->rows[r];
        fprintf(fp, "%ld,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%s,%d,%.10g\n",
                row->frame, plan->eff[row->eff].name, row->target[0] + 0.0, row->target[1] + 0.0,
                row->target[2] + 0.0, row->achieved[0] + 0.0, row->achieved[1] + 0.0,
                row->achieved[2] + 0.0, row->error_before, row->error_after, row->iterations,
                amcik_ik_status_name(row->status), row->at_limits, row->max_delta_deg);
    }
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
    fprintf(fp, "  \"max_extra_jump_deg\": %.6g,\n", rep->max_extra_jump_deg);
    fputs("  \"max_extra_jump_at\": ", fp);
    if (rep->jump_bone >= 0) {
        fprintf(fp, "{\"frame\": %ld, \"bone\": ", rep->jump_frame);
        amcik_json_string(fp, sk->bones[rep->jump_bone].name);
        fputs(", \"channel\": ", fp);
        amcik_json_string(fp, amcik_channel_name(sk->bones[rep->jump_bone].dof[rep->jump_dof]));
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
                    "\"max_iterations\": %ld, \"singular\": %ld, ",
                s->frames, s->converged, s->unreachable, s->max_iterations, s->singular);
        fprintf(fp, "\"error_mean\": %.6g, \"error_rms\": %.6g, \"error_p95\": %.6g, "
                    "\"error_max\": %.6g, ",
                s->error_mean, s->error_rms, s->error_p95, s->error_max);
        fprintf(fp, "\"iterations_mean\": %.4g, \"iterations_max\": %d, \"worst_frame\": %ld}",
                s->iterations_mean, s->iterations_max, s->worst_frame);
    }
    fputs(plan->n_eff ? "\n  ]" : "]", fp);
    if (extra && *extra)
        fprintf(fp, ",\n  %s", extra);
    fputs("\n}\n", fp);
    return check(fp, err);
}

void amcik_stats_write_table(FILE *fp, const amcik_plan *plan, const amcik_solve_report *rep,
                             const amcik_constraint_summary *sum)
{
    fprintf(fp, "%ld frames, %ld solved in %.3f s; max extra jump %.3g deg\n", rep->frames,
            rep->frames_solved, rep->wall_seconds, rep->max_extra_jump_deg);
    if (plan->n_eff == 0)
        return;
    fprintf(fp, "%-20s %7s %7s %7s %10s %10s %10s %6s %7s\n", "constraint", "frames", "conv",
            "unreach", "err_mean", "err_p95", "err_max", "iters", "worst");
    for (int i = 0; i < plan->n_eff; i++) {
        const amcik_constraint_summary *s = &sum[i];
        fprintf(fp, "%-20s %7ld %7ld %7ld %10.3g %10.3g %10.3g %6.2f %7ld\n", s->name, s->frames,
                s->converged, s->unreachable, s->error_mean, s->error_p95, s->error_max,
                s->iterations_mean, s->worst_frame);
    }
}
