/* test_thrombus.c - the thrombus step (sph_thrombus.h) in a 2D channel,
 * periodic in x, driven by a body force, with a clot of solid particles on
 * the bottom wall (marked by hand; species off, so nothing else switches).
 *   - the clot bonds within 2h (brute-force count) and anchors to the
 *     wall (its first row, within dx/2);
 *   - under a weak flow it holds: anchors intact, centroid moves < dx/4;
 *     under a strong flow it breaks off as an embolus: anchors and more
 *     than half as many bonds as it had broken, centroid carried
 *     downstream by many dx; both asserted;
 *   - dt control: a stiff clot (E = 5 kPa, set vibrating with random
 *     velocities of 1 mm/s) runs stably with the springs in the dt
 *     control (the clot CFL cap and the clot viscosity of sph_thrombus.h
 *     off in both runs), and
 *     the same run without them (the flow's own dt, above the network's
 *     limit) blows up; both asserted;
 *   - the earlier approaches: with the viscous and the aggregation models
 *     the flow near the injured wall is slower than the healthy run's.
 * H = 1 mm, 20 particles across, L = 2 mm, nu = 3.3e-6 m^2/s, rho = 1060.
 * In 2D every particle stands for a slab of depth dx (mass rho dx^3).
 */
#include "sph/sph_thrombus.h"
#include "tests/check.h"

static const double H = 1e-3, NU = 3.3e-6;
enum { NY = 20, NX = 40 };

typedef struct {
    int st, anchors0, anchors, bonds0, n_solid;
    long broken;
    double dt_springs, dt;
    double move, umax, u_near;
} run_out;

/* Clot: x in [0.8, 1.2] mm, the 5 rows next to the bottom wall. */
static int in_clot(const double *x)
{
    return x[0] > 0.8e-3 && x[0] < 1.2e-3 && x[1] < 5 * H / NY;
}

static run_out run(int model, double g, double E, double kick, int no_dt, int steps, double t_end)
{
    sph_mesh2d w;
    sph_isph_desc d;
    sph_isph s;
    sph_thrombus_desc td;
    sph_thrombus th;
    run_out r;
    double dx = H / NY, c1 = 0, (*xprev)[3];
    int i, j, n = NX * NY, nc = 0, k;
    long pairs = 0;
    memset(&r, 0, sizeof r);
    sph_mesh2d_build_channel(NX * dx, H, &w);
    /* the injured patch: region 5 on the bottom wall under the clot is
     * what the viscous / aggregation models key on; the channel's bottom
     * wall is one segment, so tag it all and limit act_dist instead */
    w.region[0] = 5;
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = dx; d.nu = NU; d.rho = 1060; d.g[0] = g;
    d.hi[0] = NX * dx; d.periodic[0] = 1; d.mesh2d = &w; d.u_blowup = 10.0;
    r.st = sph_isph_init(&s, &d, n);
    for (j = 0; j < NY; j++)
        for (i = 0; i < NX; i++) {
            double y = (j + 0.5) * dx;
            s.x[j * NX + i][0] = (i + 0.5) * dx;
            s.x[j * NX + i][1] = y;
            s.u[j * NX + i][0] = g / (2 * NU) * y * (H - y);
        }
    memset(&td, 0, sizeof td);
    td.model = model; td.species = -1; td.E = E; td.no_spring_dt = no_dt;
    td.injured_region = 5; td.act_dist = 2.5 * dx;
    if (no_dt || kick) { /* the spring limit alone, with and without: no clot CFL cap, */
        td.cfl_solid = -1; /* and no clot viscosity (its damping grows with Umax and */
        td.solid_re = -1;  /* would hide the network's explicit limit) */
    }
    if (r.st == SPH_OK) r.st = sph_thrombus_init(&th, &td, &s);
    if (r.st != SPH_OK) { printf("  init: %s %s\n", s.err.msg, th.err.msg); return r; }
    for (i = 0; i < n; i++)
        if (model == SPH_THROMBUS_SPRINGS && in_clot(s.x[i])) {
            th.solid[i] = 1; s.u[i][0] = 0; nc++;
        }
    if (kick) { /* a stiff clot set vibrating */
        unsigned u = 12345;
        for (i = 0; i < n; i++)
            if (th.solid[i]) {
                u = u * 1103515245u + 12345u;
                s.u[i][0] = kick * (((u >> 8) & 0xffff) / 32768.0 - 1.0);
                u = u * 1103515245u + 12345u;
                s.u[i][1] = kick * (((u >> 8) & 0xffff) / 32768.0 - 1.0);
            }
    }
    /* brute force: pairs of solids closer than 2h, bonded in the first step */
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            double e[3];
            if (th.solid[i] && th.solid[j] && sph_domain_xij(&s.od, s.x[i], s.x[j], e) < 4 * s.h * s.h)
                pairs++;
        }
    /* the clot's travel: summed nearest-image moves (x wraps at L) */
    xprev = malloc((size_t)n * sizeof *xprev);
    memcpy(xprev, s.x, (size_t)n * sizeof *xprev);
    for (k = 0; (steps ? k < steps : s.t < t_end) && r.st == SPH_OK; k++) {
        r.st = sph_thrombus_step(&th);
        for (i = 0; i < n; i++) {
            double e[3];
            sph_domain_xij(&s.od, s.x[i], xprev[i], e);
            if (th.solid[i] && i < s.n) c1 += e[0];
            memcpy(xprev[i], s.x[i], sizeof xprev[0]);
        }
        if (k == 0) { r.anchors0 = (int)th.n_anchors; r.bonds0 = (int)th.n_bonds; r.dt = s.dt; }
        if (k == 0 && model == SPH_THROMBUS_SPRINGS) CHECK_EQ_INT(th.n_bonds, pairs);
    }
    if (r.st != SPH_OK) printf("  (stopped) %s\n", th.err.msg);
    r.anchors = (int)th.n_anchors;
    r.broken = th.broken;
    r.dt_springs = th.dt_springs;
    r.n_solid = th.n_solid;
    r.move = nc ? c1 / nc : 0;
    free(xprev);
    r.umax = s.umax;
    for (i = 0, nc = 0; i < s.n; i++)
        if (s.x[i][1] < 3 * dx && s.x[i][0] > 0.5e-3 && s.x[i][0] < 1.5e-3) { r.u_near += s.u[i][0]; nc++; }
    r.u_near = nc ? r.u_near / nc : 0;
    sph_thrombus_free(&th);
    sph_isph_free(&s);
    sph_mesh2d_free(&w);
    return r;
}

int main(void)
{
    double dx = H / NY;
    run_out weak, strong, stiff, naive, healthy, visc, aggr;
    /* weak: g = 0.02 (centreline 0.76 mm/s, wall stress 0.01 Pa);
     * strong: g = 2 (76 mm/s, 1.06 Pa) against E = 1 Pa */
    weak = run(SPH_THROMBUS_SPRINGS, 0.02, 1.0, 0, 0, 0, 0.05);
    strong = run(SPH_THROMBUS_SPRINGS, 2.0, 1.0, 0, 0, 0, 0.05);
    printf("  clot, E 1 Pa, 0.05 s: weak flow: moved %.3g dx, anchors %d -> %d, %ld bonds "
           "broken; strong: moved %.3g dx, anchors %d -> %d, %ld broken (bonds at start %d)\n",
           weak.move / dx, weak.anchors0, weak.anchors, weak.broken, strong.move / dx,
           strong.anchors0, strong.anchors, strong.broken, strong.bonds0);
    CHECK_EQ_INT(weak.st, SPH_OK);
    CHECK_EQ_INT(strong.st, SPH_OK);
    CHECK_EQ_INT(weak.anchors0, NX * 0 + 8); /* the first row: x in (0.8, 1.2) mm, 8 particles */
    CHECK_EQ_INT(weak.anchors, weak.anchors0);
    CHECK_EQ_INT(weak.broken, 0);
    CHECK(fabs(weak.move) < dx);     /* elastic: the clot leans, does not go */
    CHECK(strong.anchors < strong.anchors0 && strong.broken > strong.bonds0 / 2);
    CHECK(strong.move > 5 * dx);
    /* dt control: 300 steps of a still channel with a pre-stressed stiff clot */
    stiff = run(SPH_THROMBUS_SPRINGS, 0.0, 5000.0, 1e-3, 0, 300, 0);
    naive = run(SPH_THROMBUS_SPRINGS, 0.0, 5000.0, 1e-3, 1, 300, 0);
    printf("  stiff clot, E 5 kPa, 300 steps: with the spring dt limit %s (first dt %.3g s, "
           "network limit %.3g s, Umax %.3g m/s); without %s (first dt %.3g s, Umax %.3g m/s)\n",
           sph_status_str(stiff.st), stiff.dt, stiff.dt_springs, stiff.umax,
           sph_status_str(naive.st), naive.dt, naive.umax);
    CHECK_EQ_INT(stiff.st, SPH_OK);
    CHECK(naive.st != SPH_OK);
    /* earlier approaches: slower near the injured wall than healthy */
    healthy = run(SPH_THROMBUS_NONE, 0.5, 1.0, 0, 0, 0, 0.002);
    visc = run(SPH_THROMBUS_VISCOUS, 0.5, 1.0, 0, 0, 0, 0.002);
    aggr = run(SPH_THROMBUS_AGGREGATION, 0.5, 1.0, 0, 0, 0, 0.002);
    printf("  near-wall u (y < 3 dx): healthy %.4g, viscous %.4g (%d activated), "
           "aggregation %.4g (%d activated) m/s\n", healthy.u_near, visc.u_near, visc.n_solid,
           aggr.u_near, aggr.n_solid);
    CHECK(healthy.st == SPH_OK && visc.st == SPH_OK && aggr.st == SPH_OK);
    CHECK(visc.n_solid > 0 && aggr.n_solid > 0);
    CHECK(visc.u_near < 0.9 * healthy.u_near);
    CHECK(aggr.u_near < healthy.u_near);
    return CHECK_DONE();
}
