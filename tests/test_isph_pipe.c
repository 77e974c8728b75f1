/* test_isph_pipe.c - 3D Hagen-Poiseuille flow in a triangulated cylinder
 * (sph_mesh_build_tube: no-slip mirror walls), periodic along its axis x,
 * driven by a body force g along x: from rest against the analytic
 * starting flow, and the analytic steady profile held; the Cartesian
 * lattice fill (gaps next to the curved wall) shown missing the flow rate;
 * a particle behind the wall reported.
 * D = 1 mm (10 particles across), length 8 dx, nu = 1e-6 m^2/s,
 * g = 1.6e-2 m/s^2 (centreline 1 mm/s, Re 1), h = 1.41 dx (as the 2D
 * Poiseuille test), tube facets about dx (32 around).
 *
 * Analytic (Szymanski 1932; tau = nu t / R^2, lambda_k the zeros of J0):
 *   u(r, t) = g/(4 nu) (R^2 - r^2) - 2 g R^2 / nu
 *             sum_k J0(lambda_k r/R) / (lambda_k^3 J1(lambda_k)) e^(-lambda_k^2 tau),
 *   Q(t) = Q_HP (1 - sum_k 32 / lambda_k^4 e^(-lambda_k^2 tau)),  Q_HP = pi g R^4 / (8 nu);
 * at tau = 1, Q = 0.997 Q_HP.
 * Flow rate from the particles: mean axial velocity times the exact area
 * pi R^2. Each particle stands for an equal share of the volume
 * (incompressible; sph_mesh_fill_tube's rings have about dx^3 per
 * particle and shifting keeps it uniform), so the mean is the area
 * average of u; taking pi R^2 L / N per particle rather than dx^3 keeps
 * the lattice's volume mismatch (0.7% here) out of Q. The same estimate
 * of the analytic u at the particles' positions is printed beside it:
 * its gap to Q(t) (0.2% here) is the error of the measure itself, not of
 * the solver.
 */
#define _XOPEN_SOURCE 600 /* j0, j1 (POSIX XSI, in libm) */
#include "sph/sph_isph.h"
#include "sph/sph_mesh_build.h"
#include "sph/sph_mesh_fill.h"
#include "tests/check.h"

static const double D = 1e-3, NU = 1e-6, G = 1.6e-2, HDX = 1.41;
enum { ND = 10, NX = 8, NZ = 12 };
static double lam[NZ], j1l[NZ]; /* zeros of J0, and J1 there */

static void bessel_zeros(void)
{
    int k, it;
    for (k = 0; k < NZ; k++) {
        double x = SPH_KERNEL_PI * (k + 0.75);
        for (it = 0; it < 20; it++) x += j0(x) / j1(x); /* Newton, J0' = -J1 */
        lam[k] = x;
        j1l[k] = j1(x);
    }
}

/* t < 0: the steady profile */
static double u_exact(double r, double t)
{
    double R = 0.5 * D, tau = NU * t / (R * R), u = G / (4 * NU) * (R * R - r * r);
    int k;
    for (k = 0; k < NZ && t >= 0; k++)
        u -= 2 * G * R * R / NU * j0(lam[k] * r / R) / (pow(lam[k], 3) * j1l[k]) *
             exp(-lam[k] * lam[k] * tau);
    return u;
}

static double q_exact(double t)
{
    double R = 0.5 * D, tau = NU * t / (R * R), q = 1;
    int k;
    for (k = 0; k < NZ && t >= 0; k++) q -= 32 / pow(lam[k], 4) * exp(-lam[k] * lam[k] * tau);
    return q * SPH_KERNEL_PI * G * pow(R, 4) / (8 * NU);
}

typedef struct {
    int st, n, steps;
    double q, qa, qs; /* [m^3/s] particles, analytic Q(t), analytic sampled at the particles */
    double l2, rmax;  /* [-] L2 error of u; [m] largest distance from the axis */
    double apothem;   /* [m] the facets' distance from the axis */
} pipe;

/* Runs to tau_end = nu t / R^2. steady: start from the analytic steady
 * profile (compared with it at the end); cart: fill with sph_mesh_fill's
 * Cartesian lattice instead of rings; escape: put one particle behind the
 * wall first. */
static pipe run(double tau_end, int steady, int cart, int escape)
{
    sph_mesh tube;
    sph_isph_desc d;
    sph_isph s;
    pipe r;
    int i, n = 0, nth;
    double R = 0.5 * D, dx = D / ND, L = NX * dx, t_end = tau_end * R * R / NU;
    double (*x)[3] = NULL, su = 0, sa = 0, e2 = 0, a2 = 0;
    memset(&r, 0, sizeof r);
    CHECK_EQ_INT(sph_mesh_build_tube(L, D, dx, &tube), SPH_OK);
    nth = 32; /* sph_mesh_build_tube: 2 pi R / dx = 31.4, rounded up to even */
    CHECK_EQ_INT(tube.nt, 2 * nth * NX);
    r.apothem = R * cos(SPH_KERNEL_PI / nth);
    if (cart) {
        sph_mesh capped;
        sph_mesh_fill_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.dx = dx;
        fd.offset[1] = fd.offset[2] = -R;
        /* the closed pipe of the same facets: lattice points >= dx/2 from the tube */
        CHECK_EQ_INT(sph_mesh_build_pipe(L, D, dx, &capped), SPH_OK);
        CHECK_EQ_INT(sph_mesh_fill(&capped, &fd, &n, &x), SPH_OK);
        sph_mesh_free(&capped);
        r.st = x ? SPH_OK : SPH_ERR_NOMEM;
    } else { /* wall-conforming rings, about dx^3 each, first layer dx/2 from the wall */
        r.st = sph_mesh_fill_tube(L, D, dx, &n, &x);
    }
    memset(&d, 0, sizeof d);
    d.dim = 3; d.dx = dx; d.nu = NU; d.g[0] = G; d.h_dx = HDX;
    d.lo[0] = 0; d.hi[0] = L; d.periodic[0] = 1; d.mesh = &tube;
    d.mirror_cap = 3 * n; /* most particles are near the wall */
    if (r.st == SPH_OK) r.st = sph_isph_init(&s, &d, n);
    if (r.st != SPH_OK) { free(x); sph_mesh_free(&tube); return r; }
    r.n = n;
    for (i = 0; i < n; i++) {
        memcpy(s.x[i], x[i], sizeof x[i]);
        if (steady) s.u[i][0] = u_exact(sqrt(x[i][1] * x[i][1] + x[i][2] * x[i][2]), -1);
    }
    free(x);
    if (escape) s.x[0][1] = -(R + 0.2 * dx);
    while (r.st == SPH_OK && s.t < t_end - 1e-12) {
        sph_isph_limit_dt(&s, t_end - s.t, "t_end");
        r.st = sph_isph_step(&s);
        if (r.st != SPH_OK) printf("  (expected in some cases) %s\n", s.err.msg);
    }
    for (i = 0; i < n; i++) {
        double rr = sqrt(s.x[i][1] * s.x[i][1] + s.x[i][2] * s.x[i][2]);
        double ua = u_exact(rr, steady ? -1 : s.t);
        su += s.u[i][0];
        sa += ua;
        e2 += (s.u[i][0] - ua) * (s.u[i][0] - ua) + s.u[i][1] * s.u[i][1] + s.u[i][2] * s.u[i][2];
        a2 += ua * ua;
        if (rr > r.rmax) r.rmax = rr;
    }
    r.q = su / n * SPH_KERNEL_PI * R * R;
    r.qs = sa / n * SPH_KERNEL_PI * R * R;
    r.qa = q_exact(steady ? -1 : s.t);
    r.l2 = sqrt(e2 / a2);
    r.steps = (int)s.step;
    sph_isph_free(&s);
    sph_mesh_free(&tube);
    return r;
}

static void show(const char *what, pipe p)
{
    double qhp = SPH_KERNEL_PI * G * pow(0.5 * D, 4) / (8 * NU);
    printf("pipe %-22s %d across (N %d), h %.2f dx: Q / Q(t) %.4f, Q / Q_HP %.4f (analytic u "
           "sampled at the particles: Q / Q(t) %.4f), L2 error of u %.3f%%, %d steps\n", what,
           ND, p.n, HDX, p.q / p.qa, p.q / qhp, p.qs / p.qa, 100 * p.l2, p.steps);
}

/* The builder: open ends (the closed check fails, the others pass), normals
 * towards the axis, area = the polygon's perimeter x length. */
static void check_tube(void)
{
    sph_mesh m;
    double R = 0.5 * D, L = NX * D / ND, area = 0, dot = -1, nx = 0;
    int t, nth = 32;
    CHECK_EQ_INT(sph_mesh_build_tube(L, D, D / ND, &m), SPH_OK);
    CHECK_EQ_INT(sph_mesh_check(&m, 0, NULL), SPH_ERR_MESH);
    CHECK_EQ_INT(sph_mesh_check(&m, SPH_MESH_CHECK_CLOSED, NULL), SPH_OK);
    CHECK_EQ_INT(m.nn, nth * (NX + 1));
    for (t = 0; t < m.nt; t++) {
        double c[3];
        sph_mesh_centroid(&m, t, c);
        area += m.area[t];
        dot = fmax(dot, (m.plane[t][1] * c[1] + m.plane[t][2] * c[2]) / sqrt(c[1] * c[1] + c[2] * c[2]));
        nx = fmax(nx, fabs(m.plane[t][0]));
    }
    CHECK_NEAR(dot, -1.0, 1e-2);  /* inward = towards the axis (within half a facet angle) */
    CHECK(nx < 1e-12);
    CHECK_NEAR(area, nth * 2 * R * sin(SPH_KERNEL_PI / nth) * L, 1e-12 * area);
    sph_mesh_free(&m);
    CHECK_EQ_INT(sph_mesh_build_tube(0, D, D / ND, &m), SPH_ERR_ARG);
}

/* The step's fast path (mirror rows left out of the lists, the viscous
 * term and its normalisation in one pass) against desc.step_ref = 1 (the
 * two as before): 20 steps of the steady pipe, bit for bit. */
static void check_step_ref(void)
{
    sph_mesh tube;
    sph_isph s[2];
    double dx = D / ND, L = NX * dx, (*x)[3] = NULL;
    int n, v, i, k, same;
    CHECK_EQ_INT(sph_mesh_build_tube(L, D, dx, &tube), SPH_OK);
    CHECK_EQ_INT(sph_mesh_fill_tube(L, D, dx, &n, &x), SPH_OK);
    for (v = 0; v < 2; v++) {
        sph_isph_desc d;
        memset(&d, 0, sizeof d);
        d.dim = 3; d.dx = dx; d.nu = NU; d.g[0] = G; d.h_dx = HDX;
        d.lo[0] = 0; d.hi[0] = L; d.periodic[0] = 1; d.mesh = &tube;
        d.mirror_cap = 3 * n; d.step_ref = v;
        CHECK_EQ_INT(sph_isph_init(&s[v], &d, n), SPH_OK);
        for (i = 0; i < n; i++) {
            memcpy(s[v].x[i], x[i], sizeof x[i]);
            s[v].u[i][0] = u_exact(sqrt(x[i][1] * x[i][1] + x[i][2] * x[i][2]), -1);
        }
    }
    for (k = 0; k < 20; k++)
        for (v = 0; v < 2; v++) CHECK_EQ_INT(sph_isph_step(&s[v]), SPH_OK);
    same = s[0].n == s[1].n && s[0].nm == s[1].nm && s[0].ppe_iter == s[1].ppe_iter &&
           !memcmp(s[0].x, s[1].x, (size_t)(s[0].n + s[0].nm) * sizeof *s[0].x) &&
           !memcmp(s[0].u, s[1].u, (size_t)s[0].n * sizeof *s[0].u) &&
           !memcmp(s[0].psi, s[1].psi, (size_t)s[0].n * sizeof *s[0].psi);
    CHECK(same);
    CHECK(s[0].cells.nb_start[s[0].n + s[0].nm] < s[1].cells.nb_start[s[1].n + s[1].nm]);
    printf("fast step against desc.step_ref, %d particles, %d mirrors, 20 steps: bit-identical: %s; "
           "listed pairs %lld against %lld\n", n, s[0].nm, same ? "yes" : "no",
           (long long)s[0].cells.nb_start[s[0].n + s[0].nm], (long long)s[1].cells.nb_start[s[1].n + s[1].nm]);
    for (v = 0; v < 2; v++) sph_isph_free(&s[v]);
    sph_mesh_free(&tube);
    free(x);
}

int main(void)
{
    pipe rest, held, cart, esc;
    double qhp = SPH_KERNEL_PI * G * pow(0.5 * D, 4) / (8 * NU);
    bessel_zeros();
    check_tube();
    check_step_ref();
    /* The Bessel zeros and the series at t = 0 (u = 0, Q = 0): the analytic side checked. */
    CHECK_NEAR(lam[0], 2.404825557695773, 1e-12);
    CHECK_NEAR(lam[1], 5.520078110286311, 1e-12);
    CHECK_NEAR(u_exact(0.3 * 0.5 * D, 0) / u_exact(0, -1), 0.0, 2e-3);
    CHECK_NEAR(q_exact(0) / qhp, 0.0, 2e-4);
    CHECK_NEAR(q_exact(1.0 * 0.25 * D * D / NU) / qhp, 0.99705, 1e-4);
    rest = run(1.0, 0, 0, 0);
    show("from rest, tau 1:", rest);
    held = run(0.5, 1, 0, 0);
    show("steady start, tau 0.5:", held);
    cart = run(0.5, 0, 1, 0);
    show("Cartesian fill, tau 0.5:", cart);
    CHECK_EQ_INT(rest.st, SPH_OK); /* no particle escaped (the step checks every one) */
    CHECK_EQ_INT(held.st, SPH_OK);
    CHECK_EQ_INT(cart.st, SPH_OK);
    CHECK(rest.rmax < rest.apothem && held.rmax < held.apothem);
    /* Flow rate within 3% of Hagen-Poiseuille (the figure): observed
     * +0.70% against Q(t), +0.41% against Q_HP (t = R^2 / nu: 0.3% short of
     * steady); the analytic profile held: observed +0.77%. */
    CHECK_NEAR(rest.q / rest.qa, 1.0, 0.03);
    CHECK_NEAR(rest.q / qhp, 1.0, 0.03);
    CHECK_NEAR(held.q / held.qa, 1.0, 0.03);
    CHECK_NEAR(rest.qs / rest.qa, 1.0, 0.01); /* the measure itself: observed +0.23% */
    CHECK(rest.l2 < 0.021);                   /* observed 1.05%: 2x */
    CHECK(held.l2 < 0.019);                   /* observed 0.92%: 2x */
    /* The naive fill: the Cartesian lattice kept dx/2 from the wall leaves
     * gaps up to 3dx/2 next to it (only 76% of the volume filled at 10
     * across), too little wall friction reaches the fluid and the flow runs
     * fast by far more than 3%. */
    CHECK(cart.q / cart.qa > 1.03);
    /* A particle behind the wall is reported, not lost. */
    esc = run(0.01, 0, 0, 1);
    CHECK_EQ_INT(esc.st, SPH_ERR_ESCAPE);
    return CHECK_DONE();
}
