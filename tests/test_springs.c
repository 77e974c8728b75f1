/* test_springs.c - the spring network (sph/sph_springs.h) against
 * independent references: an O(N^2) force from a dense bond matrix, the
 * energy's gradient, Newton's third law, brute-force bond sets after
 * switching, growth, remapping and breaking, the exact largest eigenvalue
 * (Lanczos on an analytic Hessian) for the stability bound, the energy
 * invariant of velocity Verlet with the run beyond the limit diverging, and
 * the tension test on a bonded cube against the lattice's elastic constants.
 * SPH_VALIDATE=1 adds larger cubes to the calibration.
 */
#include "sph/sph_springs.h"
#include "sph/sph_cells.h"
#include "tests/check.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

typedef double vec3[3];
#define CX(p) ((const double (*)[3])(p))

static double rnd(uint64_t *s) /* [0, 1) */
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

/* Nearest-image difference by round(): a different route from the header's
 * single conditional shift. */
static double img(const double *a, const double *b, const double L[3], double e[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        e[k] = a[k] - b[k];
        if (L && L[k] > 0) e[k] -= L[k] * round(e[k] / L[k]);
    }
    return sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

/* nx * ny * nz lattice of spacing dx from the origin, jittered by +-jit dx. */
static int lattice(int nx, int ny, int nz, double dx, double jit, uint64_t *s, vec3 *x)
{
    int i, j, k, c = 0;
    for (k = 0; k < nz; k++)
        for (j = 0; j < ny; j++)
            for (i = 0; i < nx; i++, c++) {
                x[c][0] = (i + 0.5 + jit * (2 * rnd(s) - 1)) * dx;
                x[c][1] = (j + 0.5 + jit * (2 * rnd(s) - 1)) * dx;
                x[c][2] = (k + 0.5 + jit * (2 * rnd(s) - 1)) * dx;
            }
    return c;
}

/* Neighbour lists of radius r in the box [0, hi] (periodic where per). */
static int lists(sph_cells *c, int n, vec3 *x, double r, const double hi[3],
                 const int per[3])
{
    sph_cells_desc cd;
    int k;
    memset(&cd, 0, sizeof cd);
    cd.dim = 3;
    cd.radius = r;
    for (k = 0; k < 3; k++) {
        cd.lo[k] = per && per[k] ? 0.0 : -hi[k];
        cd.hi[k] = per && per[k] ? hi[k] : 2.0 * hi[k];
        cd.periodic[k] = per ? per[k] : 0;
    }
    if (sph_cells_init(c, &cd) != SPH_OK) return -1;
    return sph_cells_build(c, n, CX(x));
}

/* Dense rest matrix R[i n + j] (-1: no bond) from the network's bonds. */
static double *dense(const sph_springs *net, int n)
{
    double *R = malloc((size_t)n * n * sizeof *R);
    int64_t b, t;
    for (t = 0; t < (int64_t)n * n; t++) R[t] = -1.0;
    for (b = 0; b < net->nbond; b++) {
        int i = net->bond[b].i, j = net->bond[b].j;
        R[(size_t)i * n + j] = R[(size_t)j * n + i] = net->bond[b].rest;
    }
    return R;
}

/* O(N^2) eq. 4.16 over every pair, plus anchors (ai, ax, ar, na). */
static void brute_force(int n, vec3 *x, const double *m, const double *R, double k,
                        const double L[3], int na, const int *ai, vec3 *ax,
                        const double *ar, vec3 *f)
{
    int i, j, a;
    for (i = 0; i < n; i++) {
        double s[3] = {0, 0, 0}, e[3], l;
        for (j = 0; j < n; j++) {
            double r0 = R[(size_t)i * n + j];
            if (j == i || r0 < 0) continue;
            l = img(x[i], x[j], L, e);
            for (a = 0; a < 3; a++) s[a] += (r0 - l) * e[a] / l;
        }
        for (j = 0; j < na; j++) {
            if (ai[j] != i) continue;
            l = img(x[i], ax[j], L, e);
            for (a = 0; a < 3; a++) s[a] += (ar[j] - l) * e[a] / l;
        }
        for (a = 0; a < 3; a++) f[i][a] = k / m[i] * s[a];
    }
}

static double max_abs_diff(int n, vec3 *a, vec3 *b, double *scale)
{
    double d = 0, s = 0;
    int i, k;
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++) {
            if (fabs(a[i][k] - b[i][k]) > d) d = fabs(a[i][k] - b[i][k]);
            if (fabs(b[i][k]) > s) s = fabs(b[i][k]);
        }
    if (scale) *scale = s;
    return d;
}

static void test_desc(void)
{
    sph_springs_desc d;
    sph_springs net;
    memset(&d, 0, sizeof d);
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_ERR_ARG); /* dx, k_e missing */
    d.dx = 1e-3; d.k_e = 10;
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_OK);
    CHECK_NEAR(net.d.h, 1.3e-3, 1e-18);
    CHECK_NEAR(net.d.radius, 2.6e-3, 1e-18);
    CHECK_NEAR(net.d.l_max, 1.1 * 2.6e-3, 1e-18);
    CHECK_NEAR(net.d.l0, 1e-3 * sqrt(2.0), 1e-18);
    CHECK_NEAR(net.d.anchor_dist, 0.5e-3, 1e-18);
    CHECK_NEAR(net.k, 1e-2, 1e-18); /* k = k_e dx [N/m] */
    d.l_max = 2.0e-3;                /* not beyond the bonding radius */
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_ERR_ARG);
    d.l_max = 0; d.dom.period[1] = 5e-3; /* period <= 2 l_max */
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_ERR_ARG);
    d.dom.period[1] = 0; d.rest = 7;
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_ERR_ARG);
    d.rest = SPH_SPRINGS_REST_FIXED;
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_OK);
    CHECK_EQ_INT(sph_springs_add(&net, 3, 3, 1e-3), SPH_ERR_ARG);
    CHECK_EQ_INT(sph_springs_add(&net, 4, 2, 1e-3), SPH_OK);
    CHECK(net.bond[0].i == 2 && net.bond[0].j == 4);
    CHECK_EQ_INT(sph_springs_rows(&net, 4), SPH_ERR_ARG); /* index 4 >= n */
    sph_springs_free(&net);
}

/* Bonding on a periodic jittered block against the brute-force pair set;
 * the force against the O(N^2) sum, the energy's gradient, Newton's third
 * law with and without anchors, the add mode, threads, statuses. */
static void test_force(void)
{
    enum { NX = 6, NY = 5, NZ = 4, N = NX * NY * NZ };
    const double dx = 2.5e-4, rho = 1060, L[3] = {NX * dx, 0, 0};
    const double hi[3] = {NX * dx, NY * dx, NZ * dx};
    const int per[3] = {1, 0, 0};
    static vec3 x[N], f[N], g[N], foot[N], xp[N];
    static double m[N];
    static unsigned char solid[N];
    uint64_t s = 12345;
    sph_springs_desc d;
    sph_springs net;
    sph_cells c;
    int i, j, k, expect = 0, ok = 1, na = 0, ai[N];
    int64_t nb, nanch;
    double *R, diff, scale, sum[3] = {0, 0, 0}, asum[3] = {0, 0, 0}, tot = 0, ar[N];
    vec3 ax[N];
    double e0, ep, em, dir = 0, eps = 1e-5 * dx;

    lattice(NX, NY, NZ, dx, 0.15, &s, x);
    for (i = 0; i < N; i++) {
        m[i] = rho * dx * dx * dx * (0.8 + 0.4 * rnd(&s));
        solid[i] = rnd(&s) < 0.8;
    }
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = 31.7; d.dom.period[0] = L[0];
    CHECK_EQ_INT(sph_springs_init(&net, &d), SPH_OK);
    CHECK_EQ_INT(lists(&c, N, x, net.d.radius, hi, per), SPH_OK);
    nb = sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb);
    /* brute force: solid pairs closer than 2h, nearest image across x */
    R = dense(&net, N);
    for (i = 0; i < N; i++)
        for (j = i + 1; j < N; j++) {
            double e[3], l = img(x[i], x[j], L, e);
            int want = solid[i] && solid[j] && l < net.d.radius;
            double r0 = R[(size_t)i * N + j];
            expect += want;
            if (want != (r0 >= 0) || (want && fabs(r0 - l) > 1e-15 * dx)) ok = 0;
        }
    CHECK_EQ_INT(nb, expect);
    CHECK_EQ_INT(net.nbond, expect);
    CHECK(ok);
    printf("bonding: %d bonds among %d particles (periodic in x)\n", expect, N);
    CHECK(expect > 10 * N); /* tens of bonds per solid particle */
    {   /* and some of them across the periodic boundary */
        int64_t b, across = 0;
        for (b = 0; b < net.nbond; b++)
            across += fabs(x[net.bond[b].i][0] - x[net.bond[b].j][0]) > 0.5 * L[0];
        CHECK(across > N);
    }
    /* rest = distance at bonding: no force, no energy */
    CHECK_EQ_INT(sph_springs_force(&net, N, CX(x), m, 0, f), SPH_OK);
    CHECK(max_abs_diff(N, f, f, &scale) == 0 && scale == 0);
    CHECK(sph_springs_energy(&net, CX(x)) == 0.0);
    /* a second pass finds nothing new */
    CHECK_EQ_INT(sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb), 0);

    /* move: 5% dx random displacement, wrapped into the period */
    memcpy(xp, x, sizeof xp); /* positions at bonding */
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) {
            x[i][k] += 0.05 * dx * (2 * rnd(&s) - 1);
            if (k == 0) x[i][0] -= L[0] * floor(x[i][0] / L[0]);
        }
    /* Newton's third law without anchors: sum m_i f_i = 0 */
    CHECK_EQ_INT(sph_springs_force(&net, N, CX(x), m, 0, f), SPH_OK);
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) { sum[k] += m[i] * f[i][k]; tot += fabs(m[i] * f[i][k]); }
    for (k = 0; k < 3; k++) CHECK_NEAR(sum[k], 0.0, 1e-13 * tot);
    sum[0] = sum[1] = sum[2] = tot = 0;
    /* anchors, made at the bonding positions: wall y = 0.05 dx, foot
     * (x, 0.05 dx, z); anchored if closer than dx / 2, i.e. solid with
     * y < 0.55 dx (part of the bottom layer) */
    for (i = 0; i < N; i++) {
        foot[i][0] = xp[i][0]; foot[i][1] = 0.05 * dx; foot[i][2] = xp[i][2];
        if (solid[i] && xp[i][1] - 0.05 * dx < 0.5 * dx) {
            ai[na] = i; memcpy(ax[na], foot[i], sizeof(vec3));
            ar[na++] = xp[i][1] - 0.05 * dx;
        }
    }
    nanch = sph_springs_anchor_new(&net, N, CX(xp), solid, CX(foot));
    CHECK_EQ_INT(nanch, na);
    CHECK(na > 3);
    CHECK_EQ_INT(sph_springs_anchor_new(&net, N, CX(xp), solid, CX(foot)), 0);

    CHECK_EQ_INT(sph_springs_force(&net, N, CX(x), m, 0, f), SPH_OK);
    brute_force(N, x, m, R, net.k, L, na, ai, ax, ar, g);
    diff = max_abs_diff(N, f, g, &scale);
    printf("force vs O(N^2): max |diff| %.3g of max |f| %.3g [N/kg]\n", diff, scale);
    CHECK(scale > 0);
    CHECK(diff <= 1e-12 * scale);
    /* Newton's third law: sum m_i f_i = the anchors' pull (brute force) */
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) { sum[k] += m[i] * f[i][k]; tot += fabs(m[i] * f[i][k]); }
    for (j = 0; j < na; j++) {
        double e[3], l = img(x[ai[j]], ax[j], L, e);
        for (k = 0; k < 3; k++) asum[k] += net.k * (ar[j] - l) * e[k] / l;
    }
    for (k = 0; k < 3; k++) CHECK_NEAR(sum[k], asum[k], 1e-13 * tot);
    /* the force is -grad E / m: central difference along a random v */
    e0 = sph_springs_energy(&net, CX(x));
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) {
            double v = 2 * rnd(&s) - 1;
            xp[i][k] = v; /* direction */
            dir += m[i] * f[i][k] * v;
        }
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) g[i][k] = x[i][k] + eps * xp[i][k];
    ep = sph_springs_energy(&net, CX(g));
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) g[i][k] = x[i][k] - eps * xp[i][k];
    em = sph_springs_energy(&net, CX(g));
    printf("energy %.4g J, -dE/dv %.6g, sum m f.v %.6g\n", e0, -(ep - em) / (2 * eps), dir);
    CHECK(e0 > 0);
    CHECK_NEAR(-(ep - em) / (2 * eps), dir, 1e-6 * fabs(dir));
    /* add mode */
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) g[i][k] = 1.0;
    CHECK_EQ_INT(sph_springs_force(&net, N, CX(x), m, 1, g), SPH_OK);
    ok = 1;
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++)
            if (fabs(g[i][k] - 1.0 - f[i][k]) > 1e-15 * (1 + fabs(f[i][k]))) ok = 0;
    CHECK(ok);
    /* statuses */
    x[net.bond[0].i][1] = NAN;
    CHECK_EQ_INT(sph_springs_force(&net, N, CX(x), m, 0, f), SPH_ERR_NAN);
    CHECK(net.err.index >= 0);
    CHECK_EQ_INT(sph_springs_break(&net, N, CX(x)), SPH_ERR_NAN);
    CHECK_EQ_INT(sph_springs_force(&net, N - 1, CX(x), m, 0, f), SPH_ERR_ARG);
    free(R);
    sph_cells_free(&c);
    sph_springs_free(&net);
}

/* Thread-count independence on a block large enough for the parallel
 * loops (SPH_SPRINGS_PAR_MIN): the bonds created, the force and the
 * stability limit are the same, bit for bit, on 1 and 3 threads. */
static void test_threads(void)
{
#ifdef _OPENMP
    enum { NS = 16, N = NS * NS * NS };
    const double dx = 1e-3, hi[3] = {NS * dx, NS * dx, NS * dx};
    static vec3 x[N], f1[N], f3[N];
    static double m[N];
    static unsigned char solid[N];
    uint64_t s = 2024;
    sph_springs_desc d;
    sph_springs n1, n3;
    sph_cells c;
    int i, k, t0 = omp_get_max_threads();
    double dt1, dt3;
    CHECK(N >= SPH_SPRINGS_PAR_MIN);
    lattice(NS, NS, NS, dx, 0.2, &s, x);
    for (i = 0; i < N; i++) { m[i] = 1060 * dx * dx * dx; solid[i] = rnd(&s) < 0.7; }
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = 31.7;
    sph_springs_init(&n1, &d);
    sph_springs_init(&n3, &d);
    CHECK_EQ_INT(lists(&c, N, x, n1.d.radius, hi, NULL), SPH_OK);
    omp_set_num_threads(1);
    sph_springs_bond_new_solids(&n1, N, CX(x), solid, c.nb_start, c.nb);
    omp_set_num_threads(3);
    sph_springs_bond_new_solids(&n3, N, CX(x), solid, c.nb_start, c.nb);
    CHECK(n1.nbond == n3.nbond && n1.nbond > 10 * N);
    CHECK(memcmp(n1.bond, n3.bond, (size_t)n1.nbond * sizeof *n1.bond) == 0);
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) x[i][k] += 0.05 * dx * (2 * rnd(&s) - 1);
    omp_set_num_threads(1);
    sph_springs_force(&n1, N, CX(x), m, 0, f1);
    sph_springs_dt_limit(&n1, N, CX(x), m, &dt1);
    omp_set_num_threads(3);
    sph_springs_force(&n1, N, CX(x), m, 0, f3);
    sph_springs_dt_limit(&n1, N, CX(x), m, &dt3);
    omp_set_num_threads(t0);
    CHECK(memcmp(f1, f3, sizeof f1) == 0);
    CHECK(dt1 == dt3);
    sph_cells_free(&c);
    sph_springs_free(&n1);
    sph_springs_free(&n3);
#endif
}

/* Switching, growth (new solids bond within 2h and none beyond, old solids
 * gain new neighbours, old bonds untouched), the fixed rest length's
 * injected energy, and the network through a permutation with removals and
 * insertions against the brute-force force of the mapped bonds. */
static void test_switch_remap(void)
{
    enum { NS = 7, N = NS * NS * NS, NINS = 5 };
    const double dx = 1e-3, hi[3] = {NS * dx, NS * dx, NS * dx}, ctr = 3.5e-3, cz = 1e-3;
    static vec3 x[N], x2[N + NINS], f[N + NINS], g[N + NINS], foot[N];
    static double m[N + NINS], cbp[N];
    static unsigned char solid[N], was[N], solid2[N + NINS];
    static int new_of_old[N], perm[N];
    uint64_t s = 777;
    sph_springs_desc d;
    sph_springs net, fixed;
    sph_cells c;
    int i, j, k, sw, expect_sw, ok, beyond_ok, n2, nk;
    int64_t b, nb, nold, want_bonds;
    double *R, *R2, diff, scale;
    int na, ai2[N];
    vec3 ax2[N];
    double ar2[N];

    lattice(NS, NS, NS, dx, 0.2, &s, x);
    for (i = 0; i < N; i++) {
        double r2 = 0;
        for (k = 0; k < 3; k++) {
            double c0 = k < 2 ? ctr : cz;
            r2 += (x[i][k] - c0) * (x[i][k] - c0);
        }
        cbp[i] = 1e15 * exp(-r2 / (2.0e-3 * 2.0e-3)); /* [PLT/m^3] */
        m[i] = 1060 * dx * dx * dx;
    }
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = 31.7;
    sph_springs_init(&net, &d);
    /* lists wider than the bonding radius: "none beyond" is the header's */
    CHECK_EQ_INT(lists(&c, N, x, 1.25 * net.d.radius, hi, NULL), SPH_OK);

    /* step 1: C_bp* = 5e14 */
    expect_sw = 0;
    for (i = 0; i < N; i++) expect_sw += cbp[i] > 5e14;
    sw = sph_springs_switch(N, cbp, 5e14, solid);
    CHECK_EQ_INT(sw, expect_sw);
    CHECK(sw > 10 && sw < N / 2);
    CHECK_EQ_INT(sph_springs_switch(N, cbp, 5e14, solid), 0); /* already solid */
    nb = sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb);
    CHECK(nb > 0);
    CHECK(sph_springs_energy(&net, CX(x)) == 0.0);
    /* the thesis's rest length on the same bonds: energy injected at the switch */
    d.rest = SPH_SPRINGS_REST_FIXED;
    sph_springs_init(&fixed, &d);
    CHECK_EQ_INT(sph_springs_bond_new_solids(&fixed, N, CX(x), solid, c.nb_start, c.nb), nb);
    printf("switch: %d solids, %ld bonds; energy at bonding: stress-free 0 J, "
           "l0 = dx sqrt 2 %.3g J (%.3g k dx^2 per bond)\n", sw, (long)nb,
           sph_springs_energy(&fixed, CX(x)),
           sph_springs_energy(&fixed, CX(x)) / (fixed.k * dx * dx * (double)nb));
    CHECK(sph_springs_energy(&fixed, CX(x)) > 0.01 * fixed.k * dx * dx * (double)nb);
    sph_springs_free(&fixed);

    /* particles move a little; C_bp* lowered: more switch */
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) x[i][k] += 0.08 * dx * (2 * rnd(&s) - 1);
    sph_cells_free(&c);
    CHECK_EQ_INT(lists(&c, N, x, 1.25 * net.d.radius, hi, NULL), SPH_OK);
    memcpy(was, solid, sizeof was);
    nold = net.nbond;
    R = dense(&net, N); /* old bonds */
    expect_sw = 0;
    for (i = 0; i < N; i++) expect_sw += !solid[i] && cbp[i] > 1e14;
    sw = sph_springs_switch(N, cbp, 1e14, solid);
    CHECK_EQ_INT(sw, expect_sw);
    CHECK(sw > 10);
    nb = sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb);
    /* the set now: the old bonds with their rest lengths + every solid
     * pair within 2h at its present distance; bonds in (i, j) order */
    R2 = dense(&net, N);
    ok = 1;
    for (b = 1; b < net.nbond; b++)
        if (net.bond[b - 1].i > net.bond[b].i ||
            (net.bond[b - 1].i == net.bond[b].i && net.bond[b - 1].j >= net.bond[b].j))
            ok = 0;
    CHECK(ok);
    ok = 1; beyond_ok = 1; want_bonds = 0;
    for (i = 0; i < N; i++)
        for (j = i + 1; j < N; j++) {
            double e[3], l = img(x[i], x[j], NULL, e);
            int old = R[(size_t)i * N + j] >= 0;
            int want = old || (solid[i] && solid[j] && l < net.d.radius);
            int has = R2[(size_t)i * N + j] >= 0;
            want_bonds += want;
            if (want != has) ok = 0;
            if (has && !old && fabs(R2[(size_t)i * N + j] - l) > 1e-15 * dx) ok = 0;
            if (old && R2[(size_t)i * N + j] != R[(size_t)i * N + j]) ok = 0;
            /* a newly solid particle: bonded to solids within 2h, none beyond */
            if ((!was[i] || !was[j]) && has && !(l < net.d.radius)) beyond_ok = 0;
        }
    CHECK(ok);
    CHECK(beyond_ok);
    CHECK_EQ_INT(net.nbond, want_bonds);
    CHECK_EQ_INT(nb, want_bonds - nold);
    {   /* some of the new bonds join two old solids that came closer */
        int old_old = 0;
        for (i = 0; i < N; i++)
            for (j = i + 1; j < N; j++)
                old_old += was[i] && was[j] && R[(size_t)i * N + j] < 0 &&
                           R2[(size_t)i * N + j] >= 0;
        printf("growth: %d switched, %ld new bonds (%d between old solids)\n", sw,
               (long)nb, old_old);
    }

    /* anchors on the wall z = 0 (foot (x, y, 0)) */
    for (i = 0; i < N; i++) { foot[i][0] = x[i][0]; foot[i][1] = x[i][1]; foot[i][2] = 0; }
    na = (int)sph_springs_anchor_new(&net, N, CX(x), solid, CX(foot));
    k = 0;
    for (i = 0; i < N; i++) k += solid[i] && x[i][2] < 0.5 * dx;
    CHECK_EQ_INT(na, k);
    CHECK(na > 3);

    /* remap: random permutation, 10% removed, NINS inserted at the end */
    for (i = 0; i < N; i++) perm[i] = i;
    for (i = N - 1; i > 0; i--) {
        j = (int)(rnd(&s) * (i + 1));
        k = perm[i]; perm[i] = perm[j]; perm[j] = k;
    }
    nk = 0;
    for (i = 0; i < N; i++) new_of_old[i] = -2;
    for (i = 0; i < N; i++) {
        int o = perm[i];
        new_of_old[o] = rnd(&s) < 0.1 ? -1 : nk++;
    }
    n2 = nk + NINS;
    for (i = 0; i < N; i++) {
        int t = new_of_old[i];
        if (t < 0) continue;
        memcpy(x2[t], x[i], sizeof(vec3));
        m[t] = 1060 * dx * dx * dx * (0.9 + 0.2 * (double)(i % 7) / 6.0);
        solid2[t] = solid[i];
    }
    for (i = nk; i < n2; i++) {
        for (k = 0; k < 3; k++) x2[i][k] = ctr + 0.3 * dx * (i - nk);
        m[i] = 1060 * dx * dx * dx;
        solid2[i] = 0;
    }
    /* expected after the remap, from the old numbering by hand */
    {
        double *Rm = malloc((size_t)n2 * n2 * sizeof *Rm);
        int64_t t, kept = 0;
        for (t = 0; t < (int64_t)n2 * n2; t++) Rm[t] = -1;
        for (i = 0; i < N; i++)
            for (j = 0; j < N; j++) {
                double r0 = R2[(size_t)i * N + j];
                if (r0 < 0 || new_of_old[i] < 0 || new_of_old[j] < 0) continue;
                Rm[(size_t)new_of_old[i] * n2 + new_of_old[j]] = r0;
                kept += i < j;
            }
        k = 0;
        for (j = 0; j < net.nanchor; j++) {
            int t2 = new_of_old[net.anchor[j].i];
            if (t2 < 0) continue;
            ai2[k] = t2; memcpy(ax2[k], net.anchor[j].x, sizeof(vec3));
            ar2[k++] = net.anchor[j].rest;
        }
        CHECK_EQ_INT(sph_springs_remap(&net, N, new_of_old), SPH_OK);
        CHECK_EQ_INT(net.nbond, kept);
        CHECK_EQ_INT(net.nanchor, k);
        CHECK(kept < want_bonds && kept > want_bonds / 2);
        /* move everything so that the bonds carry force */
        for (i = 0; i < n2; i++)
            for (j = 0; j < 3; j++) x2[i][j] += 0.05 * dx * (2 * rnd(&s) - 1);
        CHECK_EQ_INT(sph_springs_force(&net, n2, CX(x2), m, 0, f), SPH_OK);
        brute_force(n2, x2, m, Rm, net.k, NULL, k, ai2, ax2, ar2, g);
        diff = max_abs_diff(n2, f, g, &scale);
        printf("remap: %d kept of %d, %d inserted, %ld bonds, %ld anchors; force vs "
               "brute force %.3g of %.3g [N/kg]\n", nk, N, NINS, (long)net.nbond,
               (long)net.nanchor, diff, scale);
        CHECK(scale > 0);
        CHECK(diff <= 1e-12 * scale);
        for (i = nk; i < n2; i++) CHECK(f[i][0] == 0 && f[i][1] == 0 && f[i][2] == 0);
        /* bonding again at the remapped positions minus the move: nothing new
         * among the kept solids unless the move brought pairs within 2h;
         * compare with the brute force once more */
        sph_cells_free(&c);
        {
            const double hi2[3] = {NS * dx * 1.2, NS * dx * 1.2, NS * dx * 1.2};
            CHECK_EQ_INT(lists(&c, n2, x2, 1.25 * net.d.radius, hi2, NULL), SPH_OK);
        }
        t = 0;
        for (i = 0; i < n2; i++)
            for (j = i + 1; j < n2; j++) {
                double e[3], l = img(x2[i], x2[j], NULL, e);
                t += Rm[(size_t)i * n2 + j] < 0 && solid2[i] && solid2[j] && l < net.d.radius;
            }
        CHECK_EQ_INT(sph_springs_bond_new_solids(&net, n2, CX(x2), solid2, c.nb_start, c.nb),
                     t);
        free(Rm);
    }
    CHECK_EQ_INT(sph_springs_switch(1, (const double[]){NAN}, 1.0, solid), SPH_ERR_NAN);
    free(R); free(R2);
    sph_cells_free(&c);
    sph_springs_free(&net);
}

/* A bar stretched non-uniformly, rotated and pulled off its anchors: the
 * bonds and anchors removed are exactly those longer than l_max. */
static void test_break(void)
{
    enum { NX = 16, N = NX * 3 * 3 };
    const double dx = 1e-3, hi[3] = {NX * dx, 3 * dx, 3 * dx}, Lb = NX * dx;
    static vec3 x[N], foot[N];
    static unsigned char solid[N];
    uint64_t s = 99;
    sph_springs_desc d;
    sph_springs net;
    sph_cells c;
    int i, k, ok;
    int64_t b, brk, want = 0, total, anch, want_a = 0;
    double th = 0.15, lmax, *R;

    lattice(NX, 3, 3, dx, 0.0, &s, x);
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = 31.7;
    sph_springs_init(&net, &d);
    lmax = net.d.l_max;
    for (i = 0; i < N; i++) {
        solid[i] = 1;
        foot[i][0] = 0.2 * dx; foot[i][1] = x[i][1]; foot[i][2] = x[i][2]; /* 0.3 dx */
        if (x[i][0] > dx) foot[i][0] = NAN; /* only the end face sees the wall */
    }
    CHECK_EQ_INT(lists(&c, N, x, net.d.radius, hi, NULL), SPH_OK);
    total = sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb);
    anch = sph_springs_anchor_new(&net, N, CX(x), solid, CX(foot));
    CHECK_EQ_INT(anch, 9);
    R = dense(&net, N);
    /* stretch u_x = 0.2 x^2 / L (strain up to 0.4), then rotate by th about
     * the end face's centre line and pull 2.45 dx along x */
    for (i = 0; i < N; i++) {
        double px = x[i][0] + 0.2 * x[i][0] * x[i][0] / Lb, py = x[i][1] - 1.5 * dx;
        x[i][0] = cos(th) * px - sin(th) * py + 2.45 * dx;
        x[i][1] = sin(th) * px + cos(th) * py + 1.5 * dx;
    }
    for (b = 0; b < net.nbond; b++) {
        double e[3];
        want += img(x[net.bond[b].i], x[net.bond[b].j], NULL, e) > lmax;
    }
    for (b = 0; b < net.nanchor; b++) {
        double e[3];
        want_a += img(x[net.anchor[b].i], net.anchor[b].x, NULL, e) > lmax;
    }
    brk = sph_springs_break(&net, N, CX(x));
    printf("break: %ld of %ld bonds and %ld of %ld anchors past l_max = %.3g dx\n",
           (long)want, (long)total, (long)want_a, (long)anch, lmax / dx);
    CHECK_EQ_INT(brk, want + want_a);
    CHECK(want > 0 && want < total / 2);
    CHECK(want_a > 0 && want_a < anch);
    CHECK_EQ_INT(net.nbond, total - want);
    CHECK_EQ_INT(net.nanchor, anch - want_a);
    /* the survivors are exactly the old bonds no longer than l_max */
    ok = 1;
    {
        double *R2 = dense(&net, N);
        for (i = 0; i < N; i++)
            for (k = i + 1; k < N; k++) {
                double e[3], l = img(x[i], x[k], NULL, e);
                int want_b = R[(size_t)i * N + k] >= 0 && !(l > lmax);
                if (want_b != (R2[(size_t)i * N + k] >= 0)) ok = 0;
            }
        free(R2);
    }
    CHECK(ok);
    CHECK_EQ_INT(sph_springs_break(&net, N, CX(x)), 0);
    free(R);
    sph_cells_free(&c);
    sph_springs_free(&net);
}

/* ---- stiffness, Lanczos ---------------------------------------------- */

/* y = K v from the analytic Hessian of the bond energy: per bond the block
 * H = k n n^T + t (I - n n^T), t = k (1 - l0 / l), acting on v_i - v_p. */
static void hess_apply(const sph_springs *net, int n, vec3 *x, vec3 *v,
                       vec3 *y)
{
    int64_t b;
    int a, c;
    memset(y, 0, (size_t)n * sizeof *y);
    for (b = 0; b < net->nbond + net->nanchor; b++) {
        int anc = b >= net->nbond;
        int u = anc ? net->anchor[b - net->nbond].i : net->bond[b].i;
        int p = anc ? -1 : net->bond[b].j;
        const double *xp = anc ? net->anchor[b - net->nbond].x : x[p];
        double r0 = anc ? net->anchor[b - net->nbond].rest : net->bond[b].rest;
        double e[3], nn[3], dv[3], l = img(x[u], xp, net->d.dom.period, e), t, h[3];
        t = net->k * (1.0 - r0 / l);
        for (a = 0; a < 3; a++) {
            nn[a] = e[a] / l;
            dv[a] = v[u][a] - (anc ? 0.0 : v[p][a]);
        }
        for (a = 0; a < 3; a++) {
            h[a] = 0;
            for (c = 0; c < 3; c++)
                h[a] += ((net->k - t) * nn[a] * nn[c] + (a == c ? t : 0.0)) * dv[c];
        }
        for (a = 0; a < 3; a++) {
            y[u][a] += h[a];
            if (!anc) y[p][a] -= h[a];
        }
    }
}

/* Largest eigenvalue of M^-1/2 K M^-1/2 [1/s^2] by Lanczos with full
 * reorthogonalisation (up to 3n steps: exact for small clusters) and
 * bisection on the tridiagonal matrix. */
static double lambda_max(const sph_springs *net, int n, vec3 *x, const double *m)
{
    int dof = 3 * n, steps = dof < 240 ? dof : 240, j, q, i;
    double *Q = malloc((size_t)(steps + 1) * dof * sizeof *Q);
    double *al = malloc((size_t)steps * sizeof *al);
    double *be = malloc((size_t)(steps + 1) * sizeof *be);
    vec3 *v = malloc((size_t)n * sizeof *v), *y = malloc((size_t)n * sizeof *y);
    uint64_t s = 4242;
    double nr = 0, lo, hi, gers = 0;
    for (i = 0; i < dof; i++) { Q[i] = rnd(&s) - 0.5; nr += Q[i] * Q[i]; }
    for (i = 0; i < dof; i++) Q[i] /= sqrt(nr);
    be[0] = 0;
    for (j = 0; j < steps; j++) {
        double *qj = Q + (size_t)j * dof, *w = Q + (size_t)(j + 1) * dof, a = 0, bb = 0;
        for (i = 0; i < n; i++)
            for (q = 0; q < 3; q++) v[i][q] = qj[3 * i + q] / sqrt(m[i]);
        hess_apply(net, n, x, v, y);
        for (i = 0; i < n; i++)
            for (q = 0; q < 3; q++) w[3 * i + q] = y[i][q] / sqrt(m[i]);
        for (i = 0; i < dof; i++) a += w[i] * qj[i];
        al[j] = a;
        for (q = 0; q < 2; q++) { /* twice is enough (Kahan) */
            int r;
            for (r = 0; r <= j; r++) {
                double *qr = Q + (size_t)r * dof, dot = 0;
                for (i = 0; i < dof; i++) dot += w[i] * qr[i];
                for (i = 0; i < dof; i++) w[i] -= dot * qr[i];
            }
        }
        for (i = 0; i < dof; i++) bb += w[i] * w[i];
        be[j + 1] = sqrt(bb);
        if (be[j + 1] < 1e-12 * fabs(al[j]) || j + 1 == steps) { steps = j + 1; break; }
        for (i = 0; i < dof; i++) w[i] /= be[j + 1];
    }
    for (j = 0; j < steps; j++) {
        double g = fabs(al[j]) + be[j] + (j + 1 < steps ? be[j + 1] : 0);
        if (g > gers) gers = g;
    }
    lo = -gers; hi = gers;
    for (q = 0; q < 200; q++) { /* Sturm count: eigenvalues above mid */
        double mid = 0.5 * (lo + hi), dd = 1;
        int above = 0;
        for (j = 0; j < steps; j++) {
            dd = al[j] - mid - (j ? be[j] * be[j] / dd : 0.0);
            if (dd == 0) dd = -1e-300;
            if (dd > 0) above++;
        }
        if (above > 0) lo = mid; else hi = mid;
    }
    free(Q); free(al); free(be); free(v); free(y);
    return 0.5 * (lo + hi);
}

/* Velocity Verlet from x0 (v = 0) for `steps` steps at dt; returns the
 * largest |E - E0| / E0 (kinetic + elastic), stops early beyond 1e6 E0 or
 * non-finite (returns HUGE_VAL). drift: |mean E over the last tenth - mean
 * over the first tenth| / E0. */
static double verlet(sph_springs *net, int n, vec3 *x0, const double *m, double dt,
                     long steps, double *drift)
{
    vec3 *x = malloc((size_t)n * sizeof *x), *v = calloc((size_t)n, sizeof *v);
    vec3 *a = malloc((size_t)n * sizeof *a);
    double e0 = sph_springs_energy(net, CX(x0)), worst = 0, first = 0, last = 0;
    long t, tenth = steps / 10;
    int i, k;
    memcpy(x, x0, (size_t)n * sizeof *x);
    sph_springs_force(net, n, CX(x), m, 0, a);
    for (t = 1; t <= steps; t++) {
        double e = 0;
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++) {
                v[i][k] += 0.5 * dt * a[i][k];
                x[i][k] += dt * v[i][k];
            }
        sph_springs_force(net, n, CX(x), m, 0, a);
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++) {
                v[i][k] += 0.5 * dt * a[i][k];
                e += 0.5 * m[i] * v[i][k] * v[i][k];
            }
        e += sph_springs_energy(net, CX(x));
        if (!isfinite(e) || e > 1e6 * e0) { worst = HUGE_VAL; break; }
        if (fabs(e - e0) > worst) worst = fabs(e - e0);
        if (t <= tenth) first += e;
        if (t > steps - tenth) last += e;
    }
    if (drift) *drift = worst == HUGE_VAL ? HUGE_VAL : fabs(last - first) / (tenth * e0);
    free(x); free(v); free(a);
    return worst == HUGE_VAL ? worst : worst / e0;
}

/* The stability bound against the exact critical dt of a bonded cluster;
 * energy conservation inside the limit (second order in dt, no drift), the
 * run beyond it diverging, and the critical dt measured by bisection. */
static void test_stability(void)
{
    enum { NS = 4, N = NS * NS * NS };
    const double dx = 2.5e-4, rho = 1060, hi[3] = {NS * dx, NS * dx, NS * dx};
    static vec3 x[N], x0[N], foot[N], v[N], y[N], fa[N], fb[N];
    static double m[N];
    static unsigned char solid[N];
    uint64_t s = 31337;
    sph_springs_desc d;
    sph_springs net;
    sph_cells c;
    int i, k;
    double lam, dt_b, dt_c, e1, e2, dr1, dr2, q, th, lo, hi_dt, hd = 0, hs = 0;
    double eps = 1e-7 * dx;
    long steps = 4000;

    lattice(NS, NS, NS, dx, 0.1, &s, x);
    for (i = 0; i < N; i++) {
        m[i] = rho * dx * dx * dx * (0.8 + 0.4 * rnd(&s));
        solid[i] = 1;
        /* wall z = 0.1 dx: the bottom layer (z in 0.4 .. 0.6 dx) within dx / 2 */
        foot[i][0] = x[i][0]; foot[i][1] = x[i][1]; foot[i][2] = 0.1 * dx;
    }
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = 200.0 / 6.31;
    sph_springs_init(&net, &d);
    CHECK_EQ_INT(lists(&c, N, x, net.d.radius, hi, NULL), SPH_OK);
    sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb);
    CHECK_EQ_INT(sph_springs_anchor_new(&net, N, CX(x), solid, CX(foot)), NS * NS);

    /* the test's Hessian is the header force's derivative: K v = -d(m f)/dv */
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) v[i][k] = rnd(&s) - 0.5;
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) x0[i][k] = x[i][k] + 0.03 * dx * (rnd(&s) - 0.5);
    hess_apply(&net, N, x0, v, y);
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) foot[i][k] = x0[i][k] + eps * v[i][k];
    sph_springs_force(&net, N, CX(foot), m, 0, fa);
    for (i = 0; i < N; i++) for (k = 0; k < 3; k++) foot[i][k] = x0[i][k] - eps * v[i][k];
    sph_springs_force(&net, N, CX(foot), m, 0, fb);
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) {
            double fd = -m[i] * (fa[i][k] - fb[i][k]) / (2 * eps);
            if (fabs(fd - y[i][k]) > hd) hd = fabs(fd - y[i][k]);
            if (fabs(y[i][k]) > hs) hs = fabs(y[i][k]);
        }
    CHECK(hd < 1e-6 * hs);

    /* at rest (stress-free bonds, anchors at their rest) */
    lam = lambda_max(&net, N, x, m);
    CHECK_EQ_INT(sph_springs_dt_limit(&net, N, CX(x), m, &dt_b), SPH_OK);
    dt_c = 2.0 / sqrt(lam);
    printf("stability: bound dt %.4g s, exact critical dt 2/omega_max %.4g s (ratio %.3f); "
           "sqrt(m/k) %.4g s, bound / sqrt(m/k) %.3f\n", dt_b, dt_c, dt_b / dt_c,
           sqrt(rho * dx * dx * dx / net.k), dt_b / sqrt(rho * dx * dx * dx / net.k));
    CHECK(dt_b <= dt_c);
    CHECK(dt_b >= 0.3 * dt_c); /* Gershgorin is not uselessly loose here */

    /* energy: small random displacement (1.5% dx), velocity Verlet at the
     * bound and at half of it over the same time. For the linearised
     * network velocity Verlet keeps 1/2 v^2 + 1/2 w^2 (1 - (w dt)^2 / 4) x^2
     * per mode exactly, so E wanders by at most q = (th^2/4) / (1 - th^2/4),
     * th = omega_max dt, and halving dt quarters the excursion. */
    th = dt_b * sqrt(lam);
    q = 0.25 * th * th / (1 - 0.25 * th * th);
    e1 = verlet(&net, N, x0, m, dt_b, steps, &dr1);
    e2 = verlet(&net, N, x0, m, 0.5 * dt_b, 2 * steps, &dr2);
    printf("energy: %ld steps (%.0f periods of the fastest mode) at the bound: max |dE|/E "
           "%.3g (a priori %.3g), drift %.2g; at half the bound %.3g, drift %.2g; "
           "ratio %.2f\n",
           steps, steps * th / (2 * 3.14159265358979), e1, q, dr1, e2, dr2, e1 / e2);
    CHECK(e1 <= q);
    CHECK(e1 / e2 > 3.0 && e1 / e2 < 5.0);
    CHECK(dr1 < 0.1 * e1 && dr2 < 0.1 * e2);
    /* beyond the limit: 1.5x the exact critical dt diverges */
    e2 = verlet(&net, N, x0, m, 1.5 * dt_c, 400, NULL);
    CHECK(e2 == HUGE_VAL);
    /* critical dt by bisection: diverged within 2000 steps or not */
    lo = 0.8 * dt_c; hi_dt = 1.2 * dt_c;
    CHECK(verlet(&net, N, x0, m, lo, 2000, NULL) < HUGE_VAL);
    for (k = 0; k < 7; k++) {
        double mid = 0.5 * (lo + hi_dt);
        if (verlet(&net, N, x0, m, mid, 2000, NULL) == HUGE_VAL) hi_dt = mid;
        else lo = mid;
    }
    printf("measured critical dt %.4g s = %.4f x 2/omega_max (bound %.3f x)\n",
           0.5 * (lo + hi_dt), 0.5 * (lo + hi_dt) / dt_c, dt_b / dt_c);
    CHECK_NEAR(0.5 * (lo + hi_dt) / dt_c, 1.0, 0.02);
    sph_cells_free(&c);
    sph_springs_free(&net);

    /* where Gershgorin is exact: a stress-free dimer of equal masses along
     * x has omega^2 = 2 k / m, one anchored particle omega^2 = k / m */
    {
        const double xd[2][3] = {{0, 0, 0}, {1.5 * dx, 0, 0}}, md[2] = {2e-8, 2e-8};
        const double fd[2][3] = {{0, 0, -0.3 * dx}, {NAN, NAN, NAN}};
        const unsigned char sd2[2] = {1, 1};
        double dtd;
        sph_springs_init(&net, &d);
        sph_springs_add(&net, 0, 1, 1.5 * dx);
        CHECK_EQ_INT(sph_springs_dt_limit(&net, 2, xd, md, &dtd), SPH_OK);
        CHECK_NEAR(dtd, 2.0 / sqrt(2.0 * net.k / md[0]), 1e-12 * dtd);
        sph_springs_free(&net);
        sph_springs_init(&net, &d);
        CHECK_EQ_INT(sph_springs_anchor_new(&net, 2, xd, sd2, fd), 1);
        CHECK_EQ_INT(sph_springs_dt_limit(&net, 2, xd, md, &dtd), SPH_OK);
        CHECK_NEAR(dtd, 2.0 / sqrt(net.k / md[0]), 1e-12 * dtd);
        sph_springs_free(&net);
    }

    /* pre-stressed: the thesis's l0 = dx sqrt 2 on the unrelaxed lattice
     * (compressed first shell: negative geometric stiffness) */
    d.rest = SPH_SPRINGS_REST_FIXED;
    sph_springs_init(&net, &d);
    lattice(NS, NS, NS, dx, 0.0, &s, x);
    CHECK_EQ_INT(lists(&c, N, x, net.d.radius, hi, NULL), SPH_OK);
    sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb);
    lam = lambda_max(&net, N, x, m);
    sph_springs_dt_limit(&net, N, CX(x), m, &dt_b);
    printf("pre-stressed lattice: bound dt %.4g s, exact %.4g s (ratio %.3f)\n", dt_b,
           2.0 / sqrt(lam), dt_b * sqrt(lam) / 2.0);
    CHECK(dt_b <= 2.0 / sqrt(lam));
    CHECK(dt_b >= 0.3 * 2.0 / sqrt(lam));
    sph_cells_free(&c);
    sph_springs_free(&net);
}

/* ---- calibration -------------------------------------------------------- */

/* Energy-per-site derivatives of the infinite lattice (spacing 1, k = 1)
 * stretched by lx along x and ly along y and z, bonds = the shells within
 * R, rest length l0 (<= 0: each bond's own length, stress-free). Out:
 * W_x, W_y, W_xx, W_xy, W_yy. Analytic, no header code. */
static void lattice_derivs(double R, double l0, double lx, double ly, double out[5])
{
    int i, j, k, c = (int)ceil(R);
    memset(out, 0, 5 * sizeof *out);
    for (i = -c; i <= c; i++)
        for (j = -c; j <= c; j++)
            for (k = -c; k <= c; k++) {
                double s2 = i * i + j * j + k * k, a = i * i, b = j * j + k * k, l, r0;
                double w1, w2, l_x, l_y, l_xx, l_xy, l_yy;
                if (s2 == 0 || !(sqrt(s2) < R)) continue;
                l = sqrt(lx * lx * a + ly * ly * b);
                r0 = l0 > 0 ? l0 : sqrt(s2);
                /* w = (1/4) (l - l0)^2 per site (half a bond, energy 1/2 (l - l0)^2) */
                w1 = 0.5 * (l - r0);
                w2 = 0.5;
                l_x = lx * a / l; l_y = ly * b / l;
                l_xx = a / l - lx * lx * a * a / (l * l * l);
                l_xy = -lx * ly * a * b / (l * l * l);
                l_yy = b / l - ly * ly * b * b / (l * l * l);
                out[0] += w1 * l_x; out[1] += w1 * l_y;
                out[2] += w2 * l_x * l_x + w1 * l_xx;
                out[3] += w2 * l_x * l_y + w1 * l_xy;
                out[4] += w2 * l_y * l_y + w1 * l_yy;
            }
}

/* Prediction for uniaxial tension with free lateral faces: the lateral
 * stretch with W_y = 0 at lx = 1 (Newton), the holding stress W_x and the
 * tangent modulus E / k_e = W_xx - W_xy^2 / W_yy (the lateral stretch
 * follows the axial one). */
static void lattice_predict(double R, double l0, double *ly, double *p0, double *E)
{
    double w[5];
    int it;
    *ly = 1.0;
    for (it = 0; it < 60; it++) {
        lattice_derivs(R, l0, 1.0, *ly, w);
        *ly -= w[1] / w[4];
    }
    lattice_derivs(R, l0, 1.0, *ly, w);
    *p0 = w[0];
    *E = w[2] - w[3] * w[3] / w[4];
}

/* FIRE relaxation (Bitzek et al. 2006) with the header's force; the x
 * coordinate of the particles with fix set is held. Stops when every free
 * force component is below tol [N/kg]. Returns the iterations. */
static int fire(sph_springs *net, int n, vec3 *x, const double *m, const unsigned char *fix,
                double tol, int maxit)
{
    vec3 *v = calloc((size_t)n, sizeof *v), *a = malloc((size_t)n * sizeof *a);
    double dtl = 0, dt, alpha = 0.1;
    int it, i, k, npos = 0;
    sph_springs_dt_limit(net, n, CX(x), m, &dtl); /* stable step of the network */
    dt = 0.25 * dtl;
    for (it = 0; it < maxit; it++) {
        double P = 0, vn = 0, fn = 0, fmax = 0;
        sph_springs_force(net, n, CX(x), m, 0, a);
        for (i = 0; i < n; i++) if (fix[i]) a[i][0] = 0;
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++) {
                P += a[i][k] * v[i][k]; vn += v[i][k] * v[i][k]; fn += a[i][k] * a[i][k];
                if (fabs(a[i][k]) > fmax) fmax = fabs(a[i][k]);
            }
        if (fmax < tol) break;
        vn = sqrt(vn); fn = sqrt(fn);
        if (P > 0) {
            for (i = 0; i < n; i++)
                for (k = 0; k < 3; k++)
                    v[i][k] = (1 - alpha) * v[i][k] + alpha * vn * a[i][k] / fn;
            if (++npos > 5) { dt = fmin(1.1 * dt, dtl); alpha *= 0.99; }
        } else {
            npos = 0; dt *= 0.5; alpha = 0.1;
            memset(v, 0, (size_t)n * sizeof *v);
        }
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++) { v[i][k] += dt * a[i][k]; x[i][k] += dt * v[i][k]; }
    }
    free(v); free(a);
    return it;
}

/* Tension test on an N^3 cube (spacing dx, h = 1.3 dx, bonds within 2h):
 * the faces x = 0 and x = (N-1) dx held in x only (free to contract), the
 * lateral faces free. Reference state relaxed with the faces at their
 * lattice places, then the far face moved by eps (N-1) dx and relaxed
 * again. E = (change of the face force / (N dx)^2) / eps [Pa]. */
static double cube_E(int N, int rule, double *p0, double *width, int *iters)
{
    const double dx = 1e-3, ke = 31.7, eps = 1e-4, rho = 1060;
    int n = N * N * N, i, j, k, t = 0, it0, it1;
    vec3 *x = malloc((size_t)n * sizeof *x), *f = malloc((size_t)n * sizeof *f);
    double *m = malloc((size_t)n * sizeof *m), F0 = 0, F1 = 0, hi[3], ymin = 1, ymax = -1;
    unsigned char *fix = malloc((size_t)n), *solid = malloc((size_t)n);
    sph_springs_desc d;
    sph_springs net;
    sph_cells c;
    double tol;
    for (k = 0; k < N; k++)
        for (j = 0; j < N; j++)
            for (i = 0; i < N; i++, t++) {
                x[t][0] = i * dx; x[t][1] = j * dx; x[t][2] = k * dx;
                m[t] = rho * dx * dx * dx;
                fix[t] = i == 0 || i == N - 1;
                solid[t] = 1;
            }
    hi[0] = hi[1] = hi[2] = N * dx;
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = ke; d.rest = rule;
    sph_springs_init(&net, &d);
    lists(&c, n, x, net.d.radius, hi, NULL);
    sph_springs_bond_new_solids(&net, n, CX(x), solid, c.nb_start, c.nb);
    /* force residual 1e-9 k dx per particle, 1e-6 of a face particle's
     * share of the test force (E eps dx^2 ~ 3e-3 k dx) */
    tol = 1e-9 * net.k * dx / m[0];
    it0 = fire(&net, n, x, m, fix, tol, 100000);
    sph_springs_force(&net, n, CX(x), m, 0, f);
    for (t = 0; t < n; t++) if (fix[t] && x[t][0] > 0.5 * N * dx) F0 -= m[t] * f[t][0];
    for (t = 0; t < n; t++)
        if (fabs(x[t][0] - 0.5 * (N - 1) * dx) < 0.6 * dx) { /* the middle slice(s) */
            if (x[t][1] < ymin) ymin = x[t][1];
            if (x[t][1] > ymax) ymax = x[t][1];
        }
    for (t = 0; t < n; t++) x[t][0] *= 1 + eps; /* affine start, far face moved */
    it1 = fire(&net, n, x, m, fix, tol, 100000);
    sph_springs_force(&net, n, CX(x), m, 0, f);
    for (t = 0; t < n; t++) if (fix[t] && x[t][0] > 0.5 * N * dx) F1 -= m[t] * f[t][0];
    *p0 = F0 / (N * N * dx * dx) / ke;
    *width = (ymax - ymin) / ((N - 1) * dx);
    *iters = it0 + it1;
    sph_cells_free(&c);
    sph_springs_free(&net);
    free(x); free(f); free(m); free(fix); free(solid);
    return (F1 - F0) / (N * N * dx * dx) / eps / ke;
}

/* Bulk elastic constants [units of k_e] from the header's energy on a
 * periodic 6^3 lattice (stress-free bonds within 2h = 2.6 dx) under small
 * affine strains; the period follows the strain, so the bonds are copied
 * into a network with the strained period. Central differences in the
 * strain: W(e) + W(-e) = V C e^2 (uniaxial, C = C11) or 2 V (C11 + C12) e^2
 * (biaxial), error O(e^2). */
static void bulk_constants(double *c11, double *c12)
{
    enum { NS = 6, N = NS * NS * NS };
    const double dx = 1e-3, ke = 31.7, e = 1e-4, L = NS * dx, hi[3] = {L, L, L};
    const int per[3] = {1, 1, 1};
    static vec3 x[N], y[N];
    static unsigned char solid[N];
    double W[4], V = L * L * L;
    uint64_t s = 1;
    sph_springs_desc d;
    sph_springs net, st;
    sph_cells c;
    int q, i;
    int64_t b;
    lattice(NS, NS, NS, dx, 0.0, &s, x);
    memset(solid, 1, sizeof solid);
    memset(&d, 0, sizeof d);
    d.dx = dx; d.k_e = ke; d.dom.period[0] = d.dom.period[1] = d.dom.period[2] = L;
    sph_springs_init(&net, &d);
    lists(&c, N, x, net.d.radius, hi, per);
    CHECK_EQ_INT(sph_springs_bond_new_solids(&net, N, CX(x), solid, c.nb_start, c.nb), 40 * N);
    for (q = 0; q < 4; q++) { /* (e, 0), (-e, 0), (e, e), (-e, -e) */
        double ex = q % 2 ? -e : e, ey = q < 2 ? 0 : ex;
        d.dom.period[0] = L * (1 + ex); d.dom.period[1] = L * (1 + ey); d.dom.period[2] = L;
        sph_springs_init(&st, &d);
        for (b = 0; b < net.nbond; b++)
            sph_springs_add(&st, net.bond[b].i, net.bond[b].j, net.bond[b].rest);
        for (i = 0; i < N; i++) {
            y[i][0] = x[i][0] * (1 + ex); y[i][1] = x[i][1] * (1 + ey); y[i][2] = x[i][2];
        }
        W[q] = sph_springs_energy(&st, CX(y));
        sph_springs_free(&st);
    }
    *c11 = (W[0] + W[1]) / (V * e * e) / ke;
    *c12 = (W[2] + W[3]) / (2 * V * e * e) / ke - *c11;
    sph_cells_free(&c);
    sph_springs_free(&net);
}

/* Extrapolation of E(N) to N -> infinity with E = A + B / N + C / N^2 ...
 * through the last np points (np = 2 or 3). */
static double extrap(const int *Ns, const double *E, int np)
{
    double M[3][4];
    int r, c, q;
    for (r = 0; r < np; r++) {
        for (c = 0; c < np; c++) M[r][c] = pow(1.0 / Ns[r], c);
        M[r][np] = E[r];
    }
    for (c = 0; c < np; c++)
        for (r = c + 1; r < np; r++) {
            double t = M[r][c] / M[c][c];
            for (q = c; q <= np; q++) M[r][q] -= t * M[c][q];
        }
    for (r = np - 1; r >= 0; r--) {
        for (q = r + 1; q < np; q++) M[r][np] -= M[r][q] * M[q][np];
        M[r][np] /= M[r][r];
    }
    return M[0][np];
}

/* Calibration (thesis 4.3.3: E / k_e = 6.31 from a bonded cube in tension).
 *
 * Prediction, stress-free bonds: an affine strain is exact in the bulk of a
 * Bravais lattice, so the energy density 0.5 C e e follows from the bond
 * sum: C11 = (k_e / 2) sum_p s_x^4 / s^2, C12 = (k_e / 2) sum_p s_x^2
 * s_y^2 / s^2 (s = bond / dx over the 80 neighbours within 2.6 dx: 33.933
 * and 11.533 k_e), and with free lateral faces E = 1 / S11 = (C11 - C12)
 * (C11 + 2 C12) / (C11 + C12) = 28.08 k_e. The same number comes out of
 * lattice_predict() (the lattice energy differentiated directly).
 *
 * Prediction, l0 = dx sqrt 2: the bonds at dx are compressed (pushing) and
 * those at dx sqrt 3, 2 dx, dx sqrt 5, dx sqrt 6 stretched (pulling); the
 * pull wins, so the unstrained lattice is not a rest state. Held at its
 * length the block contracts laterally until the lateral stress vanishes,
 * to 0.58 of its width; the grips then pull with 11.6 k_e just to hold it,
 * and the tangent modulus about that state (W_xx - W_xy^2 / W_yy of the
 * lattice energy, the lateral stretch following) is 40.0 k_e: the
 * pre-stress stiffens the lattice (the compressed short bonds are softer
 * along the test axis once the block has narrowed, and the long ones now
 * lie closer to it). Neither rule gives 6.31 at h = 1.3 dx: the thesis
 * does not state h / dx; a cube bonded to 2 dx (h / dx just above 1,
 * 32 bonds; 7.31 k_e in the bulk) gives 6.2 - 6.6 at N = 8 - 12.
 *
 * The finite cube is softer than the bulk (its surface particles lack
 * bonds): E(N) = E_inf + B / N + C / N^2 + ..., so the cube sequence is
 * extrapolated, and the difference between the two- and three-point
 * extrapolations (one order lower) is the error estimate the prediction
 * must fall within. */
static void test_calibration(void)
{
    int Ns[5] = {6, 8, 10, 12, 16}, nN = 3, r, i, iters;
    const char *val = getenv("SPH_VALIDATE");
    if (val && *val && *val != '0') nN = 5;
    for (r = 0; r < 2; r++) {
        double E[5], p0[5], w[5], ly, pp, Ep, e3, e2, c11 = 0, c12 = 0;
        int a, b, cc;
        if (r == 0) { /* closed form */
            for (a = -3; a <= 3; a++)
                for (b = -3; b <= 3; b++)
                    for (cc = -3; cc <= 3; cc++) {
                        double s2 = a * a + b * b + cc * cc;
                        if (s2 == 0 || !(sqrt(s2) < 2.6)) continue;
                        c11 += 0.5 * pow(a, 4) / s2;
                        c12 += 0.5 * a * a * b * b / s2;
                    }
        }
        lattice_predict(2.6, r == 0 ? 0.0 : sqrt(2.0), &ly, &pp, &Ep);
        if (r == 0) {
            double b11, b12, Eb;
            CHECK_NEAR(c11, 33.9333333333, 1e-9);
            CHECK_NEAR(Ep, (c11 - c12) * (c11 + 2 * c12) / (c11 + c12), 1e-9 * Ep);
            bulk_constants(&b11, &b12);
            Eb = (b11 - b12) * (b11 + 2 * b12) / (b11 + b12);
            printf("bulk (periodic lattice, header energy): C11 %.6f C12 %.6f E %.6f k_e; "
                   "lattice sums %.6f %.6f %.6f\n", b11, b12, Eb, c11, c12, Ep);
            CHECK_NEAR(b11, c11, 1e-6 * c11);
            CHECK_NEAR(b12, c12, 1e-6 * c11);
            CHECK_NEAR(Eb, Ep, 1e-6 * Ep);
        }
        for (i = 0; i < nN; i++) {
            E[i] = cube_E(Ns[i], r ? SPH_SPRINGS_REST_FIXED : SPH_SPRINGS_REST_DISTANCE,
                          &p0[i], &w[i], &iters);
            printf("cube %2d^3, %s: E / k_e %.4f, holding stress %.3f k_e, middle width "
                   "%.4f (FIRE %d iterations)\n", Ns[i], r ? "l0 = dx sqrt 2" : "stress-free",
                   E[i], p0[i], w[i], iters);
        }
        e3 = extrap(Ns + nN - 3, E + nN - 3, 3);
        e2 = extrap(Ns + nN - 2, E + nN - 2, 2);
        printf("calibration %s: E / k_e cube %d^3 %.3f, extrapolated %.3f (+- %.3f), "
               "lattice %.3f; holding stress lattice %.3f k_e, lateral stretch %.4f\n",
               r ? "l0 = dx sqrt 2" : "stress-free", Ns[nN - 1], E[nN - 1], e3,
               fabs(e3 - e2), Ep, pp, ly);
        CHECK_NEAR(e3, Ep, fabs(e3 - e2));
        for (i = 1; i < nN; i++) CHECK(E[i] > E[i - 1] && E[i] < Ep); /* surface softening */
        if (r == 1) {
            CHECK_NEAR(extrap(Ns + nN - 3, p0 + nN - 3, 3), pp, 0.01 * pp);
            CHECK(ly > 0.55 && ly < 0.6 && fabs(w[nN - 1] - ly) < 0.05);
        } else {
            CHECK(p0[0] == 0.0 && w[0] == 1.0); /* no pre-stress */
        }
    }
}

/* sph_springs_groups against a brute-force flood fill: 60 particles, 40
 * random bonds (a hand-built bond list), each particle's root must be the
 * smallest index reachable from it through bonds; a bond naming particle
 * 60 is refused with its index. */
static void test_groups(void)
{
    enum { NP = 60, NB = 40 };
    sph_springs_bond bond[NB];
    sph_springs net;
    int root[NP], mark[NP], stack[NP], i, k, wrong = 0, groups = 0;
    int64_t bad = -1;
    unsigned long seed = 7;
    memset(&net, 0, sizeof net);
    for (k = 0; k < NB; k++) {
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        bond[k].i = (int)((seed >> 33) % NP);
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        bond[k].j = (int)((seed >> 33) % NP);
        bond[k].rest = 1;
    }
    net.bond = bond; net.nbond = NB;
    CHECK_EQ_INT(sph_springs_groups(&net, NP, root, NULL), SPH_OK);
    for (i = 0; i < NP; i++) { /* flood fill from i; its group's smallest index */
        int top = 0, lo = i;
        memset(mark, 0, sizeof mark);
        mark[i] = 1; stack[top++] = i;
        while (top) {
            int p = stack[--top];
            if (p < lo) lo = p;
            for (k = 0; k < NB; k++) {
                int o = bond[k].i == p ? bond[k].j : bond[k].j == p ? bond[k].i : -1;
                if (o >= 0 && !mark[o]) { mark[o] = 1; stack[top++] = o; }
            }
        }
        wrong += root[i] != lo;
        groups += root[i] == i;
    }
    printf("groups: %d particles, %d bonds: %d groups, %d roots unlike the flood fill's\n", NP, NB, groups,
           wrong);
    CHECK_EQ_INT(wrong, 0);
    CHECK(groups > 1 && groups < NP); /* some joined, not all */
    bond[NB / 2].j = NP;
    CHECK_EQ_INT(sph_springs_groups(&net, NP, root, &bad), SPH_ERR_ARG);
    CHECK_EQ_INT((int)bad, NB / 2);
}

int main(void)
{
    test_desc();
    test_force();
    test_threads();
    test_switch_remap();
    test_break();
    test_stability();
    test_calibration();
    test_groups();
    return CHECK_DONE();
}
