/*
 * ik.c - Jacobian inverse kinematics over a stacked set of end effectors.
 *
 * The Jacobian is analytic (conventions.md): the column of a rotation
 * channel with world axis a, acting at the start r of its bone, is a x (e - r)
 * per radian for an effector e below it, where a is the channel's axis
 * rotated by every channel applied after it in M (fk.c records those axes
 * while posing the bone); orientation rows take a itself (the angular
 * velocity); a root translation channel's column is its unit world axis.
 * Rows of effector i are scaled by sqrt(weight_i).
 *
 * One iteration (Gauss-Newton with a choice of regularised step):
 *   1. the active set: a variable at a bound whose gradient pushes it outward
 *      is held and left out of the solve (the clamping loop of Baerlocher &
 *      Boulic); any other variable is free;
 *   2. column weights: free variable j's column is scaled by s_j =
 *      sqrt(w_j * phi_j), w_j = 1 - stiffness (amcik_ik_set_weights) and
 *      phi_j the soft limit: 1 away from the bound the gradient pushes the
 *      variable toward, falling smoothly (smoothstep) to 0 over the last
 *      SOFT_LIMIT_MARGIN of its allowed interval.  So a joint nearing its
 *      bound gives its share of the correction to the others continuously,
 *      as Chan & Dubey's weighted least-norm scheme does, rather than all
 *      at once when the active set switches it off;
 *   3. dx = S lsq(J_free S, e), the weighted least-norm step, by the
 *      chosen method (svd.c: truncated pseudo-inverse, damped least
 *      squares, or Buss & Kim's selectively damped least squares); a
 *      variable the step would carry past a bound is moved to the bound,
 *      held, and the rest re-solved for the error that remains
 *      (linearised), until no bound is crossed;
 *   4. the secondary objective: stay_close times the pull toward the
 *      source, weighted and projected on the null space of J_free S
 *      (secondary()), is added, so that redundant chains do not drift;
 *   5. backtracking: the step is halved until the weighted squared error
 *      decreases; an iteration that cannot decrease it ends the solve.
 * It stops at the tolerance (every active effector, position and
 * orientation each against its own), at stagnation (unreachable: the
 * least-squares optimum), or at the iteration limit.
 *
 * Reach, before the iterations: a position target t at distance d from r,
 * the start of the first moving bone on the effector's path (fixed: nothing
 * above it moves; no root translation may move), is compared with the span
 * L of the chain, the summed lengths of its rigid segments (from r to the
 * next moving bone's start, and so on to the effector), which no pose can
 * exceed.  A target farther than L + tolerance is beyond reach: the solve
 * aims at the closest point any pose could come to, r + L (t - r) / d (a
 * goal that moves continuously with the target), for at most
 * AMCIK_IK_REACH_ITERATIONS iterations (a stretched chain is singular, and
 * the last bit of stretch would only be crawled toward), and the part ends
 * unreachable at once, whatever the iterations find; errors and statuses
 * are always against the real target.  Smoothness where a target nears
 * or leaves the reach comes from solve.c's rate limit, not from here.
 *
 * SVD warm starts: every SVD of a part after its first starts from the
 * basis of the one before (amcik_svd_warm: the Jacobian moves little
 * between iterations and clamping passes), and with amcik_ik_solve_next()
 * the first starts from the basis the part's last solve ended with, the
 * previous frame's.  On the bench's solve that takes a sixth of the SVD's
 * instructions away (5% of the run's time); the steps change by rounding
 * only.
 *
 * Only the bones the effectors depend on are posed, and of those only the
 * ones below a variable are re-posed per evaluation.  Every buffer is sized
 * at init: the solve allocates nothing.
 */
#include "amcik/ik.h"
#include "amcik/rot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LINE_SEARCH_HALVINGS 12
#define STAGNATION_REL 5e-3      /* relative decrease of the error norm per step that is a crawl */
#define STAGNATION_STEPS 4       /* crawling steps in a row that end the solve */
#define OPTIMALITY_TOL 3e-3      /* relative gradient below which a crawl is at the optimum */
#define PINV_RCOND 1e-9
#define SOFT_LIMIT_MARGIN (10.0 * AMCIK_PI / 180.0)  /* radians; at most a quarter of the interval */
#define SDLS_GAMMA_MAX (AMCIK_PI / 4.0)  /* Buss & Kim's suggested maximum joint change */

const char *amcik_ik_status_name(amcik_ik_status s)
{
    switch (s) {
    case AMCIK_IK_CONVERGED:
        return "converged";
    case AMCIK_IK_UNREACHABLE:
        return "unreachable";
    case AMCIK_IK_MAX_ITERATIONS:
        return "max_iterations";
    default:
        return "singular";
    }
}

int amcik_ik_status_severity(amcik_ik_status s)
{
    return s == AMCIK_IK_CONVERGED ? 0 : s == AMCIK_IK_MAX_ITERATIONS ? 1
         : s == AMCIK_IK_UNREACHABLE ? 2 : 3;
}

void amcik_ik_options_default(amcik_ik_options *o)
{
    o->method = AMCIK_LSQ_SDLS;
    o->tolerance = 1e-4;
    o->orientation_tolerance = 0.01 * AMCIK_PI / 180.0;
    o->max_iterations = 100;
    o->damping = 0.05;
    o->joint_limits = 1;
    o->stay_close = 0.01;
    o->max_step = 0;
}

/* One independent part of the problem: effectors that share no variable
 * with the others, their variables and the bones those move.  Solving the
 * parts separately gives the same answer as the stacked system (its
 * Jacobian is block diagonal) at a fraction of the SVD cost. */
typedef struct ik_comp {
    int n_eff;
    const int *eff;
    int n_var;
    const int *var;
    int n_dyn;
    const int *dyn;
} ik_comp;

/* Views into the one workspace block. */
typedef struct ik_ws {
    double *cur;        /* n_channels: the channel vector being evaluated */
    double *x, *x_src;  /* n_var: variables in radians or units */
    double *lo, *hi;    /* n_var: allowed interval this frame */
    double *lo_f, *hi_f;/* n_var: the same in the motion's unit, to clamp after conversion */
    double *grad;       /* n_var */
    double *scale;      /* n_var: column weights s_j of this iteration */
    double *goal;       /* n_eff * 3: position goals (the targets, drawn in when beyond reach) */
    double *J;          /* m_max x n_var, column-major, ld m_max */
    double *Jf;         /* m_max x n_var, the free columns compacted */
    double *e, *e2;     /* m_max: weighted error; the error left for the free ones */
    double *s, *U, *V;  /* SVD of Jf */
    double *dx, *dfree, *z, *trial;   /* n_var */
    double *svd_work, *lsq_work;
    unsigned char *held, *freev;      /* n_var */
    int *free_idx;      /* n_var */
    int m_max;
    /* Warm starts of the SVD (amcik_svd_warm): U holds the m x m basis of
     * the part's last wide SVD when warm_m == m; else from (from_m x
     * from_m) is the one its last solve ended with, or NULL. */
    int warm_m, from_m;
    const double *from;
} ik_ws;

static int is_rot(int kind)
{
    return kind >= AMCIK_CH_RX && kind <= AMCIK_CH_RZ;
}

static size_t ws_layout(const amcik_ik_problem *p, ik_ws *w, double *base)
{
    int n = p->n_var > 0 ? p->n_var : 1, m = 0;
    for (int i = 0; i < p->n_eff; i++)
        m += p->eff[i].orientation ? 6 : 3;
    if (m < 1)
        m = 1;
    int r = m < n ? m : n;
    size_t off = 0;
#define TAKE(ptr, count) do { if (base) (ptr) = base + off; off += (size_t)(count); } while (0)
    TAKE(w->cur, p->sk->n_channels);
    TAKE(w->x, n);
    TAKE(w->x_src, n);
    TAKE(w->lo, n);
    TAKE(w->hi, n);
    TAKE(w->lo_f, n);
    TAKE(w->hi_f, n);
    TAKE(w->grad, n);
    TAKE(w->scale, n);
    TAKE(w->goal, 3 * (size_t)(p->n_eff > 0 ? p->n_eff : 1));
    TAKE(w->J, (size_t)m * n);
    TAKE(w->Jf, (size_t)m * n);
    TAKE(w->e, m);
    TAKE(w->e2, m);
    TAKE(w->s, r);
    TAKE(w->U, (size_t)m * r);
    TAKE(w->V, (size_t)n * r);
    TAKE(w->dx, n);
    TAKE(w->dfree, n);
    TAKE(w->z, n);
    TAKE(w->trial, n);
    /* The SVD takes at most AMCIK_SVD_MAX_DIM rows (it refuses more before
     * touching its work): sized for more, the block would be sized 0. */
    int ms = m < AMCIK_SVD_MAX_DIM ? m : AMCIK_SVD_MAX_DIM;
    TAKE(w->svd_work, amcik_svd_work_size(ms, n));
    TAKE(w->lsq_work, amcik_lsq_work_size(ms, n));
#undef TAKE
    if (base) {
        w->held = p->flags;
        w->freev = p->flags + n;
        w->free_idx = p->idx;
        w->m_max = m;
    }
    return off;
}

static int find_root(int *parent, int i)
{
    while (parent[i] != i)
        i = parent[i] = parent[parent[i]];
    return i;
}

/* Bones the effectors depend on (rel), and per component its effectors,
 * variables and the bones its variables move (dyn), all parents first. */
static int build_components(amcik_ik_problem *p)
{
    const amcik_skeleton *sk = p->sk;
    int ne = p->n_eff, nv = p->n_var, nb = sk->n_bones;
    int *uf = malloc((size_t)(ne > 0 ? ne : 1) * sizeof *uf);
    int *comp_of = malloc((size_t)(ne > 0 ? ne : 1) * sizeof *comp_of);
    unsigned char *rel = calloc((size_t)nb, 1), *mark = calloc((size_t)nb, 1);
    if (!uf || !comp_of || !rel || !mark) {
        free(uf);
        free(comp_of);
        free(rel);
        free(mark);
        return -1;
    }
    for (int i = 0; i < ne; i++)
        uf[i] = i;
    for (int j = 0; j < nv; j++) {
        int first = -1;
        for (int i = 0; i < ne; i++) {
            if (!p->affects[(size_t)i * nv + j])
                continue;
            if (first < 0)
                first = i;
            else
                uf[find_root(uf, i)] = find_root(uf, first);
        }
    }
    p->n_comp = 0;
    for (int i = 0; i < ne; i++)
        comp_of[i] = -1;
    for (int i = 0; i < ne; i++) {
        int root = find_root(uf, i);
        if (comp_of[root] < 0)
            comp_of[root] = p->n_comp++;
        comp_of[i] = comp_of[root];
    }
    for (int i = 0; i < ne; i++)
        for (int b = p->eff[i].bone; b >= 0; b = sk->bones[b].parent)
            rel[b] = 1;
    p->n_rel = 0;
    for (int k = 0; k < nb; k++)
        if (rel[sk->topo[k]])
            p->rel[p->n_rel++] = sk->topo[k];
    int ne_n = 0, nv_n = 0, nd_n = 0;
    for (int c = 0; c < p->n_comp; c++) {
        p->comp_eff0[c] = ne_n;
        p->comp_var0[c] = nv_n;
        p->comp_dyn0[c] = nd_n;
        for (int i = 0; i < ne; i++)
            if (comp_of[i] == c)
                p->comp_eff[ne_n++] = i;
        memset(mark, 0, (size_t)nb);
        for (int j = 0; j < nv; j++) {
            int hit = 0;
            for (int i = 0; i < ne && !hit; i++)
                hit = comp_of[i] == c && p->affects[(size_t)i * nv + j];
            if (!hit)
                continue;
            p->comp_var[nv_n++] = j;
            mark[p->var_bone[j]] = 1;
        }
        /* Bones on the paths to this component's effectors below one of its variables. */
        for (int k = 0; k < p->n_rel; k++) {
            int b = p->rel[k], below = 0, on_path = 0;
            for (int a = b; a >= 0 && !below; a = sk->bones[a].parent)
                below = mark[a];
            for (int q = p->comp_eff0[c]; q < ne_n && !on_path; q++)
                on_path = amcik_skeleton_is_descendant(sk, p->eff[p->comp_eff[q]].bone, b);
            if (below && on_path)
                p->comp_dyn[nd_n++] = b;
        }
    }
    p->comp_eff0[p->n_comp] = ne_n;
    p->comp_var0[p->n_comp] = nv_n;
    p->comp_dyn0[p->n_comp] = nd_n;
    for (int i = 0; i < ne; i++)
        p->all_eff[i] = i;
    for (int j = 0; j < nv; j++)
        p->all_var[j] = j;
    free(uf);
    free(comp_of);
    free(rel);
    free(mark);
    return 0;
}

/* Room for each part's basis: the square of its rows. */
static int alloc_bases(amcik_ik_problem *p)
{
    p->basis0 = calloc((size_t)p->n_comp + 1, sizeof *p->basis0);
    p->basis_m = calloc((size_t)p->n_comp + 1, sizeof *p->basis_m);
    if (!p->basis0 || !p->basis_m)
        return -1;
    for (int c = 0; c < p->n_comp; c++) {
        int rows = 0;
        for (int q = p->comp_eff0[c]; q < p->comp_eff0[c + 1]; q++)
            rows += p->eff[p->comp_eff[q]].orientation ? 6 : 3;
        p->basis0[c + 1] = p->basis0[c] + rows * rows;
    }
    p->basis = malloc((size_t)(p->basis0[p->n_comp] > 0 ? p->basis0[p->n_comp] : 1) *
                      sizeof *p->basis);
    return p->basis ? 0 : -1;
}

static int fail_init(amcik_ik_problem *p, amcik_error *err, int code, const char *msg)
{
    amcik_ik_problem_release(p);
    return amcik_fail(err, code, NULL, 0, 0, "%s", msg);
}

int amcik_ik_problem_init(amcik_ik_problem *p, const amcik_skeleton *sk, int n_eff,
                          const amcik_ik_effector *eff, const unsigned char *movable,
                          int angle_rad, amcik_error *err)
{
    memset(p, 0, sizeof *p);
    p->sk = sk;
    p->angle_scale = angle_rad ? 1.0 : AMCIK_PI / 180.0;
    for (int i = 0; i < n_eff; i++)
        if (eff[i].bone < 0 || eff[i].bone >= sk->n_bones || !(eff[i].weight > 0))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "effector %d has no valid bone or a weight that is not positive", i);
    int n_var = 0;
    for (int b = 0; b < sk->n_bones; b++)
        for (int k = 0; k < sk->bones[b].n_dof; k++) {
            int kind = sk->bones[b].dof[k];
            if (movable[sk->bones[b].chan_offset + k] && (is_rot(kind) || (b == 0 && kind <= AMCIK_CH_TZ)))
                n_var++;
        }
    if (n_var > AMCIK_SVD_MAX_DIM)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "%d movable channels, more than %d", n_var,
                          AMCIK_SVD_MAX_DIM);
    p->n_eff = n_eff;
    p->n_var = n_var;
    p->eff = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof *p->eff);
    p->var_chan = calloc((size_t)(n_var > 0 ? n_var : 1), sizeof *p->var_chan);
    p->var_bone = calloc((size_t)(n_var > 0 ? n_var : 1), sizeof *p->var_bone);
    p->var_kind = calloc((size_t)(n_var > 0 ? n_var : 1), 1);
    p->lo = calloc((size_t)(n_var > 0 ? n_var : 1), sizeof *p->lo);
    p->hi = calloc((size_t)(n_var > 0 ? n_var : 1), sizeof *p->hi);
    p->var_weight = calloc((size_t)(n_var > 0 ? n_var : 1), sizeof *p->var_weight);
    p->axes = calloc((size_t)(sk->n_channels > 0 ? sk->n_channels : 1) * 3, sizeof *p->axes);
    p->affects = calloc((size_t)(n_eff > 0 ? n_eff : 1) * (size_t)(n_var > 0 ? n_var : 1), 1);
    p->var_on = malloc((size_t)(n_var > 0 ? n_var : 1));
    p->flags = calloc(2 * (size_t)(n_var > 0 ? n_var : 1), 1);
    p->idx = calloc((size_t)(n_var > 0 ? n_var : 1), sizeof *p->idx);
    p->bone_var0 = calloc((size_t)sk->n_bones + 1, sizeof *p->bone_var0);
    p->eff_bone = calloc((size_t)sk->n_bones, 1);
    size_t ne1 = (size_t)(n_eff > 0 ? n_eff : 1), nv1 = (size_t)(n_var > 0 ? n_var : 1);
    p->rel = calloc((size_t)sk->n_bones, sizeof *p->rel);
    p->comp_eff0 = calloc(ne1 + 1, sizeof(int));
    p->comp_var0 = calloc(ne1 + 1, sizeof(int));
    p->comp_dyn0 = calloc(ne1 + 1, sizeof(int));
    p->comp_eff = calloc(ne1, sizeof(int));
    p->comp_var = calloc(nv1, sizeof(int));
    p->comp_dyn = calloc(ne1 * (size_t)sk->n_bones, sizeof(int));
    p->all_eff = calloc(ne1, sizeof(int));
    p->all_var = calloc(nv1, sizeof(int));
    p->result.eff_status = calloc(ne1, sizeof *p->result.eff_status);
    p->result.eff_iterations = calloc(ne1, sizeof(int));
    p->result.eff_error_before = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof(double));
    p->result.eff_error_after = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof(double));
    p->result.eff_rot_error_after = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof(double));
    p->result.eff_rot_error_before = calloc((size_t)(n_eff > 0 ? n_eff : 1), sizeof(double));
    p->result.eff_beyond = calloc((size_t)(n_eff > 0 ? n_eff : 1), 1);
    if (!p->eff || !p->var_chan || !p->var_bone || !p->var_kind || !p->lo || !p->hi || !p->axes ||
        !p->var_weight || !p->result.eff_rot_error_before || !p->result.eff_beyond ||
        !p->affects || !p->var_on || !p->flags || !p->idx || !p->bone_var0 || !p->eff_bone ||
        !p->rel || !p->comp_eff0 || !p->comp_var0 || !p->comp_dyn0 ||
        !p->comp_eff || !p->comp_var || !p->comp_dyn || !p->all_eff || !p->all_var ||
        !p->result.eff_status || !p->result.eff_iterations || !p->result.eff_error_before ||
        !p->result.eff_error_after || !p->result.eff_rot_error_after)
        return fail_init(p, err, AMCIK_E_NOMEM, "out of memory");
    if (n_eff > 0)
        memcpy(p->eff, eff, (size_t)n_eff * sizeof *eff);
    for (int i = 0; i < n_eff; i++)
        p->eff_bone[eff[i].bone] = 1;
    double unit = angle_rad == sk->angle_rad ? 1.0 : (angle_rad ? AMCIK_PI / 180.0 : 180.0 / AMCIK_PI);
    int j = 0;
    for (int b = 0; b < sk->n_bones; b++) {
        p->bone_var0[b] = j;
        for (int k = 0; k < sk->bones[b].n_dof; k++) {
            int kind = sk->bones[b].dof[k];
            if (!movable[sk->bones[b].chan_offset + k] || !(is_rot(kind) || (b == 0 && kind <= AMCIK_CH_TZ)))
                continue;
            p->var_chan[j] = sk->bones[b].chan_offset + k;
            p->var_bone[j] = b;
            p->var_kind[j] = (unsigned char)kind;
            double f = is_rot(kind) ? unit : 1.0;
            p->lo[j] = sk->bones[b].limits[k][0] * f;
            p->hi[j] = sk->bones[b].limits[k][1] * f;
            p->var_weight[j] = 1.0;
            j++;
        }
    }
    p->bone_var0[sk->n_bones] = j;
    memset(p->var_on, 1, (size_t)(n_var > 0 ? n_var : 1));
    for (int i = 0; i < n_eff; i++)
        for (j = 0; j < n_var; j++)
            p->affects[(size_t)i * n_var + j] =
                (unsigned char)amcik_skeleton_is_descendant(sk, p->eff[i].bone, p->var_bone[j]);
    if (build_components(p) != 0 || alloc_bases(p) != 0)
        return fail_init(p, err, AMCIK_E_NOMEM, "out of memory");
    if (amcik_pose_init(&p->pose, sk, err) != AMCIK_OK) {
        amcik_ik_problem_release(p);
        return AMCIK_E_NOMEM;
    }
    ik_ws w;
    p->ws_len = ws_layout(p, &w, NULL);
    p->ws = malloc(p->ws_len * sizeof *p->ws);
    if (!p->ws)
        return fail_init(p, err, AMCIK_E_NOMEM, "out of memory");
    return AMCIK_OK;
}

void amcik_ik_problem_release(amcik_ik_problem *p)
{
    if (!p)
        return;
    free(p->eff);
    free(p->var_chan);
    free(p->var_bone);
    free(p->var_kind);
    free(p->lo);
    free(p->hi);
    free(p->var_weight);
    free(p->axes);
    free(p->affects);
    free(p->var_on);
    free(p->flags);
    free(p->idx);
    free(p->bone_var0);
    free(p->eff_bone);
    free(p->rel);
    free(p->comp_eff0);
    free(p->comp_var0);
    free(p->comp_dyn0);
    free(p->comp_eff);
    free(p->comp_var);
    free(p->comp_dyn);
    free(p->all_eff);
    free(p->all_var);
    free(p->result.eff_status);
    free(p->result.eff_iterations);
    free(p->ws);
    free(p->basis);
    free(p->basis0);
    free(p->basis_m);
    free(p->result.eff_error_before);
    free(p->result.eff_error_after);
    free(p->result.eff_rot_error_after);
    free(p->result.eff_rot_error_before);
    free(p->result.eff_beyond);
    amcik_pose_release(&p->pose);
    memset(p, 0, sizeof *p);
}

void amcik_ik_set_weights(amcik_ik_problem *p, const double *weight)
{
    for (int j = 0; j < p->n_var; j++)
        p->var_weight[j] = weight[p->var_chan[j]];
}

/* Writes the variables of a component into the channel vector (file units). */
static void put_vars(const amcik_ik_problem *p, const ik_comp *c, const ik_ws *w, const double *x,
                     double *chan)
{
    /* The clamp keeps a value that sits on a bound on it after the unit
     * conversion rounds. */
    for (int k = 0; k < c->n_var; k++) {
        int j = c->var[k];
        double v = is_rot(p->var_kind[j]) ? x[j] / p->angle_scale : x[j];
        chan[p->var_chan[j]] = v < w->lo_f[j] ? w->lo_f[j] : (v > w->hi_f[j] ? w->hi_f[j] : v);
    }
}

/* Re-poses the bones in list, recording the world axes of the channels of
 * the bones with variables (straight into p->axes, channel by channel);
 * G only where an effector reads it. */
static void pose_bones(amcik_ik_problem *p, const int *list, int n, const double *chan)
{
    const amcik_skeleton *sk = p->sk;
    for (int k = 0; k < n; k++) {
        int b = list[k];
        double (*axes)[3] = p->bone_var0[b + 1] > p->bone_var0[b]
                                ? (double (*)[3])(p->axes + 3 * (size_t)sk->bones[b].chan_offset)
                                : NULL;
        if (p->eff_bone[b])
            amcik_fk_bone(sk, b, chan, p->angle_scale, &p->pose, axes);
        else
            amcik_fk_bone_local(sk, b, chan, p->angle_scale, &p->pose, axes);
    }
}

static void effector_point(const amcik_ik_problem *p, int i, double pos[3])
{
    const amcik_ik_effector *ef = &p->eff[i];
    const double *end = p->pose.end + 3 * ef->bone;
    double off[3];
    amcik_mat3_vec(p->pose.G + 9 * ef->bone, ef->point, off);
    for (int c = 0; c < 3; c++)
        pos[c] = end[c] + off[c];
}

/* Weighted error vector of the component's active effectors at the current
 * pose and its squared norm; per-effector errors into pos_err/rot_err when
 * given. */
static double error_vector(const amcik_ik_problem *p, const ik_comp *cp, const double *goal,
                           double *e, double *pos_err, double *rot_err)
{
    double sum = 0;
    int row = 0;
    for (int k = 0; k < cp->n_eff; k++) {
        int i = cp->eff[k];
        const amcik_ik_effector *ef = &p->eff[i];
        if (!ef->active)
            continue;
        double sw = sqrt(ef->weight), pos[3], d2 = 0;
        effector_point(p, i, pos);
        for (int c = 0; c < 3; c++) {
            double d = goal[3 * i + c] - pos[c];
            e[row++] = sw * d;
            d2 += d * d;
        }
        sum += ef->weight * d2;
        if (pos_err)
            pos_err[i] = sqrt(d2);
        if (!ef->orientation)
            continue;
        double Rt[9], GT[9], w[3];
        amcik_mat3_transpose(p->pose.G + 9 * ef->bone, GT);
        amcik_mat3_mul(ef->target_R, GT, Rt);
        amcik_rot_log(Rt, w);
        double r2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        for (int c = 0; c < 3; c++)
            e[row++] = sw * w[c];
        sum += ef->weight * r2;
        if (rot_err)
            rot_err[i] = sqrt(r2);
    }
    return sum;
}

/* Fills J (ld rows; column k for the component's variable k) from the
 * current pose and axes; returns the row count. */
static int build_jacobian(const amcik_ik_problem *p, const ik_comp *cp, double *J, int ld)
{
    int row = 0;
    for (int q = 0; q < cp->n_eff; q++) {
        int i = cp->eff[q];
        const amcik_ik_effector *ef = &p->eff[i];
        if (!ef->active)
            continue;
        double sw = sqrt(ef->weight), pos[3];
        effector_point(p, i, pos);
        int rows = ef->orientation ? 6 : 3;
        for (int k = 0; k < cp->n_var; k++) {
            int j = cp->var[k];
            double *col = J + (size_t)k * ld + row;
            col[0] = col[1] = col[2] = 0.0;
            if (ef->orientation)
                col[3] = col[4] = col[5] = 0.0;
            if (!p->affects[(size_t)i * p->n_var + j])
                continue;
            const double *a = p->axes + 3 * (size_t)p->var_chan[j];
            if (!is_rot(p->var_kind[j])) {
                for (int c = 0; c < 3; c++)
                    col[c] = sw * a[c];
                continue;
            }
            const double *r = p->pose.start + 3 * p->var_bone[j];
            double d[3] = {pos[0] - r[0], pos[1] - r[1], pos[2] - r[2]};
            col[0] = sw * (a[1] * d[2] - a[2] * d[1]);
            col[1] = sw * (a[2] * d[0] - a[0] * d[2]);
            col[2] = sw * (a[0] * d[1] - a[1] * d[0]);
            if (ef->orientation)
                for (int c = 0; c < 3; c++)
                    col[3 + c] = sw * a[c];
        }
        row += rows;
    }
    return row;
}

/* Evaluates the component at variables x: channel vector, its bones, error. */
static double evaluate(amcik_ik_problem *p, const ik_comp *cp, ik_ws *w, const double *x,
                       double *pos_err, double *rot_err)
{
    put_vars(p, cp, w, x, w->cur);
    pose_bones(p, cp->dyn, cp->n_dyn, w->cur);
    return error_vector(p, cp, w->goal, w->e, pos_err, rot_err);
}

static int converged(const amcik_ik_problem *p, const ik_comp *cp, const double *pos_err,
                     const double *rot_err, const amcik_ik_options *o)
{
    for (int k = 0; k < cp->n_eff; k++) {
        int i = cp->eff[k];
        if (p->eff[i].active && (pos_err[i] > o->tolerance ||
                                 (p->eff[i].orientation && rot_err[i] > o->orientation_tolerance)))
            return 0;
    }
    return 1;
}

static void lsq_params(const amcik_ik_options *o, amcik_lsq_params *lp)
{
    lp->method = o->method;
    lp->rcond = PINV_RCOND;
    lp->lambda = o->damping;
    lp->gamma_max = SDLS_GAMMA_MAX;
    lp->block_rows = 3;
}

/* col . e over m rows, first to last; the common 3 and 6 rows (one
 * effector, or two, or one with orientation) get copies with m fixed. */
static inline double rows_dot_m(int m, const double *col, const double *e)
{
    double g = 0;
    for (int r = 0; r < m; r++)
        g += col[r] * e[r];
    return g;
}

static double rows_dot(int m, const double *col, const double *e)
{
    return m == 3 ? rows_dot_m(3, col, e) : m == 6 ? rows_dot_m(6, col, e) : rows_dot_m(m, col, e);
}

/* dst = col * sc over m rows, likewise. */
static inline void rows_scale_m(int m, double *dst, const double *col, double sc)
{
    for (int r = 0; r < m; r++)
        dst[r] = col[r] * sc;
}

static void rows_scale(int m, double *dst, const double *col, double sc)
{
    if (m == 3)
        rows_scale_m(3, dst, col, sc);
    else if (m == 6)
        rows_scale_m(6, dst, col, sc);
    else
        rows_scale_m(m, dst, col, sc);
}

/* Solves the free columns of J, each scaled by its weight, for rhs into
 * dfree (in the scaled coordinates); returns the numerical rank of the
 * scaled J_free (singular values above the relative threshold). */
static int solve_free(const ik_comp *cp, ik_ws *w, int m, int nf, const double *rhs,
                      const amcik_lsq_params *lp)
{
    for (int k = 0; k < nf; k++) {
        const double *col = w->J + (size_t)w->free_idx[k] * w->m_max;
        double *dst = w->Jf + (size_t)k * m, sc = w->scale[cp->var[w->free_idx[k]]];
        rows_scale(m, dst, col, sc);
    }
    /* Wide (m < nf), the SVD's accumulated side is U, m x m in the
     * effectors' rows: any earlier basis of the same m is a valid start. */
    int warm = m < nf && (w->warm_m == m || (w->from && w->from_m == m));
    if (warm && w->warm_m != m)
        memcpy(w->U, w->from, (size_t)m * (size_t)m * sizeof(double));
    if (amcik_svd_warm(m, nf, w->Jf, m, w->s, w->U, m, w->V, nf, w->svd_work, warm) !=
        AMCIK_SVD_OK) {
        w->warm_m = 0;
        memset(w->dfree, 0, (size_t)nf * sizeof(double));
        return 0;
    }
    w->warm_m = m < nf ? m : 0;
    amcik_lsq_apply(m, nf, w->Jf, m, w->s, w->U, m, w->V, nf, rhs, w->dfree, lp, w->lsq_work);
    int r = m < nf ? m : nf, rank = 0;
    for (int k = 0; k < r; k++)
        rank += w->s[k] > PINV_RCOND * w->s[0] && w->s[k] > 0;
    return rank;
}

/* The free local columns, from w->freev. */
static int list_free(const ik_comp *cp, ik_ws *w)
{
    int nf = 0;
    for (int k = 0; k < cp->n_var; k++)
        if (w->freev[cp->var[k]])
            w->free_idx[nf++] = k;
    return nf;
}

static double clamp(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* The secondary objective (the top of the file, 4): q = stay_close times
 * the pull toward the source, on the nf free variables of the last solve
 * (w->free_idx), taken as S P S q with
 * P the projector on the null space of the scaled J_free (the first `rank`
 * right singular vectors span its row space), and added to the step.
 * J S P = 0, so the step's effect on the effectors is unchanged to first
 * order; |S P S q| <= |q|, and it descends |x - source|^2, slower for stiff
 * joints and those near a bound. */
static void secondary(const ik_comp *cp, ik_ws *w, int nf, int rank, const amcik_ik_options *o)
{
    for (int k = 0; k < nf; k++) {
        int j = cp->var[w->free_idx[k]];
        w->z[k] = w->scale[j] * o->stay_close * (w->x_src[j] - w->x[j]);
    }
    for (int c = 0; c < rank; c++) {
        const double *v = w->V + (size_t)c * nf;
        double dot = 0;
        for (int k = 0; k < nf; k++)
            dot += v[k] * w->z[k];
        for (int k = 0; k < nf; k++)
            w->z[k] -= dot * v[k];
    }
    for (int k = 0; k < nf; k++) {
        int j = cp->var[w->free_idx[k]];
        w->dx[j] += w->scale[j] * w->z[k];
    }
}

/* The step of one iteration into w->dx (the top of the file, 3 and 4),
 * with the clamping loop.  Returns the rank of the last free Jacobian. */
static int compute_step(const ik_comp *cp, ik_ws *w, int m, const amcik_ik_options *o)
{
    amcik_lsq_params lp;
    lsq_params(o, &lp);
    int rank = 0;
    memcpy(w->e2, w->e, (size_t)m * sizeof(double));
    for (int k = 0; k < cp->n_var; k++) {
        int j = cp->var[k];
        w->dx[j] = 0;
        w->freev[j] = !w->held[j];
    }
    /* Every pass that crosses a bound frees fewer variables, so the loop
     * ends in a pass that crosses none (or with none free): w->free_idx
     * then lists the nf free variables of the last solve. */
    int nf = 0;
    for (int pass = 0; pass <= cp->n_var; pass++) {
        nf = list_free(cp, w);
        if (nf == 0)
            return rank;
        rank = solve_free(cp, w, m, nf, w->e2, &lp);
        int crossed = 0;
        for (int k = 0; k < nf; k++) {
            int j = cp->var[w->free_idx[k]];
            double to = w->x[j] + w->scale[j] * w->dfree[k];
            if (!o->joint_limits || (to >= w->lo[j] && to <= w->hi[j]))
                continue;
            /* Move j to its bound, take that move out of the error left. */
            double bound = to < w->lo[j] ? w->lo[j] : w->hi[j];
            double d = bound - w->x[j];
            w->dx[j] = d;
            w->freev[j] = 0;
            const double *col = w->J + (size_t)w->free_idx[k] * w->m_max;
            for (int r = 0; r < m; r++)
                w->e2[r] -= col[r] * d;
            crossed = 1;
        }
        if (!crossed) {
            for (int k = 0; k < nf; k++)
                w->dx[cp->var[w->free_idx[k]]] = w->scale[cp->var[w->free_idx[k]]] * w->dfree[k];
            break;
        }
    }
    if (o->stay_close > 0 && rank > 0)
        secondary(cp, w, nf, rank, o);
    return rank;
}

static double smoothstep(double x)
{
    x = x < 0 ? 0 : (x > 1 ? 1 : x);
    return x * x * (3 - 2 * x);
}

/* A variable at a bound whose descent direction points outward is held;
 * a disabled one always is.  Records the gradient J^T e on the way, and
 * the column weights (the top of the file, 2). */
static void update_held(const amcik_ik_problem *p, const ik_comp *cp, ik_ws *w, int m,
                        const amcik_ik_options *o)
{
    /* Locals: the byte stores to held could alias anything the loop reads. */
    const double *e = w->e, *J = w->J;
    size_t ld = (size_t)w->m_max;
    int limits = o->joint_limits;
    for (int k = 0; k < cp->n_var; k++) {
        int j = cp->var[k];
        const double *col = J + (size_t)k * ld;
        double g = rows_dot(m, col, e);   /* -dE/dx_j / 2 = J_j . e */
        double x = w->x[j], lo = w->lo[j], hi = w->hi[j];
        double weight = p->var_weight[j], width = hi - lo;
        w->grad[j] = g;
        w->held[j] = !p->var_on[j] || (limits && ((x <= lo && g < 0) || (x >= hi && g > 0)));
        if (limits && isfinite(width)) {
            /* the smaller of the two, as fmin (width is finite and >= 0:
             * neither is NaN, and no zero has a sign to choose) */
            double m0 = is_rot(p->var_kind[j]) ? SOFT_LIMIT_MARGIN : 0.1 * width, m1 = 0.25 * width;
            double margin = m1 < m0 ? m1 : m0;
            double room = g >= 0 ? hi - x : x - lo;
            if (margin > 0 && room < margin)
                weight *= smoothstep(room / margin);
        }
        w->scale[j] = sqrt(weight);
    }
}

/* trial = x + alpha dx, inside the allowed interval, for the component. */
static void trial_point(const ik_comp *cp, ik_ws *w, double alpha, const amcik_ik_options *o)
{
    for (int k = 0; k < cp->n_var; k++) {
        int j = cp->var[k];
        double t = w->x[j] + alpha * w->dx[j];
        w->trial[j] = o->joint_limits ? clamp(t, w->lo[j], w->hi[j]) : t;
    }
}

static double distance3(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* The position goals of the frame (the top of the file, Reach), at the
 * pose just set up: every bone's start and the effectors' rigid segments
 * are those of any pose. */
static void reach_setup(amcik_ik_problem *p, ik_ws *w, const amcik_ik_options *o)
{
    const amcik_skeleton *sk = p->sk;
    for (int i = 0; i < p->n_eff; i++) {
        const amcik_ik_effector *ef = &p->eff[i];
        double *goal = w->goal + 3 * i;
        memcpy(goal, ef->target, 3 * sizeof *goal);
        p->result.eff_beyond[i] = 0;
        if (!ef->active)
            continue;
        double prev[3], span = 0;
        int top = -1, translates = 0;
        effector_point(p, i, prev);
        for (int b = ef->bone; b >= 0 && !translates; b = sk->bones[b].parent) {
            int moving = 0;
            for (int j = p->bone_var0[b]; j < p->bone_var0[b + 1]; j++)
                if (p->var_on[j]) {
                    moving = 1;
                    translates |= !is_rot(p->var_kind[j]);
                }
            if (!moving)
                continue;
            const double *r = p->pose.start + 3 * b;
            span += distance3(prev, r);
            memcpy(prev, r, sizeof prev);
            top = b;
        }
        if (top < 0 || translates || !(span > 0))
            continue;
        double d = distance3(ef->target, prev);
        if (!(d > span + o->tolerance))
            continue;
        for (int c = 0; c < 3; c++)
            goal[c] = prev[c] + (ef->target[c] - prev[c]) * (span / d);
        p->result.eff_beyond[i] = 1;
    }
}

static void frame_setup(amcik_ik_problem *p, ik_ws *w, const double *src, const double *start,
                        const double *near, const amcik_ik_options *o)
{
    memcpy(w->cur, src, (size_t)p->sk->n_channels * sizeof(double));
    int limits = o->joint_limits;
    /* In locals, stored once: the byte store to held could alias them all. */
    for (int j = 0; j < p->n_var; j++) {
        int c = p->var_chan[j], on = p->var_on[j];
        double v = src[c];
        double lo = p->lo[j], hi = p->hi[j];
        if (v < lo)
            lo = v;
        if (v > hi)
            hi = v;
        int rot = is_rot(p->var_kind[j]);
        double to_x = rot ? p->angle_scale : 1.0, x = v * to_x;
        double lo_x = limits ? lo * to_x : -HUGE_VAL, hi_x = limits ? hi * to_x : HUGE_VAL;
        double lo_f = limits ? lo : -HUGE_VAL, hi_f = limits ? hi : HUGE_VAL;
        if (near && rot && o->max_step > 0 && on && !isnan(near[c])) {
            /* The rate box, inside the allowed interval (a point on its
             * bound when the box lies outside it). */
            double step = o->max_step / p->angle_scale, cn = near[c];
            double blo = clamp(cn - step, lo_f, hi_f);
            double bhi = clamp(cn + step, lo_f, hi_f);
            lo_f = blo;
            hi_f = bhi;
            lo_x = blo * to_x;
            hi_x = bhi * to_x;
        }
        w->x_src[j] = x;
        if (!on) {
            lo_x = hi_x = x;
            lo_f = hi_f = v;
        } else if (start) {
            double st = clamp(start[c], lo_f, hi_f);
            w->cur[c] = st;
            x = st * to_x;
        }
        w->x[j] = w->trial[j] = x;
        w->lo[j] = lo_x;
        w->hi[j] = hi_x;
        w->lo_f[j] = lo_f;
        w->hi_f[j] = hi_f;
        w->held[j] = 0;
    }
    pose_bones(p, p->rel, p->n_rel, w->cur);
    reach_setup(p, w, o);
}

/* Whether a variable that could move is held at a bound (a joint limit or
 * the rate box): a part that cannot go on for that reason has reached the
 * closest pose its limits allow (unreachable), not a singular one. */
static int held_at_bound(const ik_comp *cp, const ik_ws *w)
{
    for (int k = 0; k < cp->n_var; k++) {
        int j = cp->var[k];
        if (w->held[j] && w->lo[j] < w->hi[j])
            return 1;
    }
    return 0;
}

/* How far from a least-squares optimum the free variables are: the
 * weighted gradient S J_free^T e relative to |J_free S| |e|, 0 at a
 * stationary point.  Near a target out of reach the error is orthogonal
 * to everything the chain can still do, and this falls to 0 while the
 * error stays. */
static double optimality(const ik_comp *cp, ik_ws *w, int m, int rank)
{
    double g2 = 0;
    for (int k = 0; k < cp->n_var; k++) {
        int j = cp->var[k];
        if (!w->held[j])
            g2 += w->grad[j] * w->grad[j] * w->scale[j] * w->scale[j];
    }
    double e2 = rows_dot(m, w->e, w->e);
    if (rank == 0 || !(w->s[0] > 0) || !(e2 > 0))
        return 0;
    return sqrt(g2 / e2) / w->s[0];
}

/* Errors against the real targets of the effectors whose goal was drawn
 * in, at the pose of the component just evaluated. */
static void beyond_errors(amcik_ik_problem *p, const ik_comp *cp, double *pos_err)
{
    for (int k = 0; k < cp->n_eff; k++) {
        int i = cp->eff[k];
        if (!p->result.eff_beyond[i])
            continue;
        double pos[3];
        effector_point(p, i, pos);
        pos_err[i] = distance3(p->eff[i].target, pos);
    }
}

/* Iterates component c to its end; fills the per-effector results.  Its
 * SVDs start from the last one's basis, the first from the from_m x from_m
 * basis the part's last solve left (none when 0); that of its last SVD is
 * kept for the next. */
static void solve_component(amcik_ik_problem *p, int c, const ik_comp *cp, ik_ws *w,
                            const amcik_ik_options *o, int from_m)
{
    amcik_ik_result *r = &p->result;
    double *basis = p->basis + p->basis0[c];
    w->warm_m = 0;
    w->from = from_m > 0 ? basis : NULL;
    w->from_m = from_m;
    double E = error_vector(p, cp, w->goal, w->e, r->eff_error_before, r->eff_rot_error_before);
    int beyond = 0, max_iterations = o->max_iterations;
    for (int k = 0; k < cp->n_eff; k++) {
        int i = cp->eff[k];
        r->eff_error_after[i] = r->eff_error_before[i];
        r->eff_rot_error_after[i] = r->eff_rot_error_before[i];
        beyond |= p->eff[i].active && r->eff_beyond[i];
    }
    if (beyond)
        beyond_errors(p, cp, r->eff_error_before);
    if (beyond && max_iterations > AMCIK_IK_REACH_ITERATIONS)
        max_iterations = AMCIK_IK_REACH_ITERATIONS;
    int iterations = 0, slow = 0;
    amcik_ik_status status;
    double alpha0 = 1.0;
    for (;;) {
        if (converged(p, cp, r->eff_error_after, r->eff_rot_error_after, o)) {
            status = AMCIK_IK_CONVERGED;
            break;
        }
        if (iterations >= max_iterations) {
            status = AMCIK_IK_MAX_ITERATIONS;
            break;
        }
        int m = build_jacobian(p, cp, w->J, w->m_max);
        update_held(p, cp, w, m, o);
        int rank = compute_step(cp, w, m, o);
        double opt = optimality(cp, w, m, rank);
        /* Backtracking from the last accepted step length (doubled), so a
         * solve near a singular pose does not halve from 1 every time. */
        double alpha = alpha0, E_new = E;
        int accepted = 0;
        /* Each trial writes its errors into the results: the accepted one's
         * are then the errors of the new x, and when none is accepted x is
         * evaluated again below. */
        for (int h = 0; h <= LINE_SEARCH_HALVINGS; h++, alpha *= 0.5) {
            trial_point(cp, w, alpha, o);
            E_new = evaluate(p, cp, w, w->trial, r->eff_error_after, r->eff_rot_error_after);
            if (E_new < E) {
                accepted = 1;
                break;
            }
        }
        iterations++;
        if (!accepted) {
            evaluate(p, cp, w, w->x, r->eff_error_after, r->eff_rot_error_after);
            status = rank == 0 && !held_at_bound(cp, w) ? AMCIK_IK_SINGULAR : AMCIK_IK_UNREACHABLE;
            break;
        }
        alpha0 = alpha * 2 < 1 ? alpha * 2 : 1;
        for (int k = 0; k < cp->n_var; k++)
            w->x[cp->var[k]] = w->trial[cp->var[k]];
        /* Stagnation: the error norm falling by less than STAGNATION_REL a
         * step, several steps running, at a near-stationary point, is the
         * slow crawl toward a pose that cannot reach (the least-squares
         * optimum at a singular boundary).  A slow step far from stationary
         * (a joint crossing a singular pose under damping) goes on. */
        slow = E_new > E * (1 - STAGNATION_REL) * (1 - STAGNATION_REL) && opt < OPTIMALITY_TOL
                   ? slow + 1
                   : 0;
        E = E_new;
        if (slow >= STAGNATION_STEPS && !converged(p, cp, r->eff_error_after, r->eff_rot_error_after, o)) {
            status = AMCIK_IK_UNREACHABLE;
            break;
        }
    }
    if (w->warm_m > 0)
        memcpy(basis, w->U, (size_t)w->warm_m * (size_t)w->warm_m * sizeof(double));
    p->basis_m[c] = w->warm_m;
    /* The pose of the component is that of x here (the last evaluation
     * was of x, or of the accepted trial that became x). */
    if (beyond) {
        beyond_errors(p, cp, r->eff_error_after);
        if (status != AMCIK_IK_SINGULAR)
            status = AMCIK_IK_UNREACHABLE;
    }
    for (int k = 0; k < cp->n_eff; k++) {
        r->eff_status[cp->eff[k]] = status;
        r->eff_iterations[cp->eff[k]] = iterations;
    }
}


static void finish_result(amcik_ik_problem *p, ik_ws *w, double *out)
{
    amcik_ik_result *r = &p->result;
    r->at_limits = 0;
    r->max_delta_deg = 0;
    for (int j = 0; j < p->n_var; j++) {
        if (is_rot(p->var_kind[j])) {
            double d = fabs(w->x[j] - w->x_src[j]) * (180.0 / AMCIK_PI);
            if (d > r->max_delta_deg)
                r->max_delta_deg = d;
        }
        if ((w->x[j] == w->lo[j] || w->x[j] == w->hi[j]) && isfinite(w->x[j]) &&
            w->x[j] != w->x_src[j])
            r->at_limits++;
    }
    r->status = AMCIK_IK_CONVERGED;
    r->iterations = 0;
    r->error_before = r->error_after = 0;
    for (int i = 0; i < p->n_eff; i++) {
        if (!p->eff[i].active)
            continue;
        if (amcik_ik_status_severity(r->eff_status[i]) > amcik_ik_status_severity(r->status))
            r->status = r->eff_status[i];
        if (r->eff_iterations[i] > r->iterations)
            r->iterations = r->eff_iterations[i];
        if (r->eff_error_before[i] > r->error_before)
            r->error_before = r->eff_error_before[i];
        if (r->eff_error_after[i] > r->error_after)
            r->error_after = r->eff_error_after[i];
    }
    if (out != w->cur)
        memcpy(out, w->cur, (size_t)p->sk->n_channels * sizeof(double));
}

static ik_comp component(const amcik_ik_problem *p, int c)
{
    ik_comp cp;
    cp.n_eff = p->comp_eff0[c + 1] - p->comp_eff0[c];
    cp.eff = p->comp_eff + p->comp_eff0[c];
    cp.n_var = p->comp_var0[c + 1] - p->comp_var0[c];
    cp.var = p->comp_var + p->comp_var0[c];
    cp.n_dyn = p->comp_dyn0[c + 1] - p->comp_dyn0[c];
    cp.dyn = p->comp_dyn + p->comp_dyn0[c];
    return cp;
}

const amcik_ik_result *amcik_ik_solve(amcik_ik_problem *p, const double *src, double *out,
                                      const amcik_ik_options *o)
{
    return amcik_ik_solve_from(p, src, NULL, out, o);
}

const amcik_ik_result *amcik_ik_solve_from(amcik_ik_problem *p, const double *src,
                                           const double *start, double *out,
                                           const amcik_ik_options *o)
{
    return amcik_ik_solve_near(p, src, start, NULL, out, o);
}

static const amcik_ik_result *solve(amcik_ik_problem *p, const double *src, const double *start,
                                    const double *near, double *out, const amcik_ik_options *o,
                                    int warm)
{
    ik_ws w;
    ws_layout(p, &w, p->ws);
    amcik_ik_result *r = &p->result;
    size_t n = (size_t)p->n_eff;
    memset(r->eff_error_before, 0, n * sizeof(double));
    memset(r->eff_error_after, 0, n * sizeof(double));
    memset(r->eff_rot_error_before, 0, n * sizeof(double));
    memset(r->eff_rot_error_after, 0, n * sizeof(double));
    memset(r->eff_iterations, 0, n * sizeof(int));
    for (size_t i = 0; i < n; i++)
        r->eff_status[i] = AMCIK_IK_CONVERGED;
    frame_setup(p, &w, src, start, near, o);
    for (int c = 0; c < p->n_comp; c++) {
        ik_comp cp = component(p, c);
        int any = 0;
        for (int k = 0; k < cp.n_eff; k++)
            any |= p->eff[cp.eff[k]].active;
        /* A basis is only ever the last call's: the result then depends on
         * that call alone, not on how the problem was used before it. */
        int from_m = warm ? p->basis_m[c] : 0;
        p->basis_m[c] = 0;
        if (!any)
            continue;
        solve_component(p, c, &cp, &w, o, from_m);
    }
    finish_result(p, &w, out);
    return r;
}

const amcik_ik_result *amcik_ik_solve_near(amcik_ik_problem *p, const double *src,
                                           const double *start, const double *near, double *out,
                                           const amcik_ik_options *o)
{
    return solve(p, src, start, near, out, o, 0);
}

const amcik_ik_result *amcik_ik_solve_next(amcik_ik_problem *p, const double *src,
                                           const double *start, const double *near, double *out,
                                           const amcik_ik_options *o)
{
    return solve(p, src, start, near, out, o, 1);
}

int amcik_ik_jacobian(amcik_ik_problem *p, const double *chan, double *J, int ld)
{
    pose_bones(p, p->rel, p->n_rel, chan);
    ik_comp all = {p->n_eff, p->all_eff, p->n_var, p->all_var, 0, NULL};
    return build_jacobian(p, &all, J, ld);
}

void amcik_ik_effector_position(amcik_ik_problem *p, const double *chan, int i, double pos[3])
{
    pose_bones(p, p->rel, p->n_rel, chan);
    effector_point(p, i, pos);
}

void amcik_ik_effector_positions(amcik_ik_problem *p, const double *chan, double *pos)
{
    pose_bones(p, p->rel, p->n_rel, chan);
    for (int i = 0; i < p->n_eff; i++)
        effector_point(p, i, pos + 3 * i);
}
