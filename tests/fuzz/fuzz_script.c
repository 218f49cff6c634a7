// fuzz-seeds: tests/data/scripts/*.yaml tests/fuzz/seeds/*.yaml
/*
 * fuzz_script.c - a constraint script parsed against the bundled sample
 * skeleton, checked against a 2-frame clip of motions/walk.amc, planned
 * and, with at most FUZZ_SOLVE_MAX constraints, solved, with its
 * statistics and motion written.  What a solve costs is the user's to
 * spend (max_iterations, coherence_passes, constraints on whole-body
 * chains), so the harness caps the iterations and passes to keep an input
 * under libFuzzer's 1 s under the sanitizers; every other key is used as
 * written, the coherence window included.
 */
#include "fuzz.h"
#include "amcik/contacts.h"
#include "amcik/script.h"
#include "amcik/solve.h"
#include "amcik/stats.h"

#include <stdint.h>

#define FUZZ_SOLVE_MAX 4

static amcik_skeleton sk;
static amcik_motion clip;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_load_skeleton(&sk, "motions/sample.asf");
    fuzz_load_clip(&clip, &sk, "motions/walk.amc", 2);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    amcik_script sc;
    amcik_plan plan;
    amcik_motion out;
    amcik_solve_report rep;
    amcik_error err;
    amcik_plan_init(&plan);
    amcik_motion_init(&out);
    memset(&rep, 0, sizeof rep);
    int rc = amcik_script_parse(&sc, (const char *)data, size, "fuzz.yaml", &sk, &err);
    if (rc != AMCIK_OK) {
        fuzz_check_error(rc, &err);
        return 0;
    }
    if (sc.solver.max_iterations > 6)
        sc.solver.max_iterations = 6;
    if (sc.solver.coherence_passes > 2)
        sc.solver.coherence_passes = 2;
    if ((rc = amcik_script_check_motion(&sc, &clip, &err)) == AMCIK_OK &&
        (rc = amcik_script_resolve_contacts(&sc, &sk, &clip, NULL, NULL, &err)) == AMCIK_OK &&
        (rc = amcik_plan_from_script(&plan, &sk, &sc, &clip, &err)) == AMCIK_OK &&
        sc.n_constraints <= FUZZ_SOLVE_MAX) {
        amcik_solve_options so = {.threads = 1};
        rc = amcik_solve_run(&sk, &plan, &clip, &out, &so, &rep, &err);
        if (rc == AMCIK_OK) {
            fuzz_buf w;
            fuzz_buf_open(&w);
            FUZZ_REQUIRE(amcik_stats_write_csv(w.fp, &plan, &rep, &err) == AMCIK_OK,
                         "statistics: %s", err.msg);
            FUZZ_REQUIRE(amcik_amc_write(&out, &sk, w.fp, 0, &err) == AMCIK_OK, "motion: %s",
                         err.msg);
            fuzz_buf_close(&w);
            free(w.data);
        }
    }
    if (rc != AMCIK_OK)
        fuzz_check_failure(rc, &err);
    amcik_solve_report_release(&rep);
    amcik_motion_release(&out);
    amcik_plan_release(&plan);
    amcik_script_release(&sc);
    return 0;
}
