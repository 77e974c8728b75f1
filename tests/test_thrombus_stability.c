/* test_thrombus_stability.c - a clot in a fast flow at the solver's CFL
 * (sph_thrombus.h, desc.solid_re; doc/thrombus_stability.md).
 * A 2D channel, periodic in x, H = 25 mm, 20 particles across (dx = 1.25
 * mm), L = 2 H, driven by a body force to the injured pipe's centreline
 * speed U = 0.4 m/s (nu = 3.3e-6 m^2/s, rho = 1060: grid Reynolds number
 * U dx / nu = 150), with a pre-built clot of 12 x 8 solid particles on the
 * bottom wall (bonded within 2h and anchored by the thrombus step, E = 200
 * Pa), species off, the solver's CFL 0.25 and no clot CFL cap, with both
 * shifting rules (Xu, Lind):
 *   - old treatment (solid_re < 0, solid particles keep the fluid's nu):
 *     runs away before t = 0.4 s (SPH_ERR_UNSTABLE past 20 U, or the PPE
 *     breaking down), the fluid past 2 U first; asserted. Also at the old
 *     cap CFL 0.1 (cfl_solid): the cap is no bound;
 *   - new (the clot viscosity nu_s = Umax dx / Re_s, Re_s = 3, the
 *     default): reaches t = 0.4 s with the fluid's speed below 2 U at every
 *     step and the clot's energy (kinetic + springs) below 0.5 M U^2, M the
 *     clot's mass: the whole clot moving at the centreline speed; asserted.
 * Bound of the fluid's speed: the clot blocks 8 of 20 rows, so the mean
 * speed in the gap is (2/3 U) / 0.6 = 1.11 U by mass balance, and its peak
 * stays below 2 U for any profile flatter than a parabola's 1.5.
 * In 2D every particle stands for a slab of depth dx (mass rho dx^3).
 */
#include "sph/sph_thrombus.h"
#include "tests/check.h"

enum { NY = 20, NX = 40, CW = 12, CH = 8 };
static const double DX = 1.25e-3, NU = 3.3e-6, RHO = 1060, U = 0.4, T_END = 0.4;

typedef struct {
    int st, n_clot;
    long steps, broken;
    double t, umax_f, e_clot, m_clot, nu_s, dt_min, dt_solid_min;
} run_out;

/* shift: SPH_ISPH_SHIFT_*; solid_re: desc.solid_re; cfl_solid: desc.cfl_solid */
static run_out run(int shift, double solid_re, double cfl_solid)
{
    const double H = NY * DX, L = NX * DX, g = 8 * NU * U / (H * H); /* Poiseuille: u_c = U */
    sph_mesh2d w;
    sph_isph_desc d;
    sph_isph s;
    sph_thrombus_desc td;
    sph_thrombus th;
    run_out r;
    int i, j, n = NX * NY;
    memset(&r, 0, sizeof r);
    r.dt_min = r.dt_solid_min = HUGE_VAL;
    if (sph_mesh2d_build_channel(L, H, &w) != SPH_OK) { r.st = SPH_ERR_ARG; return r; }
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = DX; d.nu = NU; d.rho = RHO; d.g[0] = g; d.shift = shift;
    d.hi[0] = L; d.periodic[0] = 1; d.mesh2d = &w; d.u_blowup = 20 * U;
    r.st = sph_isph_init(&s, &d, n);
    if (r.st != SPH_OK) { printf("  init: %s\n", s.err.msg); sph_mesh2d_free(&w); return r; }
    for (j = 0; j < NY; j++)
        for (i = 0; i < NX; i++) {
            double y = (j + 0.5) * DX;
            s.x[j * NX + i][0] = (i + 0.5) * DX;
            s.x[j * NX + i][1] = y;
            s.u[j * NX + i][0] = g / (2 * NU) * y * (H - y);
        }
    memset(&td, 0, sizeof td);
    td.model = SPH_THROMBUS_SPRINGS; td.species = -1; td.E = 200; td.injured_region = -1;
    td.solid_re = solid_re; td.cfl_solid = cfl_solid;
    r.st = sph_thrombus_init(&th, &td, &s);
    if (r.st != SPH_OK) {
        printf("  init: %s\n", th.err.msg);
        sph_isph_free(&s); sph_mesh2d_free(&w);
        return r;
    }
    for (j = 0; j < CH; j++) /* the clot: the first CH rows, CW columns mid-channel, at rest */
        for (i = 0; i < CW; i++) {
            int k = j * NX + (NX - CW) / 2 + i;
            th.solid[k] = 1;
            s.u[k][0] = 0;
            r.n_clot++;
        }
    r.m_clot = r.n_clot * RHO * DX * DX * DX;
    while (r.st == SPH_OK && s.t < T_END * (1 - 1e-12)) {
        double ke = 0;
        sph_isph_limit_dt(&s, T_END - s.t, "output time");
        r.st = sph_thrombus_step(&th);
        if (s.t < T_END * (1 - 1e-12) && s.dt < r.dt_min) r.dt_min = s.dt;
        if (th.dt_solid < r.dt_solid_min) r.dt_solid_min = th.dt_solid;
        for (i = 0; i < s.n; i++) {
            double v2 = s.u[i][0] * s.u[i][0] + s.u[i][1] * s.u[i][1];
            if (th.solid[i]) ke += 0.5 * RHO * DX * DX * DX * v2;
            else if (sqrt(v2) > r.umax_f) r.umax_f = sqrt(v2);
        }
        ke += sph_springs_energy(&th.net, (const double (*)[3])s.x);
        if (ke > r.e_clot) r.e_clot = ke;
    }
    if (r.st != SPH_OK) printf("  (stopped) %s\n", th.err.msg);
    r.t = s.t;
    r.steps = s.step;
    r.broken = th.broken;
    r.nu_s = th.nu_solid;
    sph_thrombus_free(&th);
    sph_isph_free(&s);
    sph_mesh2d_free(&w);
    return r;
}

static void show(const char *what, run_out r)
{
    printf("  %-28s %-32s t %.4f s, %4ld steps, max fluid speed %.3g m/s = %.3g U, clot energy "
           "%.3g J = %.3g x 0.5 M U^2, %ld bonds broken, nu_s %.3g m^2/s\n", what,
           sph_status_str(r.st), r.t, r.steps, r.umax_f, r.umax_f / U, r.e_clot,
           r.e_clot / (0.5 * r.m_clot * U * U), r.broken, r.nu_s);
}

int main(void)
{
    const int shifts[2] = {SPH_ISPH_SHIFT_XU, SPH_ISPH_SHIFT_LIND};
    const char *names[2] = {"Xu", "Lind"};
    run_out old, nw, capped;
    int k;
    for (k = 0; k < 2; k++) {
        char a[64], b[64];
        old = run(shifts[k], -1, -1);
        nw = run(shifts[k], 0, -1);
        snprintf(a, sizeof a, "%s, old, CFL 0.25:", names[k]);
        snprintf(b, sizeof b, "%s, clot viscosity, CFL 0.25:", names[k]);
        show(a, old);
        show(b, nw);
        /* the old treatment runs away before t_end, the fluid past 2 U */
        CHECK(old.st != SPH_OK);
        CHECK(old.t < T_END);
        CHECK(old.umax_f > 2 * U);
        /* the clot viscosity holds to t_end, fluid speed and clot energy bounded */
        CHECK_EQ_INT(nw.st, SPH_OK);
        CHECK_NEAR(nw.t, T_END, 1e-9);
        CHECK(nw.umax_f < 2 * U);
        CHECK(nw.e_clot < 0.5 * nw.m_clot * U * U);
        CHECK(nw.n_clot == CW * CH);
        /* its viscous limit 0.1 h^2 / nu_s stays above the steps taken (the
         * last, cut to land on t_end, left out): it never binds at CFL 0.25 */
        printf("  %s: smallest dt %.3g s, smallest solid-viscosity limit %.3g s\n", names[k],
               nw.dt_min, nw.dt_solid_min);
        CHECK(nw.dt_solid_min > nw.dt_min);
    }
    /* the old cap: CFL 0.1 once a clot exists, old treatment: runs away too */
    capped = run(SPH_ISPH_SHIFT_XU, -1, 0.1);
    show("Xu, old, cfl_solid 0.1:", capped);
    CHECK(capped.st != SPH_OK);
    CHECK(capped.umax_f > 2 * U);
    return CHECK_DONE();
}
