/* test_isph_shift_wall.c - particle shifting next to a wall (sph_isph.h,
 * step 5): a shift toward a no-slip wall is limited to half the particle's
 * distance to it (desc.shift_free = 1: the old, unlimited shift).
 *
 * Why: Xu's shift repels a particle from its neighbours, its mirror (2 d
 * behind the wall) among them; where fluid neighbours crowd it from the
 * inside their push outweighs the mirror's, and the shift (capped at
 * 0.2 dx a step) carried the particle through the wall in two steps. That
 * was how the appendage's sinus runs stopped (doc/laa.md: a particle
 * traced over its last steps moved 0.2 dx toward the wall per step by the
 * shift, 0.02 dx by the flow).
 *
 * The case: a 2D channel periodic in x, H = 10 dx, both walls no-slip at
 * U (their val), so the exact flow is uniform, u = U, and nothing but the
 * shift moves a particle relative to the lattice. One particle P is put
 * 0.15 dx from the bottom wall and its upper neighbour Q 0.2 dx above P
 * (a crowded pair by the wall, as in the contracting appendage). Measured
 * over 40 steps: P's smallest distance to the wall (its y; the wall is
 * y = 0), the escape check's verdict, the largest velocity error against
 * U (the uniform flow is exact, so the shift's field correction must not
 * disturb it). Asserted: the unlimited shift takes P through the wall
 * (SPH_ERR_ESCAPE, at the first step: the cap 0.2 dx against 0.15 dx),
 * the limited one runs the 40 steps with no escape, P never nearer than
 * half its start distance, the velocity error below 1e-9 U; both runs
 * start from the same state.
 */
#include "sph/sph_isph.h"
#include "sph/sph_mesh2d.h"
#include "tests/check.h"

enum { NX = 20, NY = 10, STEPS = 40 };
static const double DX = 1e-3, U = 0.05, P0 = 0.15; /* [m], [m/s], P's start [dx] */

typedef struct {
    int status, steps;
    double ymin, uerr;
    char msg[300];
} result;

static result run(int shift_free)
{
    sph_mesh2d w;
    sph_isph_desc d;
    sph_isph s;
    result r;
    int i, k, st, ip = -1, iq = -1;
    double val[3] = {U, 0, 0};
    memset(&r, 0, sizeof r);
    r.ymin = HUGE_VAL;
    sph_mesh2d_init(&w);
    st = sph_mesh2d_build_channel(NX * DX, NY * DX, &w);
    for (k = 0; st == SPH_OK && k < w.ns; k++) memcpy(w.val[k], val, sizeof val);
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = DX; d.nu = 1e-6; d.rho = 1000; d.h_dx = 1.3;
    d.hi[0] = NX * DX; d.periodic[0] = 1; d.mesh2d = &w;
    d.shift_free = shift_free;
    if (st == SPH_OK) st = sph_isph_init(&s, &d, NX * NY);
    if (st != SPH_OK) {
        r.status = st;
        snprintf(r.msg, sizeof r.msg, "setup: %s", st == SPH_OK ? "" : s.err.msg);
        sph_mesh2d_free(&w);
        return r;
    }
    for (i = 0; i < NX * NY; i++) {
        s.x[i][0] = (i % NX + 0.5) * DX;
        s.x[i][1] = (i / NX + 0.5) * DX;
        s.u[i][0] = U;
    }
    ip = NX / 2;                 /* bottom row, the middle */
    iq = NX + NX / 2;            /* the one above it */
    s.x[ip][1] = P0 * DX;
    s.x[iq][1] = (P0 + 0.2) * DX;
    for (k = 0; k < STEPS && st == SPH_OK; k++) {
        st = sph_isph_step(&s);
        if (st != SPH_OK) break;
        if (s.x[ip][1] < r.ymin) r.ymin = s.x[ip][1];
        for (i = 0; i < s.n; i++) {
            double e = sqrt((s.u[i][0] - U) * (s.u[i][0] - U) + s.u[i][1] * s.u[i][1]);
            if (e > r.uerr) r.uerr = e;
        }
    }
    r.status = st;
    r.steps = (int)s.step;
    if (st != SPH_OK) snprintf(r.msg, sizeof r.msg, "%s", s.err.msg);
    sph_isph_free(&s);
    sph_mesh2d_free(&w);
    return r;
}

static void row(const char *name, const result *r)
{
    printf("  %-22s %6d %10.3f %10.2e  %s\n", name, r->steps, r->ymin / DX, r->uerr / U,
           r->status == SPH_OK ? "ok" : sph_status_str(r->status));
    if (r->status != SPH_OK) printf("      %s\n", r->msg);
}

int main(void)
{
    result lim, fr;
    printf("shift by a wall: 2D channel %d x %d, periodic in x, walls at U = %g m/s, P %g dx off the wall, "
           "Q 0.2 dx above it, %d steps\n", NX, NY, U, P0, STEPS);
    printf("  %-22s %6s %10s %10s\n", "shift", "steps", "P's y_min", "|u - U|");
    printf("  %-22s %6s %10s %10s\n", "", "", "[dx]", "[U]");
    lim = run(0);
    row("limited (the default)", &lim);
    fr = run(1);
    row("unlimited (before)", &fr);
    CHECK_EQ_INT(lim.status, SPH_OK);
    CHECK_EQ_INT(lim.steps, STEPS);
    CHECK(lim.ymin >= 0.5 * P0 * DX * (1 - 1e-9));  /* the limit's bound */
    CHECK(lim.uerr < 1e-9 * U);
    CHECK_EQ_INT(fr.status, SPH_ERR_ESCAPE);
    return CHECK_DONE();
}
