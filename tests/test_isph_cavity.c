/* test_isph_cavity.c - the driven box (2D lid-driven cavity,
 * sph_mesh2d_build_lid_box; 3D box: sph_mesh_build_lid_box) and the corner
 * images of sph_mirror.h (desc.corners, sph_isph desc.mirror_corners).
 *   - the kernel sum kappa = sum_j V_j W_ij over fluid + mirrors at the
 *     particle in a box corner, against the same sum in the bulk: without
 *     corner images it is short by the part of the support behind both
 *     walls (2D, h = 1.3 dx: 4.6 %; 3D corner 11.4 %), with them the bulk's to
 *     rounding (the images continue the lattice across both walls), in 2D
 *     and at a 3D box's edge and corner;
 *   - the lid's no-slip rule: the mirrors' velocity interpolated at a lid
 *     point is the lid speed (2 u_w - u), at a side wall point 0;
 *   - the box at Re = U L / nu = 100, 30 across, h = 1.3 dx, CFL 0.25, to
 *     t = 6 L/U: the centre-line profiles u(y) at x = L/2 and v(x) at
 *     y = L/2 against Ghia, Ghia & Shin (1982), J. Comput. Phys. 48:387,
 *     Table I (u) and Table II (v), Re 100 and Re 1000 columns, at their 17
 *     points (the end points are the walls' values and left out);
 *   - the old treatment (the thesis's mirrors, PPE source div u* / dt
 *     alone) fails where the new (corner images, the PPE volume term
 *     alpha = 0.05 of sph_isph.h) holds: Re 1000, 60 across, CFL 0.25,
 *     to 0.5 L/U (make test); Re 100, 60 across, to the steady state at
 *     30 L/U (make validate, SPH_VALIDATE), also against Ghia there;
 *   - the first step's dt from rest obeys CFL dx / |u_lid|.
 * Figures and the cause: doc/driven_box.md.
 * Run with arguments "ny Re h_dx cfl T corners [alpha [csv]]" for one case
 * (printed, no checks; T in L/U; alpha: desc.ppe_density; csv: append the
 * centre-line profiles), e.g.
 * out/build/plain/test_isph_cavity 60 100 1.3 0.25 30 1 0.05 out/cav.csv
 */
#include <time.h>
#include "sph/sph_isph.h"
#include "sph/sph_mesh_build.h"
#include "sph/sph_mesh_fill.h"
#include "sph/sph_probe.h"
#include "tests/check.h"

static const double L = 1e-3, U = 0.01; /* [m], [m/s] */

/* Ghia, Ghia & Shin (1982) Table I: u / U on the vertical centre line
 * x = L/2 at y / L; Table II: v / U on the horizontal one y = L/2 at x / L. */
enum { NG = 17 };
static const double ghia_y[NG] = {1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516,
                                  0.7344, 0.6172, 0.5000, 0.4531, 0.2813, 0.1719,
                                  0.1016, 0.0703, 0.0625, 0.0547, 0.0000};
static const double ghia_u100[NG] = {1.00000, 0.84123, 0.78871, 0.73722, 0.68717,
                                     0.23151, 0.00332, -0.13641, -0.20581, -0.21090,
                                     -0.15662, -0.10150, -0.06434, -0.04775, -0.04192,
                                     -0.03717, 0.00000};
static const double ghia_u1000[NG] = {1.00000, 0.65928, 0.57492, 0.51117, 0.46604,
                                      0.33304, 0.18719, 0.05702, -0.06080, -0.10648,
                                      -0.27805, -0.38289, -0.29730, -0.22220, -0.20196,
                                      -0.18109, 0.00000};
static const double ghia_x[NG] = {1.0000, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063,
                                  0.8594, 0.8047, 0.5000, 0.2344, 0.2266, 0.1563,
                                  0.0938, 0.0781, 0.0703, 0.0625, 0.0000};
static const double ghia_v100[NG] = {0.00000, -0.05906, -0.07391, -0.08864, -0.10313,
                                     -0.16914, -0.22445, -0.24533, 0.05454, 0.17527,
                                     0.17507, 0.16077, 0.12317, 0.10890, 0.10091,
                                     0.09233, 0.00000};
static const double ghia_v1000[NG] = {0.00000, -0.21388, -0.27669, -0.33714, -0.39188,
                                      -0.51550, -0.42665, -0.31966, 0.02526, 0.32235,
                                      0.33075, 0.37095, 0.32627, 0.30353, 0.29012,
                                      0.27485, 0.00000};

/* Kernel sum at point p over rows x[0 .. n) of volume v. */
static double ksum(int dim, int n, const double (*x)[3], double v, const double *p, double h)
{
    double k = 0;
    int j;
    for (j = 0; j < n; j++) {
        double e0 = p[0] - x[j][0], e1 = p[1] - x[j][1], e2 = p[2] - x[j][2];
        k += v * sph_kernel_w(sqrt(e0 * e0 + e1 * e1 + e2 * e2), h, dim);
    }
    return k;
}

/* Kernel sum at the corner particle (2D: nearest to (0,0); 3D: to the
 * corner, or an edge's middle) over fluid + mirrors, divided by the sum at
 * the particle nearest the centre; mirrors with or without corner images. */
static double corner_kappa(int dim, int nx, double h_dx, int corners, int edge,
                           int *nmir)
{
    double dx = L / nx, lo[3] = {0, 0, 0}, hi[3] = {L, L, L}, ul[3] = {U, 0, 0};
    double (*x)[3] = NULL, pc[3] = {0, 0, 0}, kc, kb;
    int n, cap, st, i, ic = 0, ib = 0;
    sph_mesh m3;
    sph_mesh2d m2;
    sph_mesh_fill_desc fd;
    sph_mirror_desc md;
    sph_mirror sm;
    memset(&fd, 0, sizeof fd);
    fd.dx = dx;
    memset(&md, 0, sizeof md);
    md.h = h_dx * dx;
    md.corners = corners;
    sph_mirror_init(&sm);
    if (dim == 2) {
        CHECK_EQ_INT(sph_mesh2d_build_lid_box(0, 0, L, L, dx, U, &m2), SPH_OK);
        CHECK_EQ_INT(sph_mesh2d_fill(&m2, &fd, &n, &x), SPH_OK);
        CHECK_EQ_INT(sph_mirror_setup2d(&sm, &md, &m2), SPH_OK);
    } else {
        CHECK_EQ_INT(sph_mesh_build_lid_box(lo, hi, dx, ul, &m3), SPH_OK);
        CHECK_EQ_INT(sph_mesh_fill(&m3, &fd, &n, &x), SPH_OK);
        CHECK_EQ_INT(sph_mirror_setup(&sm, &md, &m3), SPH_OK);
    }
    if (edge) pc[2] = 0.5 * L;
    for (i = 0; i < n; i++) {
        double dc = 0, db = 0;
        int a;
        for (a = 0; a < dim; a++) {
            dc += fabs(x[i][a] - pc[a]);
            db += fabs(x[i][a] - 0.5 * L);
        }
        if (dc < fabs(x[ic][0] - pc[0]) + fabs(x[ic][1] - pc[1]) +
                     (dim == 3 ? fabs(x[ic][2] - pc[2]) : 0))
            ic = i;
        if (db < fabs(x[ib][0] - 0.5 * L) + fabs(x[ib][1] - 0.5 * L) +
                     (dim == 3 ? fabs(x[ib][2] - 0.5 * L) : 0))
            ib = i;
    }
    cap = n;
    while ((st = sph_mirror_generate(&sm, n, x, cap, NULL)) == SPH_ERR_CAPACITY) {
        cap = n + sm.err_count;
        x = (double (*)[3])realloc(x, (size_t)cap * sizeof *x);
    }
    CHECK_EQ_INT(st, SPH_OK);
    *nmir = sm.n;
    kc = ksum(dim, n + sm.n, (const double (*)[3])x, pow(dx, dim), x[ic], md.h);
    kb = ksum(dim, n + sm.n, (const double (*)[3])x, pow(dx, dim), x[ib], md.h);
    sph_mirror_free(&sm);
    if (dim == 2) sph_mesh2d_free(&m2); else sph_mesh_free(&m3);
    free(x);
    return kc / kb;
}

/* The lid's rule: a shear u = U y / L in the fluid, Shepard over fluid and
 * mirrors (with corner images) at the lid's middle gives U, at a side
 * wall's middle 0, and in a lid corner the mean of the two walls' speeds
 * is not asked for (the velocity jumps there). */
static void lid_rule(void)
{
    int nx = 30, n, cap, st, i;
    double dx = L / nx, (*x)[3] = NULL, (*u)[3], *V, val[9];
    double P[3][3] = {{0.5 * L, L, 0}, {0, 0.5 * L, 0}, {0.5 * L, 0.5 * L, 0}};
    sph_mesh2d w;
    sph_mesh_fill_desc fd;
    sph_mirror_desc md;
    sph_mirror sm;
    sph_domain dom;
    sph_probe_field f = {NULL, 3, 3};
    memset(&fd, 0, sizeof fd);
    fd.dx = dx;
    memset(&md, 0, sizeof md);
    md.h = 1.3 * dx; md.corners = 1;
    CHECK_EQ_INT(sph_mesh2d_build_lid_box(0, 0, L, L, dx, U, &w), SPH_OK);
    CHECK_EQ_INT(w.ns, 4 * nx);
    CHECK_EQ_INT(sph_mesh2d_fill(&w, &fd, &n, &x), SPH_OK);
    CHECK_EQ_INT(n, nx * nx);
    sph_mirror_init(&sm);
    CHECK_EQ_INT(sph_mirror_setup2d(&sm, &md, &w), SPH_OK);
    cap = n;
    while ((st = sph_mirror_generate(&sm, n, x, cap, NULL)) == SPH_ERR_CAPACITY) {
        cap = n + sm.err_count;
        x = (double (*)[3])realloc(x, (size_t)cap * sizeof *x);
    }
    CHECK_EQ_INT(st, SPH_OK);
    u = (double (*)[3])calloc((size_t)cap, sizeof *u);
    V = (double *)malloc((size_t)cap * sizeof *V);
    for (i = 0; i < cap; i++) V[i] = dx * dx;
    for (i = 0; i < n; i++) u[i][0] = U * x[i][1] / L;
    sph_mirror_fill_velocity(&sm, n, u);
    memset(&dom, 0, sizeof dom);
    dom.dim = 2; dom.h = md.h;
    f.v = u[0];
    CHECK_EQ_INT(sph_probe_shepard(&dom, n + sm.n, (const double (*)[3])x, V, NULL, 1, &f, 3,
                                   (const double (*)[3])P, val, NULL, NULL), SPH_OK);
    printf("  lid rule: u / U at the lid's middle %.9f, at a side wall's %.2e, centre %.6f\n",
           val[0] / U, val[3] / U, val[6] / U);
    CHECK_NEAR(val[0] / U, 1.0, 1e-9);
    CHECK_NEAR(val[3] / U, 0.0, 1e-9);
    CHECK_NEAR(val[6] / U, 0.5, 1e-9);
    { /* corner images: 3 x 3 particles within range of both walls at each
       * corner; velocity u (a pair of no-slip walls), a scalar Dirichlet on
       * the lid 2 c_w - c at the top corners, copied at the bottom ones */
        int k, nc = 0, okv = 0, oks = 0;
        double *c = (double *)calloc((size_t)cap, sizeof *c);
        sph_mirror_fill_scalar(&sm, n, SPH_MESH_REGION_LID, 1.0, c);
        for (k = 0; k < sm.n; k++) {
            const double *us = u[sm.src[k]], *um = u[n + k];
            int top = x[n + k][1] > L;
            if (sm.wall2[k][0] < 0) continue;
            nc++;
            okv += sm.wall2[k][1] < 0 && um[0] == us[0] && um[1] == us[1];
            oks += c[n + k] == (top ? 2.0 : 0.0);
        }
        CHECK_EQ_INT(nc, 4 * 9);
        CHECK_EQ_INT(okv, nc);
        CHECK_EQ_INT(oks, nc);
        free(c);
    }
    free(x); free(u); free(V);
    sph_mirror_free(&sm);
    sph_mesh2d_free(&w);
}

/* The bound the dt control obeys: CFL dx / max(Umax, |u_w|) with the lid's
 * speed u_w, from the first step, when the fluid is still at rest (before,
 * the first dt of a box at Re 1000, 60 across, was the viscous limit
 * 0.1 h^2 / nu, 11 CFL steps, and a corner particle left the box at step
 * 1); a fixed dt at that old value is refused. */
static void dt_bound(void)
{
    int nx = 60, n, k;
    double dx = L / nx, (*x)[3] = NULL, re = 1000, h = 1.3 * dx;
    sph_mesh2d w;
    sph_mesh_fill_desc fd;
    sph_isph_desc d;
    sph_isph s;
    memset(&fd, 0, sizeof fd);
    fd.dx = dx;
    CHECK_EQ_INT(sph_mesh2d_build_lid_box(0, 0, L, L, dx, U, &w), SPH_OK);
    CHECK_EQ_INT(sph_mesh2d_fill(&w, &fd, &n, &x), SPH_OK);
    for (k = 0; k < 2; k++) {
        memset(&d, 0, sizeof d);
        d.dim = 2; d.dx = dx; d.nu = U * L / re; d.h_dx = 1.3; d.cfl = 0.25; d.mesh2d = &w;
        if (k) d.dt_fixed = 0.1 * h * h / d.nu;
        CHECK_EQ_INT(sph_isph_init(&s, &d, n), SPH_OK);
        memcpy(s.x, x, (size_t)n * sizeof *x);
        if (!k) {
            CHECK_EQ_INT(sph_isph_step(&s), SPH_OK);
            printf("  first step from rest: dt %.4g s (%s), CFL dx / U_lid %.4g s, viscous limit "
                   "%.4g s\n", s.dt, s.dt_reason, 0.25 * dx / U, 0.1 * h * h / d.nu);
            CHECK_NEAR(s.dt, 0.25 * dx / U, 1e-12 * s.dt);
            CHECK(strcmp(s.dt_reason, "CFL") == 0);
        } else {
            CHECK_EQ_INT(sph_isph_step(&s), SPH_ERR_UNSTABLE);
        }
        sph_isph_free(&s);
    }
    free(x);
    sph_mesh2d_free(&w);
}

/* The builders: the lid is its own region with the prescribed velocity,
 * the rest fixed walls; the outline / surface closes the box. */
static void builders(void)
{
    double lo[3] = {0, 0, 0}, hi[3] = {L, 2 * L, L}, ul[3] = {U, 0.5 * U, 0}, bad[3] = {U, 0, U};
    int t, nlid = 0, nok = 0;
    sph_mesh m;
    sph_mesh2d w;
    CHECK_EQ_INT(sph_mesh_build_lid_box(lo, hi, L / 8, ul, &m), SPH_OK);
    for (t = 0; t < m.nt; t++) {
        int lid = m.region[t] == SPH_MESH_REGION_LID;
        nlid += lid;
        nok += lid ? m.cond[t] == SPH_MESH_VELOCITY && m.val[t][0] == U &&
                         m.val[t][1] == 0.5 * U && m.val[t][2] == 0 && m.plane[t][2] < -0.99
                   : m.cond[t] == SPH_MESH_ADHERENCE && m.region[t] == SPH_MESH_REGION_WALL &&
                         m.val[t][0] == 0 && m.val[t][1] == 0 && m.val[t][2] == 0;
    }
    CHECK_EQ_INT(nlid, 2 * 8 * 16);
    CHECK_EQ_INT(nok, m.nt);
    CHECK_NEAR(sph_mesh_volume(&m), 2 * L * L * L, 1e-12 * L * L * L);
    sph_mesh_free(&m);
    CHECK_EQ_INT(sph_mesh_build_lid_box(lo, hi, L / 8, bad, &m), SPH_ERR_ARG);
    CHECK_EQ_INT(sph_mesh2d_build_lid_box(0, 0, L, 2 * L, L / 10, U, &w), SPH_OK);
    for (nlid = nok = t = 0; t < w.ns; t++) {
        int lid = w.region[t] == SPH_MESH_REGION_LID;
        nlid += lid;
        nok += lid ? w.cond[t] == SPH_MESH_VELOCITY && w.val[t][0] == U && w.line[t][1] < -0.99
                   : w.cond[t] == SPH_MESH_ADHERENCE && w.val[t][0] == 0;
    }
    CHECK_EQ_INT(nlid, 10);
    CHECK_EQ_INT(nok, w.ns);
    CHECK_NEAR(sph_mesh2d_area(&w), 2 * L * L, 1e-12 * L * L);
    sph_mesh2d_free(&w);
    CHECK_EQ_INT(sph_mesh2d_build_lid_box(0, 0, L, L, L / 10, NAN, &w), SPH_ERR_ARG);
}

typedef struct cav_result {
    int st, n;
    long steps;
    double t;          /* [L/U] reached */
    double wall;       /* [s] wall time of the run */
    double void_min;   /* fewest particles in a corner's 6 dx x 6 dx square (lattice: 36) */
    double res_max;    /* largest PPE relative residual */
    double eu2, eumax; /* u(y) on x = L/2 against Ghia: rms and max |u - u_G| / U */
    double ev2, evmax; /* v(x) on y = L/2 */
    double drift;      /* max |profile change| / U over the last L/U */
    double iters;      /* mean CG iterations per step */
} cav_result;

/* Centre-line profiles at Ghia's points: Shepard over fluid + mirrors (the
 * mirrors regenerated at the current positions, velocities by the walls'
 * rules), pu[NG] = u / U at (L/2, y_G), pv[NG] = v / U at (x_G, L/2). */
static void profiles(sph_isph *s, double *pu, double *pv)
{
    double P[2 * NG][3], val[2 * NG * 3];
    sph_probe_field f = {NULL, 3, 3};
    sph_domain dom;
    int k, st;
    st = sph_mirror_generate(&s->sm, s->n, s->x, s->cap, NULL);
    CHECK_EQ_INT(st, SPH_OK);
    sph_mirror_fill_velocity(&s->sm, s->n, s->u);
    for (k = 0; k < NG; k++) {
        P[k][0] = 0.5 * L; P[k][1] = ghia_y[k] * L; P[k][2] = 0;
        P[NG + k][0] = ghia_x[k] * L; P[NG + k][1] = 0.5 * L; P[NG + k][2] = 0;
    }
    f.v = s->u[0];
    memset(&dom, 0, sizeof dom);
    dom.dim = 2; dom.h = s->h;
    st = sph_probe_shepard(&dom, s->n + s->sm.n, (const double (*)[3])s->x, s->V, NULL, 1,
                           &f, 2 * NG, (const double (*)[3])P, val, NULL, NULL);
    CHECK_EQ_INT(st, SPH_OK);
    for (k = 0; k < NG; k++) {
        pu[k] = val[3 * k] / U;
        pv[k] = val[3 * (NG + k) + 1] / U;
    }
}

static int corner_last[4]; /* the last call's four counts: bottom l, r, top l, r */

/* Fewest particles in the four corners' squares of side 6 dx. */
static int corner_count(const sph_isph *s)
{
    int *c = corner_last, i, k, mn;
    c[0] = c[1] = c[2] = c[3] = 0;
    double a = 6 * s->d.dx;
    for (i = 0; i < s->n; i++) {
        int left = s->x[i][0] < a, right = s->x[i][0] > L - a;
        int low = s->x[i][1] < a, top = s->x[i][1] > L - a;
        if (low && left) c[0]++;
        if (low && right) c[1]++;
        if (top && left) c[2]++;
        if (top && right) c[3]++;
    }
    for (mn = c[0], k = 1; k < 4; k++) if (c[k] < mn) mn = c[k];
    return mn;
}

static int verbose;

static cav_result run(int nx, double re, double h_dx, double cfl, double T, int corners,
                      double alpha, const char *csv)
{
    sph_mesh2d w;
    sph_mesh_fill_desc fd;
    sph_isph_desc d;
    sph_isph s;
    cav_result r;
    double dx = L / nx, (*x)[3] = NULL, tref = L / U, it = 0;
    double pu[NG], pv[NG], qu[NG], qv[NG], next_probe;
    const double *gu = re < 500 ? ghia_u100 : ghia_u1000, *gv = re < 500 ? ghia_v100 : ghia_v1000;
    clock_t c0;
    int n, i, k, have_prev = 0;
    memset(&r, 0, sizeof r);
    r.void_min = 1e9;
    CHECK_EQ_INT(sph_mesh2d_build_lid_box(0, 0, L, L, dx, U, &w), SPH_OK);
    memset(&fd, 0, sizeof fd);
    fd.dx = dx;
    CHECK_EQ_INT(sph_mesh2d_fill(&w, &fd, &n, &x), SPH_OK);
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = dx; d.nu = U * L / re; d.h_dx = h_dx; d.cfl = cfl; d.mesh2d = &w;
    d.mirror_corners = corners;
    d.ppe_density = alpha;
    d.ppe_max_iter = 5000; d.ppe_tol = 1e-6;
    d.u_blowup = 20 * U;
    r.st = sph_isph_init(&s, &d, n);
    CHECK_EQ_INT(r.st, SPH_OK);
    r.n = n;
    for (i = 0; i < n; i++) memcpy(s.x[i], x[i], sizeof x[0]); /* at rest; the lid starts */
    next_probe = T - 1.0;
    c0 = clock();
    while (s.t < T * tref * (1 - 1e-12) && r.st == SPH_OK) {
        r.st = sph_isph_step(&s);
        if (r.st != SPH_OK) {
            if (verbose) printf("    step %ld, t %.3f L/U: %s\n", s.step, s.t / tref, s.err.msg);
            break;
        }
        it += s.ppe_iter;
        if (s.ppe_res > r.res_max) r.res_max = s.ppe_res;
        k = corner_count(&s);
        if (k < r.void_min) r.void_min = k;
        if (!have_prev && s.t >= next_probe * tref) {
            profiles(&s, qu, qv);
            have_prev = 1;
        }
        if (verbose && s.step % (verbose > 1 ? 20 : 500) == 0)
            printf("    t %.2f L/U: step %ld, dt %.3g (%s), CG %d, res %.2g, Umax/U %.3f, "
                   "corners %d %d %d %d\n", s.t / tref, s.step, s.dt, s.dt_reason, s.ppe_iter,
                   s.ppe_res, s.umax / U, corner_last[0], corner_last[1], corner_last[2],
                   corner_last[3]);
        if (verbose > 1 && getenv("CAV_DUMP") && s.step % 20 == 0) {
            FILE *f = fopen(getenv("CAV_DUMP"), "w");
            for (i = 0; f && i < s.n; i++)
                fprintf(f, "%g %g %g %g %g\n", s.x[i][0] / L, s.x[i][1] / L, s.u[i][0] / U,
                        s.u[i][1] / U, s.psi[i]);
            if (f) fclose(f);
        }
    }
    r.wall = (double)(clock() - c0) / CLOCKS_PER_SEC;
    r.steps = s.step;
    r.t = s.t / tref;
    r.iters = s.step ? it / s.step : 0;
    if (r.st == SPH_OK) {
        double su = 0, sv = 0;
        profiles(&s, pu, pv);
        for (k = 1; k < NG - 1; k++) { /* the ends are the walls' values */
            double du = pu[k] - gu[k], dv = pv[k] - gv[k];
            su += du * du; sv += dv * dv;
            if (fabs(du) > r.eumax) r.eumax = fabs(du);
            if (fabs(dv) > r.evmax) r.evmax = fabs(dv);
            if (have_prev) {
                if (fabs(pu[k] - qu[k]) > r.drift) r.drift = fabs(pu[k] - qu[k]);
                if (fabs(pv[k] - qv[k]) > r.drift) r.drift = fabs(pv[k] - qv[k]);
            }
        }
        r.eu2 = sqrt(su / (NG - 2));
        r.ev2 = sqrt(sv / (NG - 2));
        if (csv) {
            FILE *f = fopen(csv, "a");
            if (f) {
                /* re,nx,h_dx,cfl,corners,alpha,profile,coord,sph,ghia */
                for (k = 0; k < NG; k++)
                    fprintf(f, "%g,%d,%g,%g,%d,%g,u,%.4f,%.5f,%.5f\n", re, nx, h_dx, cfl,
                            corners, alpha, ghia_y[k], pu[k], gu[k]);
                for (k = 0; k < NG; k++)
                    fprintf(f, "%g,%d,%g,%g,%d,%g,v,%.4f,%.5f,%.5f\n", re, nx, h_dx, cfl,
                            corners, alpha, ghia_x[k], pv[k], gv[k]);
                fclose(f);
            }
        }
    }
    printf("  %d across Re %g h/dx %g CFL %g corners %d alpha %g: %s at %.2f L/U, %ld steps, "
           "%.2f ms/step, %.1f CG it/step, max PPE res %.2g, corner min %g/36; "
           "u(y) rms %.4f max %.4f, v(x) rms %.4f max %.4f, last-L/U change %.4f\n",
           nx, re, h_dx, cfl, corners, alpha, sph_status_str(r.st), r.t, r.steps,
           r.steps ? 1e3 * r.wall / r.steps : 0, r.iters, r.res_max, r.void_min, r.eu2,
           r.eumax, r.ev2, r.evmax, r.drift);
    free(x);
    sph_isph_free(&s);
    sph_mesh2d_free(&w);
    return r;
}

int main(int argc, char **argv)
{
    int nm0, nm1;
    if (argc >= 7) {
        verbose = getenv("CAV_VERBOSE") ? 2 : 1;
        run(atoi(argv[1]), atof(argv[2]), atof(argv[3]), atof(argv[4]), atof(argv[5]),
            atoi(argv[6]), argc > 7 ? atof(argv[7]) : 0.0, argc > 8 ? argv[8] : NULL);
        return 0;
    }
    { /* the kernel sum at a corner: short without corner images, the bulk's with */
        static const int dims[3] = {2, 3, 3}, edge[3] = {0, 0, 1};
        static const char *name[3] = {"2D corner", "3D corner", "3D edge"};
        int c, j;
        for (c = 0; c < 3; c++)
            for (j = 0; j < 2; j++) {
                double hd = j ? 1.5 : 1.3;
                double k0 = corner_kappa(dims[c], dims[c] == 2 ? 30 : 12, hd, 0, edge[c], &nm0);
                double k1 = corner_kappa(dims[c], dims[c] == 2 ? 30 : 12, hd, 1, edge[c], &nm1);
                printf("  %s, h = %.1f dx: kappa / bulk %.4f without corner images (%d "
                       "mirrors), %.12f with (%d)\n", name[c], hd, k0, nm0, k1, nm1);
                CHECK(k0 < 0.99);
                CHECK(nm1 > nm0);
                CHECK_NEAR(k1, 1.0, 1e-9);
            }
    }
    builders();
    lid_rule();
    dt_bound();
    { /* the old treatment (thesis mirrors, PPE source div u* / dt alone)
       * against the new (corner images, the PPE volume term alpha 0.05):
       * Re 1000, 60 across, CFL 0.25, h = 1.3 dx, from rest to 0.5 L/U */
        cav_result o = run(60, 1000, 1.3, 0.25, 0.5, 0, 0.0, NULL);
        cav_result q = run(60, 1000, 1.3, 0.25, 0.5, 1, 0.05, NULL);
        /* old: a void opens in the lid's upstream corner (21 of the
         * lattice's 36 particles at 0.14 L/U) and the PPE's CG breaks down
         * (residual 7e14) */
        CHECK(o.st != SPH_OK);
        CHECK(o.t < 0.3);
        /* new: holds, the corners keep at least 30 of 36 (measured 31) */
        CHECK_EQ_INT(q.st, SPH_OK);
        CHECK_NEAR(q.t, 0.5, 1e-6);
        CHECK(q.void_min >= 30);
    }
    { /* Re 100, 30 across, to 6 L/U (the profiles still move by 0.017 U
       * over the last L/U): against Ghia. Measured: u(y) rms 0.0147, max
       * 0.0252; v(x) rms 0.0094, max 0.0147 (of U); bounds at 2x those */
        cav_result q = run(30, 100, 1.3, 0.25, 6, 1, 0.05, NULL);
        CHECK_EQ_INT(q.st, SPH_OK);
        CHECK(q.eu2 < 0.03);
        CHECK(q.eumax < 0.05);
        CHECK(q.ev2 < 0.02);
        CHECK(q.evmax < 0.03);
        CHECK(q.void_min >= 30);
    }
    if (getenv("SPH_VALIDATE")) { /* 60 across, CFL 0.25, h = 1.3 dx, Re 100, to 30 L/U */
        cav_result o = run(60, 100, 1.3, 0.25, 30, 0, 0.0, NULL);
        cav_result q = run(60, 100, 1.3, 0.25, 30, 1, 0.05, NULL);
        /* old: the lid's corners empty (6 of 36 left) and the CG breaks
         * down at 6.3 L/U */
        CHECK(o.st != SPH_OK);
        CHECK(o.void_min < 20);
        /* new: steady (the profiles move by 0.006 U over the last L/U,
         * particle noise), corners at 32 of 36; against Ghia u(y) rms
         * 0.0028, max 0.0078, v(x) rms 0.0028, max 0.0054 (of U); bounds
         * at 2x those */
        CHECK_EQ_INT(q.st, SPH_OK);
        CHECK_NEAR(q.t, 30, 1e-6);
        CHECK(q.void_min >= 30);
        CHECK(q.drift < 0.012);
        CHECK(q.eu2 < 0.006);
        CHECK(q.eumax < 0.016);
        CHECK(q.ev2 < 0.006);
        CHECK(q.evmax < 0.011);
    }
    return CHECK_DONE();
}
