/* test_ppe.c - the PPE solver (sph/sph_ppe.h) against independent facts:
 * symmetry and definiteness of the operator on random vectors (and the
 * operator against sph_ops_laplacian), manufactured solutions (periodic;
 * Dirichlet channel through mirrors), iteration count vs N, the null space
 * of a closed box (fails without the projection, converges with it), the
 * divergence after the projection of a random velocity field, warm start,
 * thread invariance, NaN and iteration-cap statuses.
 */
#include "sph/sph_cells.h"
#include "sph/sph_ops.h"
#include "sph/sph_ppe.h"
#include "tests/check.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define PI SPH_KERNEL_PI


/* Particle set in the unit box: m^dim jittered lattice; per axis either
 * periodic (wall[a] = 0) or closed by flat walls at 0 and 1 with a mirror
 * rule (wall[a] = 1 Neumann a = +1, 2 Dirichlet a = -1, b = 2 psi_w).
 * Mirrors: every combination of reflections in the walls a particle is
 * within 2h of (faces, edges, corners), so the folded operator stays
 * symmetric; a[k] is the product of the walls' a; b only for single
 * reflections in a Dirichlet wall (the tests use no Dirichlet corners). */
typedef struct set {
    int dim, nf, nm, n, m;
    double dx, h, psi_w;
    double (*x)[3];
    double *V, *a, *b;
    int *src;
    sph_cells cells;
    sph_domain od;
    sph_ppe_desc pd;
} set;

static void set_build(set *s, int dim, int m, double jit, const int wall[3], double psi_w)
{
    sph_cells_desc cd;
    int i, a, nf = 1, cap, k = 0;
    memset(s, 0, sizeof *s);
    s->dim = dim; s->m = m; s->dx = 1.0 / m; s->h = 1.3 * s->dx; s->psi_w = psi_w;
    for (a = 0; a < dim; a++) nf *= m;
    cap = 8 * nf;
    s->x = malloc((size_t)cap * sizeof *s->x);
    s->src = malloc((size_t)cap * sizeof(int));
    s->a = malloc((size_t)cap * sizeof(double));
    s->b = malloc((size_t)cap * sizeof(double));
    for (i = 0; i < nf; i++) {
        int r = i;
        for (a = 0; a < 3; a++) {
            double v;
            if (a >= dim) { s->x[i][a] = 0.0; continue; }
            v = ((r % m) + 0.5 + jit * (2.0 * check_rnd() - 1.0)) * s->dx;
            r /= m;
            if (v < 0) v += 1.0;
            if (v >= 1.0) v -= 1.0;
            s->x[i][a] = v;
        }
    }
    for (i = 0; i < nf; i++) { /* mirrors: product of reflections */
        int opt[3][3], nopt[3], c[3], combo, ncombo = 1;
        for (a = 0; a < 3; a++) {
            nopt[a] = 1; opt[a][0] = 0;
            if (a < dim && wall[a]) {
                if (s->x[i][a] < 2 * s->h) opt[a][nopt[a]++] = 1;
                if (s->x[i][a] > 1 - 2 * s->h) opt[a][nopt[a]++] = 2;
            }
            ncombo *= nopt[a];
        }
        for (combo = 1; combo < ncombo; combo++) {
            int t = combo, refl = 0;
            double am = 1.0;
            for (a = 0; a < 3; a++) { c[a] = opt[a][t % nopt[a]]; t /= nopt[a]; }
            memcpy(s->x[nf + k], s->x[i], sizeof s->x[i]);
            for (a = 0; a < 3; a++) {
                if (!c[a]) continue;
                s->x[nf + k][a] = c[a] == 1 ? -s->x[i][a] : 2.0 - s->x[i][a];
                am *= wall[a] == 2 ? -1.0 : 1.0;
                refl++;
            }
            s->src[k] = i;
            s->a[k] = am;
            s->b[k] = (am < 0 && refl == 1) ? 2.0 * psi_w : 0.0;
            k++;
        }
    }
    s->nf = nf; s->nm = k; s->n = nf + k;
    memset(&cd, 0, sizeof cd);
    cd.dim = dim; cd.radius = 2.0 * s->h;
    memset(&s->od, 0, sizeof s->od);
    memset(&s->pd, 0, sizeof s->pd);
    s->od.dim = s->pd.dom.dim = dim; s->od.h = s->pd.dom.h = s->h;
    for (a = 0; a < 3; a++) {
        cd.lo[a] = wall[a] ? -2.0 * s->h : 0.0;
        cd.hi[a] = wall[a] ? 1.0 + 2.0 * s->h : 1.0;
        cd.periodic[a] = !wall[a];
        s->od.period[a] = s->pd.dom.period[a] = (a < dim && !wall[a]) ? 1.0 : 0.0;
    }
    CHECK_EQ_INT(sph_cells_init(&s->cells, &cd), SPH_OK);
    CHECK_EQ_INT(sph_cells_build(&s->cells, s->n, (const double (*)[3])s->x), SPH_OK);
    s->V = malloc((size_t)s->n * sizeof(double));
    sph_ops_volume(&s->od, s->nf, s->cells.nb_start, s->cells.nb, (const double (*)[3])s->x, s->V);
    for (k = 0; k < s->nm; k++) s->V[nf + k] = s->V[s->src[k]];
}

static void set_free(set *s)
{
    sph_cells_free(&s->cells);
    free(s->x); free(s->V); free(s->a); free(s->b); free(s->src);
}

static int set_setup(set *s, sph_ppe *p)
{
    return sph_ppe_setup(p, s->nf, s->nm, s->cells.nb_start, s->cells.nb,
                         (const double (*)[3])s->x, s->V, s->src, s->a, s->b);
}

static double dot(int n, const double *a, const double *b)
{
    double t = 0;
    int i;
    for (i = 0; i < n; i++) t += a[i] * b[i];
    return t;
}

/* 1. Symmetry: v.Aw = w.Av on random vectors to rounding, v.Av > 0;
 *    A v = -V lap v (sph_ops_laplacian with mirrors a v_src), and the
 *    unscaled Morris rows are not symmetric when the volumes differ. */
static void test_symmetry(int dim, const int wall[3], const char *name)
{
    set s;
    sph_ppe p;
    double *v, *w, *Av, *Aw, *lv, *lw, vAw, wAv, vAv, scale, asym_plain, maxdiff = 0, lscale = 0;
    int i, k;
    set_build(&s, dim, dim == 2 ? 32 : 12, 0.1, wall, 0.0);
    v = malloc((size_t)s.n * sizeof(double)); w = malloc((size_t)s.n * sizeof(double));
    Av = malloc((size_t)s.nf * sizeof(double)); Aw = malloc((size_t)s.nf * sizeof(double));
    lv = malloc((size_t)s.nf * sizeof(double)); lw = malloc((size_t)s.nf * sizeof(double));
    for (i = 0; i < s.n; i++) { v[i] = check_rnd() - 0.5; w[i] = check_rnd() - 0.5; }
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    CHECK_EQ_INT(sph_ppe_apply(&p, v, Av), SPH_OK);
    CHECK_EQ_INT(sph_ppe_apply(&p, w, Aw), SPH_OK);
    vAw = dot(s.nf, v, Aw); wAv = dot(s.nf, w, Av); vAv = dot(s.nf, v, Av);
    scale = sqrt(dot(s.nf, v, v) * dot(s.nf, Aw, Aw));
    /* The apply filled the mirror entries (a v_src): the Laplacian of the
     * operators header on the same values must be -A v / V. */
    sph_ops_laplacian(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V, NULL, v, lv);
    sph_ops_laplacian(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V, NULL, w, lw);
    for (i = 0; i < s.nf; i++) {
        maxdiff = fmax(maxdiff, fabs(-s.V[i] * lv[i] - Av[i]));
        lscale = fmax(lscale, fabs(Av[i]));
    }
    asym_plain = fabs(dot(s.nf, v, lw) - dot(s.nf, w, lv)) /
                 sqrt(dot(s.nf, v, v) * dot(s.nf, lw, lw));
    printf("symmetry %-24s n %6d mirrors %5d  |vAw-wAv|/|v||Aw| %.2e  vAv/|v||Av| %.3f"
           "  unscaled rows %.2e  A vs -V lap %.1e\n", name, s.nf, s.nm,
           fabs(vAw - wAv) / scale, vAv / sqrt(dot(s.nf, v, v) * dot(s.nf, Av, Av)),
           asym_plain, maxdiff / lscale);
    CHECK(fabs(vAw - wAv) <= 1e-13 * scale);
    CHECK(vAv > 0);
    CHECK(maxdiff <= 1e-12 * lscale);
    /* Why the rows are scaled by V_i: the unscaled Morris rows are
     * asymmetric as soon as the volumes differ (observed 1.6e-5 .. 4e-4 at
     * this jitter), 1e10 times more than the scaled operator. */
    CHECK(asym_plain > 1e-6 && asym_plain > 1e6 * fabs(vAw - wAv) / scale);
    for (k = 0; k < s.nm; k++) CHECK(v[s.nf + k] == s.a[k] * v[s.src[k]]);
    sph_ppe_free(&p);
    free(v); free(w); free(Av); free(Aw); free(lv); free(lw);
    set_free(&s);
}

/* 2. Manufactured periodic solution psi = sin(2 pi x) sin(2 pi y) [m^2/s^2]
 *    (times cos(2 pi z) in 3D). Discrete rhs = lap_h psi: the solver must
 *    return psi itself (up to a constant) to about tol x condition; the
 *    analytic rhs -k^2 psi measures the discretisation error. Prints the
 *    iterations vs N. */
static double mfield(int dim, const double *p)
{
    double v = sin(2 * PI * p[0]) * sin(2 * PI * p[1]);
    return dim == 3 ? v * cos(2 * PI * p[2]) : v;
}

static void test_manufactured(int dim, int m, int *iters_out)
{
    static const int per[3] = {0, 0, 0};
    set s;
    sph_ppe p;
    sph_ppe_result res;
    double *ex, *rhs, *psi, k2 = (dim == 3 ? 12.0 : 8.0) * PI * PI, e_disc = 0, e_an = 0, mean = 0, vs = 0;
    int i, st;
    set_build(&s, dim, m, 0.05, per, 0.0);
    ex = malloc((size_t)s.n * sizeof(double)); rhs = malloc((size_t)s.nf * sizeof(double));
    psi = calloc((size_t)s.n, sizeof(double));
    for (i = 0; i < s.nf; i++) ex[i] = mfield(dim, s.x[i]);
    for (i = 0; i < s.nf; i++) { mean += s.V[i] * ex[i]; vs += s.V[i]; }
    for (i = 0; i < s.nf; i++) ex[i] -= mean / vs; /* the solver's gauge */
    sph_ops_laplacian(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V, NULL, ex, rhs);
    s.pd.tol = 1e-8;
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    st = sph_ppe_solve(&p, rhs, psi, &res);
    CHECK_EQ_INT(st, SPH_OK);
    CHECK(res.residual <= 1e-8);
    CHECK_EQ_INT(res.projected, 1);
    for (i = 0; i < s.nf; i++) e_disc = fmax(e_disc, fabs(psi[i] - ex[i]));
    *iters_out = res.iterations;
    /* Analytic rhs, cold start again. */
    for (i = 0; i < s.nf; i++) { rhs[i] = -k2 * mfield(dim, s.x[i]); psi[i] = 0; }
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_OK);
    for (i = 0; i < s.nf; i++) e_an = fmax(e_an, fabs(psi[i] - ex[i]));
    printf("manufactured %dD n %6d  iterations %4d  residual %.2e  max|psi - psi_exact|: "
           "discrete rhs %.2e, analytic rhs %.2e\n", dim, s.nf, *iters_out, res.residual, e_disc, e_an);
    /* tol 1e-8 on the residual; the error is at most cond x 1e-8 (cond ~
     * (1/dx)^2 ~ 1e4): observed <= 1e-7 for all sizes. */
    CHECK(e_disc < 1e-5);
    /* Discretisation error of the solution, observed 5.2 - 6.1 % (2D, not
     * decreasing with N: at fixed h/dx = 1.3 the lattice's second moment,
     * hence the Laplacian of a quadratic, is 4.7 % off; test_ops) and
     * 9.6 % (3D, 16^3, k h = 0.89): fences at 2x. */
    CHECK(e_an < (dim == 2 ? 0.12 : 0.19));
    sph_ppe_free(&p);
    free(ex); free(rhs); free(psi);
    set_free(&s);
}

/* 3. Dirichlet channel: x periodic, walls at y = 0 and 1 with psi_w = 1,
 *    psi = 1 + sin(pi y) cos(2 pi x): psi - 1 is odd about both walls, so
 *    the mirror rule a = -1, b = 2 psi_w is exact. No null space: auto
 *    must not project. Discrete rhs (mirrors with the same rule) recovers
 *    psi; the analytic rhs gives the discretisation error. */
static void test_dirichlet(void)
{
    static const int wall[3] = {0, 2, 0};
    set s;
    sph_ppe p;
    sph_ppe_result res;
    double *ex, *rhs, *psi, e_disc = 0, e_an = 0, e_mir = 0, k2 = 5.0 * PI * PI;
    int i, k;
    set_build(&s, 2, 48, 0.05, wall, 1.0);
    ex = malloc((size_t)s.n * sizeof(double)); rhs = malloc((size_t)s.nf * sizeof(double));
    psi = calloc((size_t)s.n, sizeof(double));
    for (i = 0; i < s.nf; i++) ex[i] = 1.0 + sin(PI * s.x[i][1]) * cos(2 * PI * s.x[i][0]);
    for (k = 0; k < s.nm; k++) ex[s.nf + k] = s.a[k] * ex[s.src[k]] + s.b[k];
    sph_ops_laplacian(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V, NULL, ex, rhs);
    s.pd.tol = 1e-9;
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_OK);
    CHECK_EQ_INT(res.projected, 0);
    for (i = 0; i < s.nf; i++) e_disc = fmax(e_disc, fabs(psi[i] - ex[i]));
    for (k = 0; k < s.nm; k++) e_mir = fmax(e_mir, fabs(psi[s.nf + k] - ex[s.nf + k]));
    for (i = 0; i < s.nf; i++) { rhs[i] = -k2 * (ex[i] - 1.0); psi[i] = 0; }
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_OK);
    for (i = 0; i < s.nf; i++) e_an = fmax(e_an, fabs(psi[i] - ex[i]));
    printf("dirichlet channel 2D n %d mirrors %d  iterations %d  max err: discrete rhs %.2e "
           "(mirrors %.2e), analytic rhs %.2e\n", s.nf, s.nm, res.iterations, e_disc, e_mir, e_an);
    CHECK(e_disc < 1e-6); /* observed 3e-9 */
    CHECK(e_mir < 1e-6);
    CHECK(e_an < 0.11);   /* observed 0.054 (see the periodic case); 2x */
    sph_ppe_free(&p);
    free(ex); free(rhs); free(psi);
    set_free(&s);
}

/* Random smooth velocity: four Fourier modes of the unit box (wave
 * vectors 2 pi (1,0,0), (0,1,0), (1,1,0), (1,0,1)), random amplitudes and
 * phases per component: k h <= 0.58 at the sizes used. */
static void smooth_u(int dim, const double *p, const double c[24], double u[3])
{
    static const double kv[4][3] = { {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 1} };
    int a, q;
    for (a = 0; a < 3; a++) {
        u[a] = 0;
        if (a >= dim) continue;
        for (q = 0; q < 4; q++) {
            const double *cc = c + 6 * q; /* amplitudes cc[0..2], phases cc[3..5] */
            double arg = 2 * PI * (kv[q][0] * p[0] + kv[q][1] * p[1] + kv[q][2] * p[2]);
            u[a] += cc[a] * sin(arg + 3 * cc[3 + a]);
        }
    }
}

/* Free-slip mirror velocity: the reflected axes' components change sign. */
static void mirror_u(const set *s, double (*u)[3])
{
    int k, a;
    for (k = 0; k < s->nm; k++) {
        const double *xs = s->x[s->src[k]], *xm = s->x[s->nf + k];
        for (a = 0; a < 3; a++)
            u[s->nf + k][a] = xm[a] != xs[a] ? -u[s->src[k]][a] : u[s->src[k]][a];
    }
}

/* 4. Closed box with Neumann walls on every side: rhs = div u* / dt of a
 *    random velocity (free-slip mirrors) is inconsistent on the disordered
 *    set; without the projection CG must fail to reach the tolerance, with
 *    it converge. Then the corrected field u = u* - dt grad psi: its
 *    discrete divergence must drop. */
static void test_nullspace_and_projection(int dim, int m, int smooth, const int wall[3])
{
    set s;
    sph_ppe p;
    sph_ppe_result r_no, r_yes;
    double (*u)[3], (*g)[3], *rhs, *psi, *dv, c[24], dt = 1e-3, d0, d1;
    int i, a, st_no, st_yes;
    set_build(&s, dim, m, 0.05, wall, 0.0);
    u = malloc((size_t)s.n * sizeof *u); g = malloc((size_t)s.nf * sizeof *g);
    rhs = malloc((size_t)s.nf * sizeof(double)); dv = malloc((size_t)s.nf * sizeof(double));
    psi = calloc((size_t)s.n, sizeof(double));
    for (i = 0; i < 24; i++) c[i] = 2 * check_rnd() - 1;
    for (i = 0; i < s.nf; i++) {
        if (smooth) smooth_u(dim, s.x[i], c, u[i]);
        else for (a = 0; a < 3; a++) u[i][a] = a < dim ? 2 * check_rnd() - 1 : 0;
    }
    mirror_u(&s, u);
    sph_ops_divergence(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V,
                       (const double (*)[3])u, dv);
    for (i = 0; i < s.nf; i++) rhs[i] = dv[i] / dt;
    d0 = sqrt(dot(s.nf, dv, dv));
    s.pd.tol = 1e-8;
    s.pd.max_iter = 1500;
    s.pd.nullspace = -1;
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    st_no = sph_ppe_solve(&p, rhs, psi, &r_no);
    s.pd.nullspace = 0;
    sph_ppe_free(&p);
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    memset(psi, 0, (size_t)s.n * sizeof(double));
    st_yes = sph_ppe_solve(&p, rhs, psi, &r_yes);
    printf("%s %dD %s n %d mirrors %d, sum f/|f| = %.2e: without projection %s after %d "
           "iterations (residual %.2e); with: %s after %d (residual %.2e)\n",
           wall[0] ? "closed box" : "periodic  ", dim, smooth ? "smooth u*" : "noise u* ", s.nf, s.nm, r_yes.rhs_mean,
           sph_status_str(st_no), r_no.iterations, r_no.residual,
           sph_status_str(st_yes), r_yes.iterations, r_yes.residual);
    CHECK_EQ_INT(st_no, SPH_ERR_NOCONV);
    CHECK(r_no.residual > 1e-6);       /* stalls far above the tolerance */
    CHECK_EQ_INT(st_yes, SPH_OK);
    CHECK(r_yes.residual <= 1e-8);
    CHECK_EQ_INT(r_yes.projected, 1);
    /* Corrector and the divergence of the corrected field. */
    sph_ops_gradient(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V,
                     NULL, psi, g);
    for (i = 0; i < s.nf; i++)
        for (a = 0; a < 3; a++) u[i][a] -= dt * g[i][a];
    mirror_u(&s, u);
    sph_ops_divergence(&s.od, s.nf, s.cells.nb_start, s.cells.nb, (const double (*)[3])s.x, s.V,
                       (const double (*)[3])u, dv);
    d1 = sqrt(dot(s.nf, dv, dv));
    printf("  projection: |div u|/|div u*| = %.3e (grad and div are not the factors of the "
           "Laplacian, so not to rounding)\n", d1 / d0);
    /* Observed |div u|/|div u*|: periodic smooth 0.066 (2D) / 0.065 (3D);
     * closed box smooth 0.25 (2D) / 0.32 (3D): the random u* has a normal
     * component at the walls, which the free-slip mirrors turn into a
     * divergence layer of width h that the discrete projection removes
     * worst; noise 0.70 (most energy at the lattice scale, where div(grad)
     * and the Morris Laplacian differ most). Fences: 2x the smooth cases;
     * for noise only a reduction is asserted. */
    if (smooth) CHECK(d1 / d0 < (wall[0] ? (dim == 2 ? 0.50 : 0.65) : 0.13));
    else CHECK(d1 / d0 < 1.0);
    sph_ppe_free(&p);
    free(u); free(g); free(rhs); free(dv); free(psi);
    set_free(&s);
}

/* 5. Warm start: the second solve after a 1 % change of the rhs from the
 *    previous psi needs fewer iterations than from zero. */
static void test_warm_start(void)
{
    static const int per[3] = {0, 0, 0};
    set s;
    sph_ppe p;
    sph_ppe_result r0, rw, rc;
    double *rhs, *psi, *psi2;
    int i;
    set_build(&s, 2, 64, 0.05, per, 0.0);
    rhs = malloc((size_t)s.nf * sizeof(double));
    psi = calloc((size_t)s.n, sizeof(double)); psi2 = calloc((size_t)s.n, sizeof(double));
    for (i = 0; i < s.nf; i++) rhs[i] = -8 * PI * PI * mfield(2, s.x[i]);
    s.pd.tol = 1e-6;
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &r0), SPH_OK);
    for (i = 0; i < s.nf; i++)
        rhs[i] *= 1.0 + 0.01 * sin(2 * PI * s.x[i][0] + 1.0);
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &rw), SPH_OK);
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi2, &rc), SPH_OK);
    printf("warm start 2D n %d: first solve %d, after a 1%% rhs change: warm %d (start residual "
           "%.2e), cold %d iterations\n", s.nf, r0.iterations, rw.iterations, rw.residual0, rc.iterations);
    CHECK(rw.iterations < rc.iterations);
    CHECK(rw.residual0 < 0.1);
    sph_ppe_free(&p);
    free(rhs); free(psi); free(psi2);
    set_free(&s);
}

/* 6. Statuses and thread invariance. */
static void test_status(void)
{
    static const int per[3] = {0, 0, 0};
    set s;
    sph_ppe p;
    sph_ppe_result res;
    sph_ppe_desc bad;
    double *rhs, *psi;
    int i, ok = 1;
    set_build(&s, 2, 32, 0.05, per, 0.0);
    rhs = malloc((size_t)s.nf * sizeof(double)); psi = calloc((size_t)s.n, sizeof(double));
    for (i = 0; i < s.nf; i++) rhs[i] = -8 * PI * PI * mfield(2, s.x[i]);
    s.pd.max_iter = 3;
    CHECK_EQ_INT(sph_ppe_init(&p, &s.pd), SPH_OK);
    CHECK_EQ_INT(set_setup(&s, &p), SPH_OK);
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_ERR_NOCONV);
    CHECK_EQ_INT(res.iterations, 3);
    CHECK(res.residual > 1e-6 && res.residual < 1.0);
    for (i = 0; i < s.nf; i++) ok &= isfinite(psi[i]) && psi[i] != 0.0;
    CHECK(ok); /* the last iterate stays in psi */
    rhs[7] = NAN;
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_ERR_NAN);
    /* zero rhs: psi = 0, no iterations */
    for (i = 0; i < s.nf; i++) rhs[i] = 0.0;
    CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_OK);
    CHECK_EQ_INT(res.iterations, 0);
    CHECK(psi[5] == 0.0);
    sph_ppe_free(&p);
    memset(&bad, 0, sizeof bad);
    CHECK_EQ_INT(sph_ppe_init(&p, &bad), SPH_ERR_ARG); /* h = 0 */
    bad.dom.h = 1; bad.nullspace = 2;
    CHECK_EQ_INT(sph_ppe_init(&p, &bad), SPH_ERR_ARG);
    bad.nullspace = 0;
    CHECK_EQ_INT(sph_ppe_init(&p, &bad), SPH_OK);
    {
        int src_bad = s.nf; /* a mirror whose source is not a fluid particle */
        int64_t *st2 = malloc(((size_t)s.nf + 1) * sizeof *st2);
        double *V2 = malloc((size_t)s.n * sizeof *V2);
        CHECK_EQ_INT(sph_ppe_setup(&p, s.nf, 1, s.cells.nb_start, s.cells.nb,
                                   (const double (*)[3])s.x, s.V, &src_bad, NULL, NULL), SPH_ERR_ARG);
        /* a good setup, then one with a NaN volume: the solve must refuse,
         * not return the earlier setup's (or a zero) answer as SPH_OK */
        CHECK_EQ_INT(sph_ppe_setup(&p, s.nf, 0, s.cells.nb_start, s.cells.nb,
                                   (const double (*)[3])s.x, s.V, NULL, NULL, NULL), SPH_OK);
        memcpy(V2, s.V, (size_t)s.n * sizeof *V2);
        V2[3] = NAN;
        CHECK_EQ_INT(sph_ppe_setup(&p, s.nf, 0, s.cells.nb_start, s.cells.nb,
                                   (const double (*)[3])s.x, V2, NULL, NULL, NULL), SPH_ERR_NAN);
        for (i = 0; i < s.nf; i++) rhs[i] = 1.0 - 2.0 * (i % 2);
        CHECK_EQ_INT(sph_ppe_solve(&p, rhs, psi, &res), SPH_ERR_ARG);
        CHECK_EQ_INT(sph_ppe_apply(&p, psi, rhs), SPH_ERR_ARG);
        /* row offsets that decrease inside (the ends still agree): refused
         * with the row, before any coefficient is written */
        memcpy(st2, s.cells.nb_start, ((size_t)s.nf + 1) * sizeof *st2);
        st2[s.nf / 2] = st2[s.nf] + 1000;
        CHECK_EQ_INT(sph_ppe_setup(&p, s.nf, 0, st2, s.cells.nb, (const double (*)[3])s.x, s.V,
                                   NULL, NULL, NULL), SPH_ERR_ARG);
        CHECK_EQ_INT(p.err.index, s.nf / 2);
        free(st2);
        free(V2);
    }
    sph_ppe_free(&p);
#ifdef _OPENMP
    { /* Same bits with 1 and 2 threads (fixed-block reductions). */
        double *p1 = calloc((size_t)s.n, sizeof(double)), *p2 = calloc((size_t)s.n, sizeof(double));
        sph_ppe_result a1, a2;
        int nt = omp_get_max_threads();
        /* above SPH_PPE_PAR_MIN rows, so the loops really run in parallel */
        set_free(&s);
        set_build(&s, 2, 128, 0.05, per, 0.0);
        free(rhs); free(p1); free(p2);
        rhs = malloc((size_t)s.nf * sizeof(double));
        p1 = calloc((size_t)s.n, sizeof(double)); p2 = calloc((size_t)s.n, sizeof(double));
        for (i = 0; i < s.nf; i++) rhs[i] = -8 * PI * PI * mfield(2, s.x[i]);
        s.pd.max_iter = 0;
        sph_ppe_init(&p, &s.pd);
        set_setup(&s, &p);
        omp_set_num_threads(1);
        CHECK_EQ_INT(sph_ppe_solve(&p, rhs, p1, &a1), SPH_OK);
        omp_set_num_threads(2);
        CHECK_EQ_INT(sph_ppe_solve(&p, rhs, p2, &a2), SPH_OK);
        omp_set_num_threads(nt);
        CHECK_EQ_INT(a1.iterations, a2.iterations);
        CHECK(memcmp(p1, p2, (size_t)s.n * sizeof(double)) == 0);
        printf("threads 1 vs 2: %d and %d iterations, psi bitwise %s\n", a1.iterations,
               a2.iterations, memcmp(p1, p2, (size_t)s.n * sizeof(double)) ? "different" : "equal");
        sph_ppe_free(&p);
        free(p1); free(p2);
    }
#endif
    free(rhs); free(psi);
    set_free(&s);
}

int main(void)
{
    static const int per[3] = {0, 0, 0}, neu[3] = {1, 1, 1}, mixed[3] = {0, 2, 1};
    int it[3], q;
    static const int sizes[3] = {32, 64, 128};
    test_symmetry(2, per, "2D periodic");
    test_symmetry(2, neu, "2D Neumann box");
    test_symmetry(2, mixed, "2D Dirichlet/Neumann");
    test_symmetry(3, neu, "3D Neumann box");
    for (q = 0; q < 3; q++) test_manufactured(2, sizes[q], &it[q]);
    printf("iterations vs N (2D, tol 1e-8): %d %d %d for n = %d %d %d\n", it[0], it[1], it[2],
           sizes[0] * sizes[0], sizes[1] * sizes[1], sizes[2] * sizes[2]);
    /* CG on a Laplacian: iterations ~ sqrt(cond) ~ 1/dx. Fence: growth by
     * at most 3x per doubling of the resolution (observed ~2x). */
    CHECK(it[0] < it[1] && it[1] < it[2] && it[2] < 9 * it[0]);
    test_manufactured(3, 16, &it[0]);
    test_dirichlet();
    test_nullspace_and_projection(2, 40, 1, neu);
    test_nullspace_and_projection(2, 40, 0, neu);
    test_nullspace_and_projection(3, 20, 1, neu);
    test_nullspace_and_projection(2, 40, 1, per);
    test_nullspace_and_projection(2, 40, 0, per);
    test_nullspace_and_projection(3, 20, 1, per);
    test_warm_start();
    test_status();
    return CHECK_DONE();
}
