/*
 * test_solve.c - the per-frame driver: each target kind's semantics checked
 * by FK of the output, pins holding still, blending, byte-identical
 * passthrough, thread-count independence, statistics that match a
 * recomputation, and the real-data criterion of the solve issue (both feet
 * pinned where the source feet are nearly still, both hands lifted by 2).
 * The figures are re-checked from the written bytes (written.h): every
 * achieved value against the forward kinematics of the file read back, every
 * converged row within the tolerance there, and no line rewritten for a
 * change its digits cannot show; also with 65 and 100 constraints, and the
 * progress callback's count.
 */
#include "helpers.h"
#include "written.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/bigmem.h"
#include "amcik/fk.h"
#include "amcik/script.h"
#include "amcik/solve.h"
#include "amcik/pool.h"
#include "amcik/stats.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (3.14159265358979323846 / 180.0)

typedef struct fixture {
    amcik_skeleton sk;
    amcik_motion src;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    amcik_error err;
    assert_int_equal(amcik_asf_load(&fx->sk, amcik_test_data("../../motions/sample.asf"), NULL, NULL, &err),
                     AMCIK_OK);
    assert_int_equal(amcik_amc_load(&fx->src, &fx->sk, amcik_test_data("../../motions/walk.amc"), &err),
                     AMCIK_OK);
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    amcik_motion_release(&fx->src);
    amcik_skeleton_release(&fx->sk);
    free(fx);
    return 0;
}

typedef struct run {
    amcik_script sc;
    amcik_plan plan;
    amcik_motion out;
    amcik_solve_report rep;
} run;

/* threads from pool when not NULL, else from threads the solve starts. */
static void solve_text_with(const amcik_skeleton *sk, const amcik_motion *src, const char *text,
                            int threads, int precision, amcik_pool *pool, run *r)
{
    amcik_error err;
    amcik_error_clear(&err);
    int rc = amcik_script_parse(&r->sc, text, strlen(text), "test.yaml", sk, &err);
    if (rc)
        print_error("%s:%ld:%ld: %s\n", err.path, err.line, err.column, err.msg);
    assert_int_equal(rc, AMCIK_OK);
    assert_int_equal(amcik_script_check_motion(&r->sc, src, &err), AMCIK_OK);
    assert_int_equal(amcik_plan_from_script(&r->plan, sk, &r->sc, src, &err), AMCIK_OK);
    amcik_solve_options so = {.threads = threads, .precision = precision, .pool = pool};
    assert_int_equal(amcik_solve_run(sk, &r->plan, src, &r->out, &so, &r->rep, &err), AMCIK_OK);
}

static void solve_text_at(const amcik_skeleton *sk, const amcik_motion *src, const char *text,
                          int threads, int precision, run *r)
{
    solve_text_with(sk, src, text, threads, precision, NULL, r);
}

static void solve_text(const amcik_skeleton *sk, const amcik_motion *src, const char *text,
                       int threads, run *r)
{
    solve_text_at(sk, src, text, threads, 0, r);
}

static void run_release(run *r)
{
    amcik_solve_report_release(&r->rep);
    amcik_motion_release(&r->out);
    amcik_plan_release(&r->plan);
    amcik_script_release(&r->sc);
}

/* End of bone b in frame f of motion m. */
static void bone_end(const amcik_skeleton *sk, const amcik_motion *m, long f, int b, double p[3],
                     double G[9])
{
    amcik_pose pose;
    amcik_error err;
    assert_int_equal(amcik_pose_init(&pose, sk, &err), AMCIK_OK);
    amcik_fk(sk, amcik_motion_frame(m, f), m->angle_rad ? 1.0 : DEG, &pose);
    memcpy(p, pose.end + 3 * b, 3 * sizeof(double));
    if (G)
        memcpy(G, pose.G + 9 * b, 9 * sizeof(double));
    amcik_pose_release(&pose);
}

static long frame_index(const amcik_motion *m, long num)
{
    long f = amcik_motion_find_frame(m, num);
    assert_true(f >= 0);
    return f;
}

static void test_position_target(void **state)
{
    fixture *fx = *state;
    int b = amcik_skeleton_find_bone(&fx->sk, "rhand");
    double s[3], t[3];
    bone_end(&fx->sk, &fx->src, frame_index(&fx->src, 15), b, s, NULL);
    t[0] = s[0] + 0.5;
    t[1] = s[1] + 1.0;
    t[2] = s[2] + 0.5;
    char text[512];
    snprintf(text, sizeof text,
             "version: 1\nconstraints:\n"
             "  - {name: reach, effector: rhand, chain: rclavicle, frames: \"10-20\", "
             "position: [%.17g, %.17g, %.17g]}\n", t[0], t[1], t[2]);
    run r = {0};
    solve_text(&fx->sk, &fx->src, text, 1, &r);
    for (long num = 10; num <= 20; num++) {
        double p[3];
        bone_end(&fx->sk, &r.out, frame_index(&r.out, num), b, p, NULL);
        for (int c = 0; c < 3; c++)
            assert_near(p[c], t[c], 1e-4);
    }
    assert_int_equal(r.rep.n_rows, 11);
    assert_int_equal(r.rep.frames_solved, 11);
    /* The rows are the window's row slots, compacted in place. */
    assert_int_equal(r.rep.rows_map, (size_t)fx->src.n_frames * sizeof(amcik_solve_row));
    assert_int_equal(r.plan.t_map, (size_t)fx->src.n_frames * sizeof(amcik_plan_target));
    run_release(&r);
}

/* A clip's targets in huge pages (bigmem.h), zeroed, released with their
 * size (ASan or glibc stops a free() of them). */
static void test_big_plan(void **state)
{
    (void)state;
    amcik_plan p;
    amcik_error err;
    const long n = 20000;
    assert_int_equal(amcik_plan_alloc(&p, 4, n, 62, &err), AMCIK_OK);
    assert_int_equal(p.t_map, (size_t)(4 * n) * sizeof(amcik_plan_target));
    assert_true(p.t_map >= AMCIK_BIG_MIN);
    assert_int_equal(p.t[4 * n - 1].active, 0);
    p.t[4 * n - 1].active = 1;
    amcik_plan_release(&p);
    assert_null(p.t);
    assert_int_equal(p.t_map, 0);
}

static void test_offset_and_orientation(void **state)
{
    fixture *fx = *state;
    run r = {0};
    solve_text(&fx->sk, &fx->src,
               "version: 1\nconstraints:\n"
               "  - {name: lift, effector: rfoot, chain: rfemur, offset: [0, 0.7, 0.3], "
               "orientation: source}\n", 2, &r);
    int b = amcik_skeleton_find_bone(&fx->sk, "rfoot");
    for (long f = 0; f < fx->src.n_frames; f += 7) {
        double p[3], q[3], G[9], H[9];
        bone_end(&fx->sk, &fx->src, f, b, p, G);
        bone_end(&fx->sk, &r.out, f, b, q, H);
        assert_near(q[0], p[0], 1e-4);
        assert_near(q[1], p[1] + 0.7, 1e-4);
        assert_near(q[2], p[2] + 0.3, 1e-4);
        for (int k = 0; k < 9; k++)
            assert_near(H[k], G[k], 1e-3);
    }
    run_release(&r);
}

/* pin: first holds the source's position of the first frame of each range;
 * mean holds the mean over the range. */
static void test_pins(void **state)
{
    fixture *fx = *state;
    int b = amcik_skeleton_find_bone(&fx->sk, "ltoes");
    for (int mean = 0; mean < 2; mean++) {
        run r = {0};
        char text[512];
        snprintf(text, sizeof text,
                 "version: 1\nconstraints:\n"
                 "  - {name: plant, effector: ltoes, chain: lfemur, frames: [\"30-40\", \"100-110\"], "
                 "pin: %s}\n", mean ? "mean" : "first");
        solve_text(&fx->sk, &fx->src, text, 2, &r);
        long ranges[2][2] = {{30, 40}, {100, 110}};
        for (int k = 0; k < 2; k++) {
            double want[3] = {0, 0, 0}, p[3];
            if (mean) {
                for (long num = ranges[k][0]; num <= ranges[k][1]; num++) {
                    bone_end(&fx->sk, &fx->src, frame_index(&fx->src, num), b, p, NULL);
                    for (int c = 0; c < 3; c++)
                        want[c] += p[c] / 11.0;
                }
            } else {
                bone_end(&fx->sk, &fx->src, frame_index(&fx->src, ranges[k][0]), b, want, NULL);
            }
            for (long num = ranges[k][0]; num <= ranges[k][1]; num++) {
                bone_end(&fx->sk, &r.out, frame_index(&r.out, num), b, p, NULL);
                for (int c = 0; c < 3; c++)
                    assert_near(p[c], want[c], 1e-4);
            }
        }
        assert_int_equal(r.rep.n_rows, 22);
        run_release(&r);
    }
}

static void test_keys(void **state)
{
    fixture *fx = *state;
    int b = amcik_skeleton_find_bone(&fx->sk, "head");
    /* Keys near the source's own path (the walk moves on), offset a little. */
    double key[3][3], off[3][3] = {{0, 0, 0}, {0.6, -0.3, 0.3}, {0.3, 0, 0.6}};
    for (int k = 0; k < 3; k++) {
        bone_end(&fx->sk, &fx->src, frame_index(&fx->src, 1 + 20 * k), b, key[k], NULL);
        for (int c = 0; c < 3; c++)
            key[k][c] += off[k][c];
    }
    for (int smooth = 0; smooth < 2; smooth++) {
        run r = {0};
        char text[1024];
        snprintf(text, sizeof text,
                 "version: 1\nconstraints:\n"
                 "  - {name: path, effector: head, chain: lowerback, frames: \"1-60\", interpolation: %s,\n"
                 "     keys: [{frame: 1, position: [%.17g, %.17g, %.17g]},\n"
                 "            {frame: 21, position: [%.17g, %.17g, %.17g]},\n"
                 "            {frame: 41, position: [%.17g, %.17g, %.17g]}]}\n",
                 smooth ? "smooth" : "linear", key[0][0], key[0][1], key[0][2], key[1][0], key[1][1],
                 key[1][2], key[2][0], key[2][1], key[2][2]);
        solve_text(&fx->sk, &fx->src, text, 1, &r);
        for (long i = 0; i < r.rep.n_rows; i++) {
            const amcik_solve_row *row = &r.rep.rows[i];
            if (row->frame == 1 || row->frame == 21 || row->frame == 41)
                for (int c = 0; c < 3; c++)
                    assert_near(row->target[c], key[(row->frame - 1) / 20][c], 1e-12);
            if (!smooth && row->frame == 11)
                for (int c = 0; c < 3; c++)
                    assert_near(row->target[c], (key[0][c] + key[1][c]) / 2, 1e-12);
            if (row->frame > 41)   /* held after the last key */
                for (int c = 0; c < 3; c++)
                    assert_near(row->target[c], key[2][c], 1e-12);
            if (row->error_after > 1e-4)
                print_error("frame %ld: error %g (%s)\n", row->frame, row->error_after,
                            amcik_ik_status_name(row->status));
            assert_true(row->error_after <= 1e-4);
        }
        if (smooth) {
            /* C1 at the key of frame 21: second-order one-sided slopes agree to
             * O(h^2) (the linear path's kink there is 0.045 a frame). */
            const amcik_solve_row *q = r.rep.rows;
            double left = (3 * q[20].target[0] - 4 * q[19].target[0] + q[18].target[0]) / 2;
            double right = (-3 * q[20].target[0] + 4 * q[21].target[0] - q[22].target[0]) / 2;
            assert_near(left, right, 2e-3);
            assert_true(fabs(r.rep.rows[10].target[0] - (key[0][0] + key[1][0]) / 2) > 1e-3);
        }
        run_release(&r);
    }
}

/* above: the toes never end below the floor; frames where the source is
 * above it are untouched. */
static void test_above(void **state)
{
    fixture *fx = *state;
    int b = amcik_skeleton_find_bone(&fx->sk, "ltoes");
    double floor = 0.4;
    run r = {0};
    solve_text(&fx->sk, &fx->src,
               "version: 1\nconstraints:\n"
               "  - {name: floor, effector: ltoes, chain: lfemur, above: 0.4}\n", 2, &r);
    long acted = 0;
    for (long f = 0; f < fx->src.n_frames; f++) {
        double p[3], s[3];
        bone_end(&fx->sk, &r.out, f, b, p, NULL);
        bone_end(&fx->sk, &fx->src, f, b, s, NULL);
        assert_true(p[1] >= floor - 1e-4);
        if (s[1] >= floor) {
            assert_memory_equal(amcik_motion_frame(&r.out, f), amcik_motion_frame(&fx->src, f),
                                (size_t)fx->sk.n_channels * sizeof(double));
        } else {
            acted++;
        }
    }
    assert_true(acted > 0);
    assert_int_equal(r.rep.n_rows, acted);
    run_release(&r);
}

/* A constraint switched on mid-clip: blending keeps the extra jump small. */
static void test_blend(void **state)
{
    fixture *fx = *state;
    double jump[2];
    for (int k = 0; k < 2; k++) {
        run r = {0};
        char text[512];
        /* Coherence off: it would smooth the switch itself and hide what
         * blending does. */
        snprintf(text, sizeof text,
                 "version: 1\nsolver: {coherence: 0}\nconstraints:\n"
                 "  - {name: lift, effector: lhand, chain: lclavicle, frames: \"50-150\", "
                 "offset: [0, 1.5, 1.0], blend: %d}\n", k ? 12 : 0);
        solve_text(&fx->sk, &fx->src, text, 2, &r);
        jump[k] = r.rep.max_extra_jump_deg;
        run_release(&r);
    }
    assert_true(jump[0] > 5.0);
    assert_true(jump[1] < jump[0] / 3);
    assert_true(jump[1] < 5.0);
}

/* Frames without a constraint are written byte for byte; in a solved frame
 * only the moved bones' lines change. */
static void test_passthrough(void **state)
{
    fixture *fx = *state;
    run r = {0};
    solve_text(&fx->sk, &fx->src,
               "version: 1\nconstraints:\n"
               "  - {name: lift, effector: rfoot, chain: rtibia, frames: \"5-6\", offset: [0, 0.3, 0]}\n",
               1, &r);
    char *a = NULL, *b = NULL;
    size_t la = 0, lb = 0;
    FILE *fa = open_memstream(&a, &la), *fb = open_memstream(&b, &lb);
    amcik_error err;
    assert_int_equal(amcik_amc_write(&fx->src, &fx->sk, fa, 0, &err), AMCIK_OK);
    assert_int_equal(amcik_amc_write(&r.out, &fx->sk, fb, 0, &err), AMCIK_OK);
    fclose(fa);
    fclose(fb);
    /* Compare line by line: only rtibia and rfoot lines of frames 5 and 6. */
    long changed = 0;
    char *sa = a, *sb = b;
    while (*sa && *sb) {
        char *ea = strchr(sa, '\n'), *eb = strchr(sb, '\n');
        size_t na = (size_t)(ea - sa), nb = (size_t)(eb - sb);
        if (na != nb || memcmp(sa, sb, na) != 0) {
            changed++;
            assert_true(strncmp(sa, "rtibia ", 7) == 0 || strncmp(sa, "rfoot ", 6) == 0);
        }
        sa = ea + 1;
        sb = eb + 1;
    }
    assert_true(changed >= 2 && changed <= 4);
    free(a);
    free(b);
    run_release(&r);
}

/* Frames follow their predecessor, in blocks (the walk's 360 frames are
 * two, the second after a lead-in): the same bytes for 1, 2, 3 and 5
 * threads, and for 3 of a pool of 5 made before. */
static void test_threads_identical(void **state)
{
    fixture *fx = *state;
    const char *text =
        "version: 1\nroot: {translate: [y]}\nconstraints:\n"
        "  - {name: lplant, effector: ltoes, chain: lfemur, frames: \"20-60\", pin: first, blend: 4}\n"
        "  - {name: rlift, effector: rhand, chain: rclavicle, offset: [0, 1, 0]}\n"
        "  - {name: floor, effector: rtoes, chain: rfemur, above: 0.2}\n";
    static const int threads[5] = {1, 2, 3, 5, 3};
    run r[5];
    memset(r, 0, sizeof r);
    char *bytes[5];
    size_t len[5];
    amcik_pool *pool;
    amcik_error err;
    assert_int_equal(amcik_pool_new(&pool, 5, &err), AMCIK_OK);
    assert_true(fx->src.n_frames > amcik_solve_block(AMCIK_VELOCITY_PRIOR_DEFAULT));
    for (int t = 0; t < 5; t++) {
        /* Precision 4: more frames settle at more digits, which must not
         * depend on the threads either. */
        solve_text_with(&fx->sk, &fx->src, text, threads[t], 4, t == 4 ? pool : NULL, &r[t]);
        bytes[t] = written_bytes(&r[t].out, &fx->sk, 4, &len[t]);
    }
    assert_true(amcik_pool_jobs(pool) > 0);
    amcik_pool_free(pool);
    assert_true(r[0].rep.frames_more_digits > 0);
    size_t n = (size_t)fx->src.n_frames * (size_t)fx->sk.n_channels * sizeof(double);
    size_t lines = (size_t)fx->src.n_frames * (size_t)fx->sk.n_bones;
    for (int t = 1; t < 5; t++) {
        assert_memory_equal(r[0].out.values, r[t].out.values, n);
        assert_memory_equal(r[0].out.digits, r[t].out.digits, lines);
        assert_memory_equal(r[0].out.dirty, r[t].out.dirty, lines);
        assert_int_equal(r[0].rep.n_rows, r[t].rep.n_rows);
        assert_memory_equal(r[0].rep.rows, r[t].rep.rows, (size_t)r[0].rep.n_rows * sizeof *r[0].rep.rows);
        assert_int_equal(r[0].rep.frames_more_digits, r[t].rep.frames_more_digits);
        assert_int_equal(len[0], len[t]);
        assert_memory_equal(bytes[0], bytes[t], len[0]);
    }
    for (int t = 0; t < 5; t++) {
        free(bytes[t]);
        run_release(&r[t]);
    }
}

/* Blocks join without a step: each block after its lead-in, the frames
 * after a join solved again from a crossfade of the two blocks' runs
 * within the rate limit.  Blocks of 40 frames against one block for the
 * whole walk, both hands lifted with the spine (a large correction, the
 * spine near its limits: the two runs do not meet by the join): the same
 * statuses, and no step beyond max_jump anywhere, at the joins neither. */
static void test_blocks_join(void **state)
{
    fixture *fx = *state;
    const char *text =
        "version: 1\nconstraints:\n"
        "  - {name: l, effector: lhand, chain: lowerback, offset: [0, 2, 0]}\n"
        "  - {name: r, effector: rhand, chain: lowerback, offset: [0, 2, 0]}\n";
    assert_int_equal(amcik_solve_lead_in(AMCIK_VELOCITY_PRIOR_DEFAULT), 31);   /* 0.8^31 = 9.9e-4 */
    assert_int_equal(amcik_solve_block(AMCIK_VELOCITY_PRIOR_DEFAULT), 256);
    assert_int_equal(amcik_solve_lead_in(0), 0);
    assert_int_equal(amcik_solve_block(0.99), 4 * amcik_solve_lead_in(0.99));
    run seq = {0}, blk = {0};
    amcik_error err;
    assert_int_equal(amcik_script_parse(&seq.sc, text, strlen(text), "t.yaml", &fx->sk, &err), AMCIK_OK);
    assert_int_equal(amcik_plan_from_script(&seq.plan, &fx->sk, &seq.sc, &fx->src, &err), AMCIK_OK);
    amcik_solve_options one = {.threads = 2, .block = fx->src.n_frames};
    amcik_solve_options many = {.threads = 3, .block = 40};
    assert_int_equal(amcik_solve_run(&fx->sk, &seq.plan, &fx->src, &seq.out, &one, &seq.rep, &err), AMCIK_OK);
    assert_int_equal(amcik_solve_run(&fx->sk, &seq.plan, &fx->src, &blk.out, &many, &blk.rep, &err), AMCIK_OK);
    print_message("blocks of 40: extra jump %.4g deg, one block %.4g deg; %ld and %ld frames converged\n",
                  blk.rep.max_extra_jump_deg, seq.rep.max_extra_jump_deg,
                  blk.rep.status_count[AMCIK_IK_CONVERGED], seq.rep.status_count[AMCIK_IK_CONVERGED]);
    assert_true(blk.rep.max_extra_jump_deg <= AMCIK_MAX_JUMP_DEFAULT + 0.1);
    assert_int_equal(blk.rep.n_rows, seq.rep.n_rows);
    for (long i = 0; i < seq.rep.n_rows; i++)
        assert_int_equal(blk.rep.rows[i].status, seq.rep.rows[i].status);
    written_recheck(&fx->sk, &seq.plan, &fx->src, &blk.out, &blk.rep, AMCIK_AMC_PRECISION);
    amcik_solve_report_release(&blk.rep);
    amcik_motion_release(&blk.out);
    run_release(&seq);
}

/* The extra jump compares steps modulo 360 degrees: 179 -> -179 is a step
 * of 2, in degrees and in radians. */
static void test_extra_jump_wraps(void **state)
{
    (void)state;
    amcik_test_bone bones[] = {{"arm", 0, {1, 0, 0}, 1, {0, 0, 0}, NULL, "rx"}};
    for (int rad = 0; rad < 2; rad++) {
        amcik_skeleton sk;
        amcik_test_build(&sk, bones, 1, "tx ty tz rx ry rz", NULL, NULL, NULL, rad);
        amcik_motion a, b;
        amcik_error err;
        assert_int_equal(amcik_motion_create(&a, &sk, 3, 1, rad, NULL, &err), AMCIK_OK);
        assert_int_equal(amcik_motion_create(&b, &sk, 3, 1, rad, NULL, &err), AMCIK_OK);
        double u = rad ? DEG : 1;
        int c = sk.bones[1].chan_offset;
        const double va[3] = {170, 175, 180}, vb[3] = {179, -179, -171};
        for (long f = 0; f < 3; f++) {
            amcik_motion_frame(&a, f)[c] = va[f] * u;
            amcik_motion_frame(&b, f)[c] = vb[f] * u;
        }
        long frame;
        int bone, dof;
        /* Steps: a 5 and 5, b 2 and 8: the extra is 3, at the second step. */
        assert_near(amcik_extra_jump(&sk, &a, &b, &frame, &bone, &dof), 3, 1e-9);
        assert_int_equal(frame, 3);
        assert_int_equal(bone, 1);
        assert_int_equal(dof, 0);
        amcik_motion_release(&a);
        amcik_motion_release(&b);
        amcik_skeleton_release(&sk);
    }
}

/* The extra acceleration: a zigzag (a correction that takes turns, +2 and
 * -2 degrees, frame after frame) has no extra jump beyond 2 but an extra
 * change of step of 4; a smooth ramp of the same size has none. */
static void test_extra_accel(void **state)
{
    (void)state;
    amcik_test_bone bones[] = {{"arm", 0, {1, 0, 0}, 1, {0, 0, 0}, NULL, "rx"}};
    amcik_skeleton sk;
    amcik_test_build(&sk, bones, 1, "tx ty tz rx ry rz", NULL, NULL, NULL, 0);
    amcik_motion a, zig, ramp;
    amcik_error err;
    assert_int_equal(amcik_motion_create(&a, &sk, 6, 1, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_create(&zig, &sk, 6, 1, 0, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_motion_create(&ramp, &sk, 6, 1, 0, NULL, &err), AMCIK_OK);
    int c = sk.bones[1].chan_offset;
    for (long f = 0; f < 6; f++) {
        amcik_motion_frame(&a, f)[c] = 178 + 1.0 * (double)f;   /* crosses 180 */
        amcik_motion_frame(&zig, f)[c] = amcik_motion_frame(&a, f)[c] + (f % 2 ? 1 : -1);
        amcik_motion_frame(&ramp, f)[c] = amcik_motion_frame(&a, f)[c] + 0.5 * (double)f;
        if (amcik_motion_frame(&a, f)[c] > 180)
            amcik_motion_frame(&a, f)[c] -= 360;
    }
    long frame;
    int bone, dof;
    assert_near(amcik_extra_accel(&sk, &a, &zig, &frame, &bone, &dof), 4, 1e-9);
    assert_int_equal(frame, 2);
    assert_int_equal(bone, 1);
    assert_near(amcik_extra_accel(&sk, &a, &ramp, &frame, &bone, &dof), 0, 1e-9);
    amcik_motion_release(&a);
    amcik_motion_release(&zig);
    amcik_motion_release(&ramp);
    amcik_skeleton_release(&sk);
}

/* The demo job (configs/demo-walk.yaml on the bundled walk: both feet
 * planted, both hands lifted through the spine) comes out smooth: its
 * extra change of step stays near the source's own.  A start on the edge
 * of the rate box once made it zigzag there (lradius rx: 146 frames taking
 * turns, 5.6 degrees). */
static void test_demo_smooth(void **state)
{
    const fixture *fx = *state;
    size_t len;
    char *text = amcik_test_slurp(amcik_test_data("../../configs/demo-walk.yaml"), &len);
    run r;
    solve_text(&fx->sk, &fx->src, text, 2, &r);
    print_message("demo walk: max extra jump %.3f deg, max extra acceleration %.3f deg\n",
                  r.rep.max_extra_jump_deg, r.rep.max_extra_accel_deg);
    assert_true(r.rep.max_extra_jump_deg <= 4.0 + 1e-9);
    assert_true(r.rep.max_extra_accel_deg <= 1.5);
    run_release(&r);
    free(text);
}

/* The rate limit: a target that jumps while its chain is being solved (a
 * second constraint taking over the hand the frame after the first) cannot
 * make the output jump more than max_jump degrees a frame beyond the
 * source: the frames it takes are reported unreachable; max_jump: 0 lifts
 * the limit.  A constraint that switches on with nothing solved the frame
 * before still starts where it says (blend is what eases that); b runs to
 * the clip's last frame, so nothing switches off. */
static void test_rate_limit(void **state)
{
    fixture *fx = *state;
    static const char *const texts[3] = {
        "version: 1\nconstraints:\n"
        "  - {name: a, effector: lhand, chain: lclavicle, frames: \"50-99\", offset: [0, 0.3, 0], blend: 10}\n"
        "  - {name: b, effector: lhand, chain: lclavicle, frames: \"100-360\", offset: [0.6, 0.8, 0]}\n",
        "version: 1\nsolver: {max_jump: 0}\nconstraints:\n"
        "  - {name: a, effector: lhand, chain: lclavicle, frames: \"50-99\", offset: [0, 0.3, 0], blend: 10}\n"
        "  - {name: b, effector: lhand, chain: lclavicle, frames: \"100-360\", offset: [0.6, 0.8, 0]}\n",
        "version: 1\nconstraints:\n"
        "  - {name: b, effector: lhand, chain: lclavicle, frames: \"100-360\", offset: [0.6, 0.8, 0]}\n"};
    double jump[3];
    long unreachable[3];
    for (int k = 0; k < 3; k++) {
        run r = {0};
        solve_text(&fx->sk, &fx->src, texts[k], 2, &r);
        jump[k] = r.rep.max_extra_jump_deg;
        unreachable[k] = r.rep.status_count[AMCIK_IK_UNREACHABLE];
        for (long i = 0; i < r.rep.n_rows; i++)
            if (r.rep.rows[i].frame == 100 && k == 2)
                assert_true(r.rep.rows[i].error_after <= 1e-4);
        run_release(&r);
    }
    print_message("a hand target hopping 0.6 across and 0.5 up: extra jump %.2f deg within max_jump 4 "
                  "(%ld frames unreachable), %.2f deg without; switched on from nothing: %.2f deg\n",
                  jump[0], unreachable[0], jump[1], jump[2]);
    assert_true(jump[1] > 8);
    assert_true(jump[0] <= AMCIK_MAX_JUMP_DEFAULT + 1e-3);
    assert_true(unreachable[0] > 0);
    assert_int_equal(unreachable[1], 0);
    assert_true(jump[2] > 8);
    assert_int_equal(unreachable[2], 0);
}

/* Natural joint use: lifting a hand through the clavicle, the anatomical
 * stiffness (wrist and hand 0.7) leaves the correction to the shoulder and
 * the elbow; with every bone free (stiffness: none) the wrist and the hand
 * take more of it.  The share: the sum over frames of |change| in degrees
 * of the wrist and hand channels over that of the whole chain's. */
static void test_stiffness_share(void **state)
{
    fixture *fx = *state;
    static const char *const texts[2] = {
        "version: 1\nconstraints:\n"
        "  - {name: lift, effector: rhand, chain: rclavicle, offset: [0, 1.7717, 0]}\n",
        "version: 1\nsolver: {stiffness: none}\nconstraints:\n"
        "  - {name: lift, effector: rhand, chain: rclavicle, offset: [0, 1.7717, 0]}\n"};
    const char *chain[5] = {"rclavicle", "rhumerus", "rradius", "rwrist", "rhand"};
    double share[2];
    for (int k = 0; k < 2; k++) {
        run r = {0};
        solve_text(&fx->sk, &fx->src, texts[k], 2, &r);
        double part = 0, all = 0;
        for (long f = 0; f < fx->src.n_frames; f++)
            for (int i = 0; i < 5; i++) {
                const amcik_bone *bn = &fx->sk.bones[amcik_skeleton_find_bone(&fx->sk, chain[i])];
                for (int d = 0; d < bn->n_dof; d++) {
                    int c = bn->chan_offset + d;
                    double x = fabs(amcik_motion_frame(&r.out, f)[c] - amcik_motion_frame(&fx->src, f)[c]);
                    all += x;
                    part += i >= 3 ? x : 0;
                }
            }
        share[k] = part / all;
        run_release(&r);
    }
    print_message("wrist and hand: %.1f%% of the correction with the anatomical stiffness, %.1f%% "
                  "with none\n", 100 * share[0], 100 * share[1]);
    assert_true(share[0] < 0.25);
    assert_true(share[0] < 0.6 * share[1]);
}

/* A frame solved with velocity_prior 0 and max_jump 0 is the frame solved
 * alone: the same values whether the clip is solved whole or one frame at
 * a time.  With the prior it is not: the frames know each other. */
static void test_prior_zero_is_frame_alone(void **state)
{
    fixture *fx = *state;
    static const char *const texts[2] = {
        "version: 1\nsolver: {velocity_prior: 0, max_jump: 0}\nconstraints:\n"
        "  - {name: l, effector: lhand, chain: lowerback, offset: [0, 2, 0]}\n",
        "version: 1\nconstraints:\n"
        "  - {name: l, effector: lhand, chain: lowerback, offset: [0, 2, 0]}\n"};
    for (int k = 0; k < 2; k++) {
        run whole = {0};
        solve_text(&fx->sk, &fx->src, texts[k], 1, &whole);
        amcik_frameset fs;
        amcik_error err;
        amcik_frameset_init(&fs);
        assert_int_equal(amcik_frameset_parse(&fs, "123", "--frames", 0, 0, &err), AMCIK_OK);
        amcik_solve_options so = {.threads = 1, .frames = &fs};
        amcik_motion one;
        amcik_solve_report rep;
        assert_int_equal(amcik_solve_run(&fx->sk, &whole.plan, &fx->src, &one, &so, &rep, &err), AMCIK_OK);
        long f = frame_index(&fx->src, 123);
        int same = memcmp(amcik_motion_frame(&one, f), amcik_motion_frame(&whole.out, f),
                          (size_t)fx->sk.n_channels * sizeof(double)) == 0;
        assert_int_equal(same, k == 0);
        amcik_solve_report_release(&rep);
        amcik_motion_release(&one);
        amcik_frameset_release(&fs);
        run_release(&whole);
    }
}

/* A change below the written digits leaves the line byte for byte: the IK
 * turns the twist channel (its axis runs through the effector) by one ulp,
 * radians and back, which 6 digits do not show and "-6.93727e-015" keeps
 * its spelling; 17 digits show it. */
static void test_below_precision_keeps_bytes(void **state)
{
    (void)state;
    static const char asf[] =
        ":version 1.10\n:name arm\n:units\n  mass 1\n  length 1\n  angle deg\n"
        ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n   orientation 0 0 0\n"
        ":bonedata\n"
        "  begin\n     id 1\n     name upper\n     direction 1 0 0\n     length 2\n"
        "     axis 0 0 0  XYZ\n    dof rz\n  end\n"
        "  begin\n     id 2\n     name twist\n     direction 1 0 0\n     length 1\n"
        "     axis 0 0 0  XYZ\n    dof rx\n  end\n"
        ":hierarchy\n  begin\n    root upper\n    upper twist\n  end\n";
    static const char amc[] =
        ":FULLY-SPECIFIED\n:DEGREES\n"
        "1\r\nroot 0 0 0 0 0 0\r\nupper 10.1\r\ntwist -6.93727e-015\r\n"
        "2\r\nroot 0 0 0 0 0 0\r\nupper 10.2\r\ntwist -6.93727e-015\r\n";
    amcik_skeleton sk;
    amcik_motion src;
    amcik_error err;
    assert_int_equal(amcik_asf_parse(&sk, asf, strlen(asf), "arm.asf", NULL, NULL, &err), AMCIK_OK);
    written_read(&src, &sk, amc, strlen(amc));
    /* The end of twist at 10.6 degrees on its circle of radius 3. */
    const char *text = "version: 1\nconstraints:\n"
                       "  - {name: up, effector: twist, chain: upper, "
                       "position: [2.948806047448663, 0.5518540518381605, 0]}\n";
    const int precisions[2] = {6, 17};
    for (int k = 0; k < 2; k++) {
        run r = {0};
        solve_text_at(&sk, &src, text, 1, precisions[k], &r);
        assert_int_equal(r.rep.status_count[AMCIK_IK_CONVERGED], 2);
        size_t len;
        char *bytes = written_bytes(&r.out, &sk, precisions[k], &len);
        if (k == 0)
            assert_string_equal(bytes, ":FULLY-SPECIFIED\n:DEGREES\n"
                                       "1\r\nroot 0 0 0 0 0 0\r\nupper 10.6\r\ntwist -6.93727e-015\r\n"
                                       "2\r\nroot 0 0 0 0 0 0\r\nupper 10.6\r\ntwist -6.93727e-015\r\n");
        else   /* the ulp the IK moved it by */
            assert_non_null(strstr(bytes, "\r\ntwist -6.9372700000000008e-15\r\n2\r\n"));
        written_recheck(&sk, &r.plan, &src, &r.out, &r.rep, precisions[k]);
        free(bytes);
        run_release(&r);
    }
    amcik_motion_release(&src);
    amcik_skeleton_release(&sk);
}

/* The figures are the written file's, at the default precision and at
 * others: each kind of target, orientation, floors, a moving root. */
static void test_written_truth(void **state)
{
    fixture *fx = *state;
    size_t src_len;
    char *src_text = amcik_test_slurp(amcik_test_data("../../motions/walk.amc"), &src_len);
    const char *text =
        "version: 1\nroot: {translate: [y]}\nconstraints:\n"
        "  - {name: lift, effector: rfoot, chain: rfemur, offset: [0, 0.7, 0.3], orientation: source}\n"
        "  - {name: plant, effector: ltoes, chain: lfemur, frames: \"30-40\", pin: mean, blend: 3}\n"
        "  - {name: path, effector: head, chain: lowerback, frames: \"1-60\", interpolation: smooth,\n"
        "     keys: [{frame: 1, position: [0, 25, -20]}, {frame: 60, position: [1, 26, -15]}]}\n"
        "  - {name: floor, effector: rtoes, chain: rfemur, above: 0.6}\n"
        "  - {name: reach, effector: rhand, chain: rclavicle, frames: \"100-120\", offset: [0.3, 0.8, 0.2]}\n";
    const int precisions[4] = {0, 3, 6, 10};
    for (int k = 0; k < 4; k++) {
        run r = {0};
        solve_text_at(&fx->sk, &fx->src, text, 2, precisions[k], &r);
        int p = precisions[k] ? precisions[k] : AMCIK_AMC_PRECISION;
        assert_int_equal(r.rep.precision, p);
        written_check wc = written_recheck(&fx->sk, &r.plan, &fx->src, &r.out, &r.rep, p);
        long changed = written_changed_lines(src_text, &r.out, &fx->sk, p);
        print_message("precision %2d: %ld rows (%ld converged, worst %.3g), %ld lines changed, "
                      "%ld of %ld frames at more digits\n", p, wc.rows, wc.converged_rows,
                      wc.worst_converged, changed, r.rep.frames_more_digits, r.rep.frames_solved);
        assert_true(wc.converged_rows > wc.rows / 2);
        assert_true(changed > 0);
        if (p == 3)   /* 3 digits cannot hold 1e-4 on these bones: most frames need more */
            assert_true(r.rep.frames_more_digits > r.rep.frames_solved / 2);
        run_release(&r);
    }
    free(src_text);
    /* Digits no writer takes are refused, out left empty. */
    run r = {0};
    amcik_error err;
    amcik_solve_options so = {.threads = 1, .precision = 18};
    assert_int_equal(amcik_script_parse(&r.sc, text, strlen(text), "t.yaml", &fx->sk, &err), AMCIK_OK);
    assert_int_equal(amcik_plan_from_script(&r.plan, &fx->sk, &r.sc, &fx->src, &err), AMCIK_OK);
    assert_int_equal(amcik_solve_run(&fx->sk, &r.plan, &fx->src, &r.out, &so, &r.rep, &err), AMCIK_E_ARG);
    assert_string_equal(err.msg, "precision 18 is not in 1..17");
    assert_null(r.out.values);
    run_release(&r);
}

/* Any number of constraints (once at most 64): 65 and 100, each on its
 * own frames. */
static void test_many_constraints(void **state)
{
    fixture *fx = *state;
    static const char *const eff[4][2] = {{"lhand", "lclavicle"}, {"rhand", "rclavicle"},
                                          {"lfoot", "lfemur"},    {"rfoot", "rfemur"}};
    const int counts[2] = {65, 100};
    for (int k = 0; k < 2; k++) {
        size_t cap = 200 + (size_t)counts[k] * 160, used;
        char *text = malloc(cap);
        used = (size_t)snprintf(text, cap, "version: 1\nconstraints:\n");
        for (int i = 0; i < counts[k]; i++)
            used += (size_t)snprintf(text + used, cap - used,
                                     "  - {name: c%d, effector: %s, chain: %s, frames: \"%d-%d\", "
                                     "offset: [0, 0.%d, 0]}\n",
                                     i, eff[i % 4][0], eff[i % 4][1], 3 * i + 1, 3 * i + 3, 1 + i % 3);
        run r = {0};
        solve_text(&fx->sk, &fx->src, text, 2, &r);
        assert_int_equal(r.plan.n_eff, counts[k]);
        assert_int_equal(r.rep.n_rows, 3L * counts[k]);
        assert_int_equal(r.rep.status_count[AMCIK_IK_CONVERGED], 3L * counts[k]);
        written_recheck(&fx->sk, &r.plan, &fx->src, &r.out, &r.rep, AMCIK_AMC_PRECISION);
        amcik_constraint_summary *sum = calloc((size_t)counts[k], sizeof *sum);
        amcik_error err;
        assert_int_equal(amcik_stats_summarize(&r.plan, &r.rep, sum, &err), AMCIK_OK);
        assert_int_equal(sum[counts[k] - 1].frames, 3);
        free(sum);
        run_release(&r);
        free(text);
    }
}

/* A frame's free variables come from a mask of effectors up to 64 and from
 * a loop over them beyond: 64 constraints, and the same with a 65th that
 * never acts (a floor far below), give the same motion, bit for bit. */
static void test_effector_mask_matches_loop(void **state)
{
    fixture *fx = *state;
    static const char *const eff[4][2] = {{"lhand", "lclavicle"}, {"rhand", "rclavicle"},
                                          {"lfoot", "lfemur"},    {"rfoot", "rfemur"}};
    size_t cap = 200 + 65 * 160, used;
    char *text = malloc(cap);
    used = (size_t)snprintf(text, cap, "version: 1\nconstraints:\n");
    for (int i = 0; i < 64; i++)
        used += (size_t)snprintf(text + used, cap - used,
                                 "  - {name: c%d, effector: %s, chain: %s, frames: \"%d-%d\", "
                                 "offset: [0, 0.%d, 0]}\n",
                                 i, eff[i % 4][0], eff[i % 4][1], 2 * i + 1, 2 * i + 4, 1 + i % 3);
    run a = {0}, b = {0};
    solve_text(&fx->sk, &fx->src, text, 1, &a);
    snprintf(text + used, cap - used,
             "  - {name: deep, effector: ltoes, chain: lfemur, above: -1000}\n");
    solve_text(&fx->sk, &fx->src, text, 1, &b);
    assert_int_equal(a.plan.n_eff, 64);
    assert_int_equal(b.plan.n_eff, 65);
    assert_true(a.rep.n_rows > 0);
    assert_int_equal(b.out.n_frames, a.out.n_frames);
    for (long f = 0; f < a.out.n_frames; f++)
        assert_memory_equal(amcik_motion_frame(&a.out, f), amcik_motion_frame(&b.out, f),
                            (size_t)fx->sk.n_channels * sizeof(double));
    run_release(&a);
    run_release(&b);
    free(text);
}

/* The progress callback counts frames with something to solve, once each,
 * however many coherence passes run. */
typedef struct progress_log {
    long calls, last_done, last_total, first_total;
    int monotone;
} progress_log;

static void log_progress(void *ctx, long done, long total)
{
    progress_log *p = ctx;
    if (p->calls++ == 0)
        p->first_total = total;
    p->monotone &= done >= p->last_done && done <= total && total == p->first_total;
    p->last_done = done;
    p->last_total = total;
}

static void test_progress(void **state)
{
    fixture *fx = *state;
    const char *text =
        "version: 1\nsolver: {coherence: 8, coherence_passes: 3}\nconstraints:\n"
        "  - {name: lift, effector: lhand, chain: lclavicle, frames: \"50-150\", offset: [0, 1.5, 1.0]}\n"
        "  - {name: floor, effector: rtoes, chain: rfemur, frames: \"100-200\", above: 0.6}\n";
    amcik_script sc;
    amcik_plan plan;
    amcik_motion out;
    amcik_solve_report rep;
    amcik_error err;
    assert_int_equal(amcik_script_parse(&sc, text, strlen(text), "p.yaml", &fx->sk, &err), AMCIK_OK);
    assert_int_equal(amcik_plan_from_script(&plan, &fx->sk, &sc, &fx->src, &err), AMCIK_OK);
    amcik_frameset fs;
    amcik_frameset_init(&fs);
    assert_int_equal(amcik_frameset_parse(&fs, "1-120", "--frames", 0, 0, &err), AMCIK_OK);
    for (int sel = 0; sel < 2; sel++) {
        progress_log log = {0, 0, 0, 0, 1};
        amcik_solve_options so = {.threads = 2, .frames = sel ? &fs : NULL, .progress = log_progress,
                                  .progress_ctx = &log};
        assert_int_equal(amcik_solve_run(&fx->sk, &plan, &fx->src, &out, &so, &rep, &err), AMCIK_OK);
        /* Frames 50-200 have a target; with --frames 1-120, 50-120. */
        long want = sel ? 71 : 151;
        assert_true(log.calls >= 1);
        assert_true(log.monotone);
        assert_int_equal(log.last_total, want);
        assert_int_equal(log.last_done, want);
        assert_true(rep.frames_solved <= want);
        amcik_solve_report_release(&rep);
        amcik_motion_release(&out);
    }
    /* A caller running several solves as one job shifts the count. */
    progress_log log = {0, 0, 0, 0, 1};
    amcik_solve_options so = {.threads = 1, .progress = log_progress, .progress_ctx = &log,
                              .progress_before = 1000, .progress_after = 50};
    log.last_done = 1000;
    assert_int_equal(amcik_solve_run(&fx->sk, &plan, &fx->src, &out, &so, &rep, &err), AMCIK_OK);
    assert_true(log.monotone);
    assert_int_equal(log.last_done, 1000 + 151);
    assert_int_equal(log.last_total, 1000 + 151 + 50);
    amcik_solve_report_release(&rep);
    amcik_motion_release(&out);
    amcik_frameset_release(&fs);
    amcik_plan_release(&plan);
    amcik_script_release(&sc);
}

/* A target's src is the effector's point in its source frame, bit for bit
 * as the solver's own posing of that frame finds it (solve.c takes it for
 * error_before instead of posing the frame again): every frame, effectors
 * with a point off their bone's end, a floor and a bone outside the
 * others' chains. */
static void test_target_source_points(void **state)
{
    fixture *fx = *state;
    run r = {0};
    solve_text(&fx->sk, &fx->src,
               "version: 1\nconstraints:\n"
               "  - {name: a, effector: lfoot, chain: lfemur, point: [0.3, -0.2, 1.1], offset: [0, 0.5, 0.2]}\n"
               "  - {name: b, effector: rhand, chain: rclavicle, frames: \"1-100\", offset: [0.3, 2.5, 0]}\n"
               "  - {name: c, effector: head, chain: lowerneck, point: [0, 1, 0], above: 30}\n",
               1, &r);
    int ne = r.plan.n_eff;
    amcik_ik_effector eff[3];
    memset(eff, 0, sizeof eff);
    for (int i = 0; i < ne; i++) {
        eff[i].bone = r.plan.eff[i].bone;
        memcpy(eff[i].point, r.plan.eff[i].point, sizeof eff[i].point);
        eff[i].weight = 1;
    }
    unsigned char *mv = calloc((size_t)fx->sk.n_channels, 1);
    amcik_ik_problem ik;
    amcik_error err;
    assert_int_equal(ne, 3);
    assert_int_equal(amcik_ik_problem_init(&ik, &fx->sk, ne, eff, mv, fx->src.angle_rad, &err), AMCIK_OK);
    for (long f = 0; f < fx->src.n_frames; f++) {
        double pos[9];
        amcik_ik_effector_positions(&ik, amcik_motion_frame(&fx->src, f), pos);
        for (int i = 0; i < ne; i++) {
            const amcik_plan_target *t = &r.plan.t[(size_t)f * (size_t)ne + (size_t)i];
            assert_int_equal(t->src_known, 1);
            assert_memory_equal(t->src, pos + 3 * i, 3 * sizeof(double));
        }
    }
    amcik_ik_problem_release(&ik);
    free(mv);
    run_release(&r);
}

/* Every row: achieved is the FK of the output, errors are the distances;
 * the summary is the statistics of those rows. */
static void test_stats_recomputed(void **state)
{
    fixture *fx = *state;
    run r = {0};
    solve_text(&fx->sk, &fx->src,
               "version: 1\nconstraints:\n"
               "  - {name: a, effector: lfoot, chain: lfemur, offset: [0, 0.5, 0.2]}\n"
               "  - {name: b, effector: rhand, chain: rclavicle, frames: \"1-100\", offset: [0.3, 2.5, 0]}\n",
               2, &r);
    amcik_constraint_summary sum[2];
    amcik_error err;
    assert_int_equal(amcik_stats_summarize(&r.plan, &r.rep, sum, &err), AMCIK_OK);
    for (int c = 0; c < 2; c++) {
        double total = 0, sq = 0, worst = -1;
        long n = 0, worst_frame = 0;
        double *errs = malloc((size_t)r.rep.n_rows * sizeof *errs);
        for (long i = 0; i < r.rep.n_rows; i++) {
            const amcik_solve_row *row = &r.rep.rows[i];
            if (row->eff != c)
                continue;
            double p[3], s[3];
            int b = r.plan.eff[c].bone;
            bone_end(&fx->sk, &r.out, frame_index(&r.out, row->frame), b, p, NULL);
            bone_end(&fx->sk, &fx->src, frame_index(&fx->src, row->frame), b, s, NULL);
            double da = 0, db = 0;
            for (int k = 0; k < 3; k++) {
                assert_near(row->achieved[k], p[k], 1e-12);
                da += pow(row->target[k] - p[k], 2);
                db += pow(row->target[k] - s[k], 2);
            }
            assert_near(row->error_after, sqrt(da), 1e-12);
            assert_near(row->error_before, sqrt(db), 1e-12);
            errs[n++] = row->error_after;
            total += row->error_after;
            sq += row->error_after * row->error_after;
            if (row->error_after > worst) {
                worst = row->error_after;
                worst_frame = row->frame;
            }
        }
        assert_int_equal(sum[c].frames, n);
        assert_near(sum[c].error_mean, total / (double)n, 1e-15);
        assert_near(sum[c].error_rms, sqrt(sq / (double)n), 1e-15);
        assert_near(sum[c].error_max, worst, 0);
        assert_int_equal(sum[c].worst_frame, worst_frame);
        long below = 0;
        for (long i = 0; i < n; i++)
            below += errs[i] <= sum[c].error_p95;
        assert_true(below >= (long)ceil(0.95 * (double)n));
        free(errs);
    }
    assert_int_equal(sum[0].frames, fx->src.n_frames);
    assert_int_equal(sum[1].frames, 100);
    run_release(&r);
}

/* ---- the real-data criterion ---- */

/* Ranges of at least min_len frames where the bone end moves less than
 * speed per frame, as a YAML flow list, into buf. */
static int still_ranges(const amcik_skeleton *sk, const amcik_motion *m, int b, double speed,
                        int min_len, char *buf, size_t size)
{
    size_t used = 0;
    int n = 0;
    long start = -1;
    double prev[3];
    buf[0] = '\0';
    for (long f = 0; f <= m->n_frames; f++) {
        int still = 0;
        double p[3] = {0, 0, 0};
        if (f < m->n_frames) {
            bone_end(sk, m, f, b, p, NULL);
            still = f > 0 && sqrt(pow(p[0] - prev[0], 2) + pow(p[1] - prev[1], 2) +
                                  pow(p[2] - prev[2], 2)) < speed;
            memcpy(prev, p, sizeof prev);
        }
        if (still && start < 0)
            start = f;
        if (!still && start >= 0) {
            if (f - start >= min_len && used + 64 < size) {
                used += (size_t)snprintf(buf + used, size - used, "%s\"%ld-%ld\"", n ? ", " : "",
                                         m->frame_number[start], m->frame_number[f - 1]);
                n++;
            }
            start = -1;
        }
    }
    return n;
}

static void test_real_pins_and_lifts(void **state)
{
    (void)state;
    if (!amcik_test_shared("cmu")) {
        print_message("real-data tier skipped: ../shared/mocap is absent\n");
        skip();
    }
    static const char *const clips[][2] = {
        {"subject-a/skeleton.asf", "subject-a/walk.amc"},
        {"subject-a/skeleton.asf", "subject-a/running.amc"},
        {"subject-a/skeleton.asf", "subject-a/jump.amc"},
        {"subject-a/skeleton.asf", "subject-a/shoot.amc"},
        {"subject-a/skeleton.asf", "subject-a/gymnastics.amc"},
        {"subject-a/skeleton.asf", "subject-a/acrobatics.amc"},
        {"subject-131/131.asf", "subject-131/131_01.amc"},
        {"subject-131/131.asf", "subject-131/131_02.amc"},
        {"subject-131/131.asf", "subject-131/131_03.amc"},
        {"subject-131/131.asf", "subject-131/131_04.amc"},
        {"subject-md/md.asf", "subject-md/md_walk.amc"},
        {"subject-md/md.asf", "subject-md/md_03.amc"},
        {"subject-walk/walk.asf", "subject-walk/walk_03.amc"},
    };
    long all_rows = 0, all_ok = 0, more_digits = 0, solved = 0;
    double worst_jump = 0, worst_achieved = 0, worst_converged = 0;
    for (size_t c = 0; c < sizeof clips / sizeof clips[0]; c++) {
        char asf[4096], amc[4096];
        snprintf(asf, sizeof asf, "%s", amcik_test_shared("cmu/"));
        strncat(asf, clips[c][0], sizeof asf - strlen(asf) - 1);
        snprintf(amc, sizeof amc, "%s", amcik_test_shared("cmu/"));
        strncat(amc, clips[c][1], sizeof amc - strlen(amc) - 1);
        amcik_skeleton sk;
        amcik_motion m;
        amcik_error err;
        assert_int_equal(amcik_asf_load(&sk, asf, NULL, NULL, &err), AMCIK_OK);
        assert_int_equal(amcik_amc_load(&m, &sk, amc, &err), AMCIK_OK);
        char lr[2048], rr[2048], text[8192];
        int nl = still_ranges(&sk, &m, amcik_skeleton_find_bone(&sk, "ltoes"), 0.05, 5, lr, sizeof lr);
        int nr = still_ranges(&sk, &m, amcik_skeleton_find_bone(&sk, "rtoes"), 0.05, 5, rr, sizeof rr);
        size_t used = (size_t)snprintf(text, sizeof text,
                                       "version: 1\n"
                                       "constraints:\n"
                                       "  - {name: lhand-lift, effector: lhand, chain: lowerback, "
                                       "offset: [0, 2, 0]}\n"
                                       "  - {name: rhand-lift, effector: rhand, chain: lowerback, "
                                       "offset: [0, 2, 0]}\n");
        if (nl)
            used += (size_t)snprintf(text + used, sizeof text - used,
                                     "  - {name: lplant, effector: ltoes, chain: lfemur, pin: first, "
                                     "blend: 4, frames: [%s]}\n", lr);
        if (nr)
            snprintf(text + used, sizeof text - used,
                     "  - {name: rplant, effector: rtoes, chain: rfemur, pin: first, blend: 4, "
                     "frames: [%s]}\n", rr);
        run r = {0};
        solve_text(&sk, &m, text, 2, &r);
        written_check wc = written_recheck(&sk, &r.plan, &m, &r.out, &r.rep, AMCIK_AMC_PRECISION);
        worst_achieved = fmax(worst_achieved, wc.worst_achieved);
        worst_converged = fmax(worst_converged, wc.worst_converged);
        more_digits += r.rep.frames_more_digits;
        solved += r.rep.frames_solved;
        long ok = 0;
        for (long i = 0; i < r.rep.n_rows; i++)
            ok += r.rep.rows[i].error_after <= 1e-4;
        /* No channel the solver moved outside [min(lo, source), max(hi, source)]. */
        for (long f = 0; f < m.n_frames; f++) {
            const double *s = amcik_motion_frame(&m, f), *o = amcik_motion_frame(&r.out, f);
            for (int b = 0; b < sk.n_bones; b++)
                for (int k = 0; k < sk.bones[b].n_dof; k++) {
                    int ch = sk.bones[b].chan_offset + k;
                    if (o[ch] == s[ch])
                        continue;
                    assert_true(o[ch] >= fmin(sk.bones[b].limits[k][0], s[ch]));
                    assert_true(o[ch] <= fmax(sk.bones[b].limits[k][1], s[ch]));
                }
        }
        print_message("%-24s %5ld frames, %2d+%2d pin ranges: %6.2f%% of %ld rows within 1e-4, "
                      "max extra jump %.2f deg (frame %ld, %s %s)\n",
                      clips[c][1], m.n_frames, nl, nr, 100.0 * (double)ok / (double)r.rep.n_rows,
                      r.rep.n_rows, r.rep.max_extra_jump_deg, r.rep.jump_frame,
                      r.rep.jump_bone >= 0 ? sk.bones[r.rep.jump_bone].name : "-",
                      r.rep.jump_bone >= 0 ? amcik_channel_name(sk.bones[r.rep.jump_bone].dof[r.rep.jump_dof]) : "-");
        all_rows += r.rep.n_rows;
        all_ok += ok;
        worst_jump = fmax(worst_jump, r.rep.max_extra_jump_deg);
        run_release(&r);
        amcik_motion_release(&m);
        amcik_skeleton_release(&sk);
    }
    print_message("all clips: %.3f%% of %ld constrained rows within 1e-4, worst extra jump %.2f deg\n",
                  100.0 * (double)all_ok / (double)all_rows, all_rows, worst_jump);
    print_message("the written files: achieved off FK(written) by at most %.3g, converged rows at "
                  "most %.4g from target; %ld of %ld solved frames (%.2f%%) needed more than 6 digits\n",
                  worst_achieved, worst_converged, more_digits, solved,
                  100.0 * (double)more_digits / (double)solved);
    assert_true((double)all_ok >= 0.99 * (double)all_rows);
    assert_true(worst_jump <= 5.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_position_target),
        cmocka_unit_test(test_big_plan),
        cmocka_unit_test(test_offset_and_orientation),
        cmocka_unit_test(test_pins),
        cmocka_unit_test(test_keys),
        cmocka_unit_test(test_above),
        cmocka_unit_test(test_blend),
        cmocka_unit_test(test_passthrough),
        cmocka_unit_test(test_threads_identical),
        cmocka_unit_test(test_blocks_join),
        cmocka_unit_test(test_extra_jump_wraps),
        cmocka_unit_test(test_extra_accel),
        cmocka_unit_test(test_demo_smooth),
        cmocka_unit_test(test_rate_limit),
        cmocka_unit_test(test_stiffness_share),
        cmocka_unit_test(test_prior_zero_is_frame_alone),
        cmocka_unit_test(test_stats_recomputed),
        cmocka_unit_test(test_target_source_points),
        cmocka_unit_test(test_written_truth),
        cmocka_unit_test(test_below_precision_keeps_bytes),
        cmocka_unit_test(test_many_constraints),
        cmocka_unit_test(test_effector_mask_matches_loop),
        cmocka_unit_test(test_progress),
        cmocka_unit_test(test_real_pins_and_lifts),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
