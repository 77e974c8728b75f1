/* test_thrombus_dep.c - deposition against shear (sph_thrombus_desc.tau_dep, t_dep): a 2D channel with
 * the Poiseuille profile u = g y (H - y) / (2 nu), every particle's C_bp set above C_bp*, one step:
 * - without the rule (tau_dep = 0, the thesis's) every particle turns solid, the high-shear wall rows
 *   too;
 * - with it the particles that turn solid are those where the analytic shear stress mu |du/dy| =
 *   rho g |H/2 - y| is below tau_dep (brute force over the lattice; rows within 10 % of tau_dep not
 *   compared), at two values, and th.ssr reads the analytic shear rate;
 * - a still moment: steps of the flow with C_bp below C_bp*, then u = 0 and C_bp above it for one step.
 *   This step's stress (t_dep = 0) is 0 everywhere, so every particle turns solid: one quiet step
 *   deposits the whole channel. The path mean (t_dep = 2 dt for the last step) is the flow's stress
 *   times exp(-dt / t_dep) = exp(-1/2) (analytic), and the solids are the rows where that is below
 *   tau_dep, more than in the flowing channel and not all. */
#include "sph/sph_thrombus.h"
#include "tests/check.h"

enum { NX = 12, NY = 16, STEPS = 4 };
static const double H = 1.6e-3, NU = 3.3e-6, RHO = 1060, G = 0.2; /* [m], [m^2/s], [kg/m^3], [m/s^2] */

typedef struct {
    int st, n, solid, agree, wrong, low, high, margin;
    double ssr_err; /* largest |SSR - analytic| over the wall's shear rate, rows off the centre line */
} dep_out;

/* still: STEPS steps below C_bp*, then u = 0 for the step that switches */
static dep_out run(double tau_dep, double t_dep, int still)
{
    sph_mesh2d w;
    sph_isph_desc d;
    sph_isph s;
    sph_thrombus_desc td;
    sph_thrombus th;
    dep_out r;
    double dx = H / NY, mu = RHO * NU, gw = G * H / (2 * NU), decay = 1; /* gw: the wall's rate [1/s] */
    int i, j, k, n = NX * NY;
    memset(&r, 0, sizeof r);
    r.n = n;
    if (sph_mesh2d_build_channel(NX * dx, H, &w) != SPH_OK) { r.st = -1; return r; }
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = dx; d.nu = NU; d.rho = RHO; d.g[0] = G;
    d.hi[0] = NX * dx; d.periodic[0] = 1; d.mesh2d = &w; d.u_blowup = 10.0;
    r.st = sph_isph_init(&s, &d, n);
    for (j = 0; j < NY && r.st == SPH_OK; j++)
        for (i = 0; i < NX; i++) {
            double y = (j + 0.5) * dx;
            s.x[j * NX + i][0] = (i + 0.5) * dx;
            s.x[j * NX + i][1] = y;
            s.u[j * NX + i][0] = G / (2 * NU) * y * (H - y);
        }
    memset(&td, 0, sizeof td);
    td.injured_region = -1; td.tau_dep = tau_dep; td.t_dep = t_dep; /* springs, species, all from t = 0 */
    if (r.st == SPH_OK) r.st = sph_thrombus_init(&th, &td, &s);
    if (r.st != SPH_OK) { printf("  init: %s %s\n", s.err.msg, th.err.msg); return r; }
    for (k = 0; still && k < STEPS && r.st == SPH_OK; k++) {
        for (i = 0; i < s.n; i++) th.c[i][SPH_BP] = 0.5 * th.sp.c_bp_star;
        r.st = sph_thrombus_step(&th);
    }
    if (still) { /* the mean's weight over the last step (s.dt: the switch's is at its start) */
        for (i = 0; i < s.n; i++) s.u[i][0] = s.u[i][1] = 0;
        if (t_dep > 0) th.d.t_dep = 2 * s.dt; /* the steady flow's mean is its SSR whatever t_dep was */
        decay = t_dep > 0 ? exp(-0.5) : 0;
    }
    for (i = 0; i < s.n; i++) th.c[i][SPH_BP] = 2 * th.sp.c_bp_star; /* every particle above C_bp* */
    if (r.st == SPH_OK) r.st = sph_thrombus_step(&th);
    if (r.st != SPH_OK) printf("  step: %s\n", th.err.msg);
    for (i = 0; i < s.n && r.st == SPH_OK; i++) { /* brute force: the analytic stress at x^n */
        double y = s.x[i][1], tau = RHO * G * fabs(0.5 * H - y) * decay, ssr = tau / mu;
        r.solid += th.solid[i];
        if (tau_dep > 0 && !still && fabs(0.5 * H - y) > 0.5 * dx &&
            fabs(th.ssr[i] - ssr) / gw > r.ssr_err) r.ssr_err = fabs(th.ssr[i] - ssr) / gw;
        if (tau_dep > 0 && fabs(tau - tau_dep) < 0.1 * tau_dep) { r.margin++; continue; }
        if (tau_dep > 0 ? th.solid[i] == (tau < tau_dep) : th.solid[i]) r.agree++;
        else r.wrong++;
        if (tau_dep > 0 && tau < tau_dep) r.low++;
        if (tau_dep > 0 && tau >= tau_dep) r.high++;
    }
    sph_thrombus_free(&th);
    sph_isph_free(&s);
    sph_mesh2d_free(&w);
    return r;
}

int main(void)
{
    double tau_w = RHO * G * 0.5 * H; /* the wall's shear stress [Pa] */
    dep_out off = run(0, 0, 0), half = run(0.5 * tau_w, 0, 0), edge = run(0.85 * tau_w, 0, 0);
    dep_out quiet = run(0.5 * tau_w, 0, 1), mean = run(0.5 * tau_w, 1.0, 1);
    printf("  wall stress %.4g Pa; off: %d of %d solid; tau_dep = tau_w / 2: %d solid, %d of %d agree with "
           "the analytic stress (%d within 10 %% not compared), SSR within %.3g of the wall's; 0.85 tau_w: "
           "%d solid, %d agree, %d wrong\n", tau_w, off.solid, off.n, half.solid, half.agree,
           half.agree + half.wrong, half.margin, half.ssr_err, edge.solid, edge.agree, edge.wrong);
    printf("  a still step after %d of flow, tau_w / 2: this step's stress %d of %d solid; path mean "
           "(t_dep 2 dt) %d solid, %d agree, %d wrong (%d not compared)\n", STEPS, quiet.solid, quiet.n,
           mean.solid, mean.agree, mean.wrong, mean.margin);
    CHECK(off.st == SPH_OK && half.st == SPH_OK && edge.st == SPH_OK && quiet.st == SPH_OK &&
          mean.st == SPH_OK);
    /* without the rule: every particle above C_bp* is solid, high shear or not */
    CHECK_EQ_INT(off.solid, off.n);
    CHECK_EQ_INT(off.wrong, 0);
    /* with it: solid exactly where the analytic stress is below tau_dep, both sides populated */
    CHECK_EQ_INT(half.wrong, 0);
    CHECK(half.low > 0 && half.high > 0 && half.agree > half.n / 2);
    CHECK(half.solid > 0 && half.solid < half.n);
    CHECK_EQ_INT(edge.wrong, 0);
    CHECK(edge.high > 0 && edge.solid > half.solid);
    CHECK(half.ssr_err < 0.1); /* th.ssr is the flow's shear rate (mirrored walls included) */
    /* a still step: this step's stress lets the whole channel deposit, the path mean does not */
    CHECK_EQ_INT(quiet.solid, quiet.n);
    CHECK_EQ_INT(mean.wrong, 0);
    CHECK(mean.low > 0 && mean.high > 0 && mean.solid > half.solid && mean.solid < mean.n);
    return CHECK_DONE();
}
