/* test_thrombus_dep.c - deposition against shear (sph_thrombus_desc.tau_dep): in a 2D channel with
 * the Poiseuille profile u = g y (H - y) / (2 nu), every particle's C_bp above C_bp*, one step: with
 * the rule the particles that turn solid are those where the analytic shear stress mu |du/dy| =
 * rho g |H/2 - y| is below tau_dep (brute force over the lattice), and th.ssr reads the analytic
 * shear rate; without it (tau_dep = 0, the thesis's rule) every particle turns solid, the channel's
 * high-shear wall layers too. A second case gives tau_dep only at half the rows' shear: the
 * near-wall rows, where the stress is highest, stay fluid. */
#include "sph/sph_thrombus.h"
#include "tests/check.h"

enum { NX = 12, NY = 16 };
static const double H = 1.6e-3, NU = 3.3e-6, RHO = 1060, G = 0.2; /* [m], [m^2/s], [kg/m^3], [m/s^2] */

typedef struct {
    int st, n, solid, agree, wrong, low, high, margin;
    double ssr_err; /* largest |SSR - analytic| / analytic shear at the wall, rows off the centre line */
} dep_out;

static dep_out run(double tau_dep)
{
    sph_mesh2d w;
    sph_isph_desc d;
    sph_isph s;
    sph_thrombus_desc td;
    sph_thrombus th;
    dep_out r;
    double dx = H / NY, mu = RHO * NU, gw = G * H / (2 * NU); /* gw: the wall's shear rate [1/s] */
    int i, j, n = NX * NY;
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
    td.injured_region = -1; td.tau_dep = tau_dep; /* springs, species on, all stages from t = 0 */
    if (r.st == SPH_OK) r.st = sph_thrombus_init(&th, &td, &s);
    if (r.st != SPH_OK) { printf("  init: %s %s\n", s.err.msg, th.err.msg); return r; }
    for (i = 0; i < n; i++) th.c[i][SPH_BP] = 2 * th.sp.c_bp_star; /* every particle above C_bp* */
    r.st = sph_thrombus_step(&th);
    if (r.st != SPH_OK) printf("  step: %s\n", th.err.msg);
    for (i = 0; i < s.n && r.st == SPH_OK; i++) { /* brute force: the analytic stress at x^n */
        double y = s.x[i][1], tau = RHO * G * fabs(0.5 * H - y), ssr = tau / mu;
        r.solid += th.solid[i];
        if (tau_dep > 0 && fabs(0.5 * H - y) > 0.5 * dx &&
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
    dep_out off = run(0), half = run(0.5 * tau_w), edge = run(0.85 * tau_w);
    printf("  wall stress %.4g Pa; off: %d of %d solid; tau_dep = tau_w / 2: %d solid, %d of %d agree with "
           "the analytic stress (%d within 10 %% of tau_dep not compared), SSR within %.3g of the wall's; "
           "0.85 tau_w: %d solid, %d agree, %d wrong\n", tau_w, off.solid, off.n, half.solid, half.agree,
           half.agree + half.wrong, half.margin, half.ssr_err, edge.solid, edge.agree, edge.wrong);
    CHECK_EQ_INT(off.st, SPH_OK);
    CHECK_EQ_INT(half.st, SPH_OK);
    CHECK_EQ_INT(edge.st, SPH_OK);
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
    return CHECK_DONE();
}
