// fuzz-seeds: tests/fuzz/seeds/retarget-*.txt
/*
 * fuzz_retarget.c - a retarget of a 2-frame clip of the bundled sample
 * (motions/walk.amc on motions/sample.asf): the input is a script, read
 * against the source skeleton, optionally followed by a line "#---asf" and
 * the target skeleton (else the target is the source skeleton itself).
 * Prepared, solved, evaluated, and its summary and contacts written.  As
 * in fuzz_script.c the solver's iterations and passes are capped, and a
 * script with more than two constraints of its own is only prepared.
 */
#include "fuzz.h"
#include "amcik/contacts.h"
#include "amcik/retarget.h"
#include "amcik/script.h"
#include "amcik/stats.h"

#include <stdint.h>

static amcik_skeleton src_sk;
static amcik_motion clip;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_load_skeleton(&src_sk, "motions/sample.asf");
    fuzz_load_clip(&clip, &src_sk, "motions/walk.amc", 2);
    return 0;
}

static const char *find_split(const char *s, size_t n, size_t *at)
{
    static const char mark[] = "\n#---asf\n";
    for (size_t i = 0; i + sizeof mark - 1 <= n; i++)
        if (memcmp(s + i, mark, sizeof mark - 1) == 0) {
            *at = i + 1;
            return s + i + sizeof mark - 1;
        }
    *at = n;
    return NULL;
}

static void run(const amcik_script *sc, const amcik_skeleton *dst)
{
    amcik_retargeting rt;
    amcik_retarget_options ro;
    amcik_retarget_metrics rm;
    amcik_solve_report rep;
    amcik_motion out;
    amcik_error err;
    memset(&rm, 0, sizeof rm);
    memset(&rep, 0, sizeof rep);
    amcik_motion_init(&out);
    amcik_retarget_options_default(&ro);
    ro.target_skeleton = "target.asf";
    int rc = amcik_retarget_prepare(&rt, &src_sk, &clip, dst, sc, &ro, &err);
    if (rc != AMCIK_OK) {
        fuzz_check_failure(rc, &err);
        return;
    }
    amcik_solve_options so = {.threads = 1};
    if (sc->n_constraints > 2) {
        amcik_retarget_release(&rt);
        return;
    }
    if ((rc = amcik_retarget_solve(&rt, &so, &out, &rep, &err)) == AMCIK_OK &&
        (rc = amcik_retarget_evaluate(&rt, &out, &rep, &rm, &err)) == AMCIK_OK) {
        char *json = NULL;
        fuzz_buf w;
        fuzz_buf_open(&w);
        FUZZ_REQUIRE(amcik_retarget_summary_json(&rt, &rm, &json, &err) == AMCIK_OK, "summary: %s",
                     err.msg);
        FUZZ_REQUIRE(amcik_retarget_write_contacts_csv(w.fp, &rt, &rm, &err) == AMCIK_OK,
                     "contacts: %s", err.msg);
        FUZZ_REQUIRE(amcik_amc_write(&out, dst, w.fp, 0, &err) == AMCIK_OK, "motion: %s", err.msg);
        fuzz_buf_close(&w);
        free(w.data);
        free(json);
    }
    if (rc != AMCIK_OK)
        fuzz_check_failure(rc, &err);
    amcik_retarget_metrics_release(&rm);
    amcik_solve_report_release(&rep);
    amcik_motion_release(&out);
    amcik_retarget_release(&rt);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *text = (const char *)data;
    size_t script_len;
    const char *asf = find_split(text, size, &script_len);
    amcik_skeleton dst;
    amcik_script sc;
    amcik_error err;
    amcik_skeleton_init(&dst);
    if (asf) {
        int rc = amcik_asf_parse(&dst, asf, size - (size_t)(asf - text), "target.asf", NULL, NULL,
                                 &err);
        if (rc != AMCIK_OK) {
            fuzz_check_error(rc, &err);
            return 0;
        }
    }
    int rc = amcik_script_parse(&sc, text, script_len, "fuzz.yaml", &src_sk, &err);
    if (rc != AMCIK_OK) {
        fuzz_check_error(rc, &err);
    } else {
        if (sc.solver.max_iterations > 6)
            sc.solver.max_iterations = 6;
        if (sc.solver.coherence_passes > 1)
            sc.solver.coherence_passes = 1;
        if ((rc = amcik_script_resolve_contacts(&sc, &src_sk, &clip, NULL, NULL, &err)))
            fuzz_check_failure(rc, &err);
        else
            run(&sc, asf ? &dst : &src_sk);
        amcik_script_release(&sc);
    }
    amcik_skeleton_release(&dst);
    return 0;
}
