/* test_clot_stages.c - what the step case (examples/bfs.c) adds on top of
 * the clot metrics of test_clot.c: the stop rule, the metrics on lists of
 * their own, and the stages of the thrombus step.
 *   - stop rule (sph_clot_stop): a length L(t) = Linf (1 - exp(-t / tau))
 *     sampled every 0.05 s; as L grows, its largest change over the 0.5 s
 *     window is L(t) - L(t - 0.5), below 1 % of L(t) from
 *     t* = tau ln((exp(0.5 / tau) - 0.99) / 0.01) on: the rule holds first
 *     at the first sample at or past max(t*, t_min) (tau 0.8 s: t* =
 *     3.58 s; tau 0.3 s: t_min = 3 s), never for L = 0, not before a full
 *     window of samples (samples from 2.8 s: not before 3.3 s), and a dip
 *     of 5 % at one sample (2.5 s) holds it off until the dip has left the
 *     window (3.05 s, not 3 s);
 *   - sph_clot_measure_now (lists of its own over the real particles)
 *     against the brute-force sph_clot_measure (no lists) on a jittered 2D
 *     lattice with a bonded, anchored corner clot, a loose group and a
 *     group settled on the wall downstream: the same counts, length,
 *     height and volume exactly, the area to 1e-12; the step clot (the
 *     groups anchored within dx of the step face) is the corner clot as
 *     constructed (count, length and height to its particles' max x, y
 *     plus dx/2), the attached length reaches the group downstream;
 *   - stages (sph_thrombus desc.t_species, t_clot) in a 2D channel,
 *     periodic in x, the bottom wall the injured region: a step ends on
 *     each stage's start; before t_species every particle holds the initial
 *     state bit for bit; between the two the state stays uniform (no
 *     trigger: a uniform field does not diffuse) and equals one row
 *     integrated alone by the source integrator over the same steps
 *     (sph_species_step_expmid: the transport adds nothing, to 1e-12
 *     relative), and nothing is solid although C_bp* is set to 1 per ml;
 *     after t_clot the trigger acts: thrombin of the particles next to the
 *     injured wall rises above 100 times the bulk's (the estimate: the
 *     mirrors' flux 2 D_th C_w / dx^2 over the 4 ms against the bulk's
 *     S_th t, about 360), solids appear, and all of them lie within 2h of
 *     that wall;
 *   - where Phi acts (amp_dist, amp_front) against brute-force distances;
 *   - the flux slabs' noise on a jittered Poiseuille lattice.
 * About 1 s.
 */
#include "sph/sph_thrombus.h"
#include "sph/sph_clot.h"
#include "tests/check.h"

static void test_stop(void)
{
    const double taus[2] = {0.8, 0.3};
    int k, j;
    for (k = 0; k < 2; k++) {
        double tau = taus[k], ts = tau * log((exp(0.5 / tau) - 0.99) / 0.01), want, got = -1;
        sph_clot_stop r;
        sph_clot_stop_init(&r, 0, 0, 0); /* 0.5 s, 1 %, 3 s */
        want = ceil(fmax(ts, 3.0) / 0.05 - 1e-9) * 0.05;
        for (j = 1; j <= 200 && got < 0; j++)
            if (sph_clot_stop_add(&r, j * 0.05, 1e-2 * (1 - exp(-j * 0.05 / tau)))) got = j * 0.05;
        printf("stop rule: tau %.1f s: t* %.4f s, first met at %.2f s (want %.2f s)\n", tau, ts, got, want);
        CHECK_NEAR(got, want, 1e-9);
        CHECK_NEAR(r.t_met, want, 1e-9);
    }
    { /* L = 0 never; a window not full; a dip of 5 % */
        sph_clot_stop r;
        int met0 = 0, first = -1;
        sph_clot_stop_init(&r, 0, 0, 0);
        for (j = 1; j <= 100; j++) met0 |= sph_clot_stop_add(&r, j * 0.05, 0.0);
        CHECK_EQ_INT(met0, 0);
        sph_clot_stop_init(&r, 0, 0, 0);
        for (j = 56; j <= 100 && first < 0; j++) /* from 2.8 s, constant */
            if (sph_clot_stop_add(&r, j * 0.05, 1e-2)) first = j;
        CHECK_EQ_INT(first, 66); /* 3.3 s */
        sph_clot_stop_init(&r, 0, 0, 0);
        for (j = 1, first = -1; j <= 200 && first < 0; j++) /* constant but 5 % low at 2.5 s */
            if (sph_clot_stop_add(&r, j * 0.05, j == 50 ? 0.95e-2 : 1e-2)) first = j;
        CHECK_EQ_INT(first, 61); /* 3.05 s (not 3 s): the dip's sample has left the window */
    }
}

enum { LX = 40, LY = 20, NL = LX * LY };
static void test_lists(void)
{
    static double x[NL][3];
    static unsigned char solid[NL];
    static double foot[NL][3];
    const double dx = 1e-4;
    sph_springs_desc sd = {0};
    sph_springs net;
    sph_cells_desc cdsc = {0};
    sph_cells cells;
    sph_clot_desc cd = {0};
    sph_clot_metrics a, b;
    sph_error err;
    unsigned s = 12345u;
    int i, nstep = 0;
    double lstep = 0, hstep = 0;
    for (i = 0; i < NL; i++) {
        double jx, jy;
        s = s * 1103515245u + 12345u; jx = ((s >> 8) & 0xffff) / 65535.0 - 0.5;
        s = s * 1103515245u + 12345u; jy = ((s >> 8) & 0xffff) / 65535.0 - 0.5;
        x[i][0] = (i % LX + 0.5 + 0.2 * jx) * dx; x[i][1] = (i / LX + 0.5 + 0.2 * jy) * dx; x[i][2] = 0;
        /* the clot: a triangle in the corner of the face x = 0 and the wall y = 0; a loose 3 x 3 */
        solid[i] = (i % LX) + 2 * (i / LX) < 16 || ((i % LX) >= 30 && (i % LX) < 33 && (i / LX) >= 10 &&
                                                     (i / LX) < 13) ||
                   ((i % LX) >= 34 && (i % LX) < 37 && (i / LX) < 2); /* settled on the wall downstream */
        if ((i % LX) + 2 * (i / LX) < 16) { /* the step clot, by construction */
            nstep++;
            lstep = fmax(lstep, x[i][0]); hstep = fmax(hstep, x[i][1]);
        }
        foot[i][0] = x[i][0]; foot[i][1] = 0; foot[i][2] = 0;
    }
    sd.dx = dx; sd.k_e = 7.1; sd.dom.dim = 2; sd.anchor_dist = 0.6 * dx;
    CHECK_EQ_INT(sph_springs_init(&net, &sd), SPH_OK);
    cdsc.dim = 2; cdsc.radius = 2.6 * dx; cdsc.lo[0] = cdsc.lo[1] = -dx; cdsc.hi[0] = (LX + 1) * dx;
    cdsc.hi[1] = (LY + 1) * dx;
    CHECK_EQ_INT(sph_cells_init(&cells, &cdsc), SPH_OK);
    CHECK_EQ_INT(sph_cells_build(&cells, NL, (const double (*)[3])x), SPH_OK);
    sph_springs_bond_new_solids(&net, NL, (const double (*)[3])x, solid, cells.nb_start, cells.nb);
    sph_springs_anchor_new(&net, NL, (const double (*)[3])x, solid, (const double (*)[3])foot);
    cd.dom.dim = 2; cd.dx = dx;
    CHECK_EQ_INT(sph_clot_measure(&cd, NL, 0, (const double (*)[3])x, NULL, solid, &net, NULL, NULL, &a, &err),
                 SPH_OK);
    CHECK_EQ_INT(sph_clot_measure_now(&cd, NL, (const double (*)[3])x, solid, &net, &b, &err), SPH_OK);
    printf("lists: brute force %d attached, %d embolised, length %.4g, area %.6g; own lists %d, %d, %.4g, "
           "%.6g\n", a.attached, a.embolised, a.length, a.area, b.attached, b.embolised, b.length, b.area);
    CHECK(a.attached > 50 && a.embolised == 9 && a.anchors > 5);
    CHECK_EQ_INT(a.step, nstep); /* the step clot: the corner triangle, not the group downstream */
    CHECK_EQ_INT(a.attached, nstep + 6);
    CHECK(a.length_step == lstep + 0.5 * dx && a.height_step == hstep + 0.5 * dx);
    CHECK(a.volume_step == nstep * (dx * dx) && a.length > a.length_step + 15 * dx);
    CHECK(b.step == a.step && b.length_step == a.length_step && b.height_step == a.height_step);
    CHECK_EQ_INT(b.attached, a.attached); CHECK_EQ_INT(b.embolised, a.embolised);
    CHECK_EQ_INT(b.exposed, a.exposed); CHECK_EQ_INT(b.groups, a.groups);
    CHECK(b.length == a.length && b.height == a.height && b.volume == a.volume);
    CHECK_NEAR(b.area, a.area, 1e-12 * a.area);
    sph_cells_free(&cells);
    sph_springs_free(&net);
}

enum { NX = 20, NY = 10 };
/* The channel of the two tests below: NX x NY particles on the lattice of
 * dx = H / NY, periodic in x, the bottom wall region 5, body force gx. */
static void channel(sph_mesh2d *w, sph_isph *s, double H, double gx)
{
    const double dx = H / NY;
    sph_isph_desc d = {0};
    int i;
    CHECK_EQ_INT(sph_mesh2d_build_channel(NX * dx, H, w), SPH_OK);
    w->region[0] = 5; /* the bottom wall */
    d.dim = 2; d.dx = dx; d.nu = 3.3e-6; d.rho = 1060; d.g[0] = gx;
    d.hi[0] = NX * dx; d.periodic[0] = 1; d.mesh2d = w;
    CHECK_EQ_INT(sph_isph_init(s, &d, NX * NY), SPH_OK);
    for (i = 0; i < NX * NY; i++) { s->x[i][0] = (i % NX + 0.5) * dx; s->x[i][1] = (i / NX + 0.5) * dx; }
}

static void test_stages(void)
{
    const double H = 1e-3, dx = H / NY, T1 = 0.004, T2 = 0.008, t_end = 0.012;
    sph_mesh2d w;
    sph_isph s;
    sph_thrombus_desc td = {0};
    sph_thrombus th;
    sph_species_params sp;
    double lone[SPH_NSPECIES], init[SPH_NSPECIES], dev = 0, rel = 0, thw = 0, thb = 0, ymax = 0;
    int i, k, st = SPH_OK, on1 = 0, on2 = 0, frozen = 1, solid_early = 0, nw = 0, nb = 0;
    channel(&w, &s, H, 0.1);
    sph_species_params_default(&sp);
    sp.c_bp_star = 1 * SPH_SPECIES_PER_ML;
    td.model = SPH_THROMBUS_SPRINGS; td.sp = &sp; td.injured_region = 5; td.t_species = T1; td.t_clot = T2;
    CHECK_EQ_INT(sph_thrombus_init(&th, &td, &s), SPH_OK);
    sph_species_init(&sp, init);
    memcpy(lone, init, sizeof lone);
    while (st == SPH_OK && s.t < t_end * (1 - 1e-12)) {
        double t0 = s.t;
        sph_isph_limit_dt(&s, t_end - s.t, "output time");
        st = sph_thrombus_step(&th);
        if (st != SPH_OK) break;
        on1 |= fabs(s.t - T1) < 1e-15; on2 |= fabs(s.t - T2) < 1e-15;
        if (s.t <= T1 * (1 + 1e-12))
            for (i = 0; i < s.n; i++) frozen &= !memcmp(th.c[i], init, sizeof init);
        if (t0 >= T1 * (1 - 1e-12) && s.t <= T2 * (1 + 1e-12)) {
            CHECK_EQ_INT(sph_species_step_expmid(&sp, 1.0, s.dt, lone), SPH_OK);
            for (i = 0; i < s.n; i++)
                for (k = 0; k < SPH_NSPECIES; k++) {
                    dev = fmax(dev, fabs(th.c[i][k] - th.c[0][k]));
                    if (lone[k] > 0) rel = fmax(rel, fabs(th.c[i][k] - lone[k]) / lone[k]);
                }
            solid_early |= th.n_solid > 0;
        }
    }
    CHECK_EQ_INT(st, SPH_OK);
    if (st != SPH_OK) printf("%s\n", th.err.msg);
    for (i = 0; i < s.n; i++) {
        if (s.x[i][1] < dx) thw += th.c[i][SPH_TH], nw++;
        else if (s.x[i][1] > H - 3 * dx) thb += th.c[i][SPH_TH], nb++;
        if (th.solid[i]) ymax = fmax(ymax, s.x[i][1]);
    }
    thw /= nw ? nw : 1; thb /= nb ? nb : 1;
    printf("stages: steps end on t_species %d, t_clot %d; frozen before %d; between: spread %.3g, vs lone row "
           "%.3g rel, solid %d; end: thrombin wall row / top rows %.3g, %d solid up to y %.3g dx\n", on1, on2,
           frozen, dev, rel, solid_early, thb > 0 ? thw / thb : 0.0, th.n_solid, ymax / dx);
    CHECK(on1 && on2 && frozen);
    CHECK(dev == 0);
    CHECK(rel < 1e-12);
    CHECK(lone[SPH_TH] > 0); /* the bulk reaction ran */
    CHECK_EQ_INT(solid_early, 0);
    CHECK(thw > 100 * thb);
    CHECK(th.n_solid > 0 && ymax < 2 * s.h);
    sph_thrombus_free(&th);
    sph_isph_free(&s);
    sph_mesh2d_free(&w);
}

/* Where Phi acts (desc.amp_dist, desc.amp_front) in the same channel at
 * rest (SSR 0 everywhere, so the shear rule alone would amplify all): with
 * amp_dist = 2 dx only the particles nearer the injured bottom wall than
 * 2 dx; with amp_front also those within 2h of a solid particle, by
 * brute-force distances: 1, of any solid; 2, of the solids bonded (the
 * step's springs bond solids within 2h) to one at the injury. Solids
 * marked by hand: a block B in the upper half, and in the last two cases
 * a column A from the injured wall up. Without amp_dist the whole channel,
 * and with amp_mask (a region of the case's) what it leaves. */
static int lower_half(void *ctx, const double x[3])
{
    return x[1] < *(const double *)ctx;
}

static void test_amp_region(void)
{
    const double H = 1e-3, dx = H / NY;
    const struct { int dist, front, colA, mask; const char *what; } M[6] = {
        {0, 0, 0, 0, "everywhere"}, {1, 0, 0, 0, "within 2 dx of the injury"},
        {1, 1, 0, 0, "and within 2h of any solid (block B)"}, {1, 1, 1, 0, "and within 2h of any solid (A, B)"},
        {1, 2, 1, 0, "and within 2h of the injury's clot (A, not B)"},
        {0, 0, 0, 1, "everywhere, masked to y < 0.35 H (amp_mask)"}};
    const double ymask = 0.35 * H;
    int mode, count[6];
    for (mode = 0; mode < 6; mode++) {
        sph_mesh2d w;
        sph_isph s;
        sph_thrombus_desc td = {0};
        sph_thrombus th;
        sph_species_params sp;
        double x0[NX * NY][2], r2, phi = 1e3;
        int i, j, wrong = 0, namp = 0, want_n = 0;
        channel(&w, &s, H, 0);
        for (i = 0; i < NX * NY; i++) x0[i][0] = s.x[i][0], x0[i][1] = s.x[i][1];
        sph_species_params_default(&sp);
        sp.amp_mode = SPH_SPECIES_AMP_STEP; sp.amp_phi = phi; sp.amp_ssr_max = 10;
        sp.c_bp_star = 1e30; /* no new solids */
        td.model = SPH_THROMBUS_SPRINGS; td.sp = &sp; td.injured_region = 5;
        td.amp_dist = M[mode].dist ? 2 * dx : 0; td.amp_front = M[mode].front;
        if (M[mode].mask) td.amp_mask = lower_half, td.amp_ctx = (void *)&ymask;
        CHECK_EQ_INT(sph_thrombus_init(&th, &td, &s), SPH_OK);
        for (i = 0; i < NX * NY; i++) /* B: columns 12-14, rows 6-7; A: column 3, rows 0-5 */
            th.solid[i] = (i % NX >= 12 && i % NX <= 14 && i / NX >= 6 && i / NX <= 7) ||
                          (M[mode].colA && i % NX == 3 && i / NX <= 5);
        CHECK_EQ_INT(sph_thrombus_step(&th), SPH_OK);
        for (i = 0; i < NX * NY; i++) {
            int want = M[mode].mask ? x0[i][1] < ymask : mode == 0 || x0[i][1] < 2 * dx;
            for (j = 0; j < NX * NY && M[mode].front && !want; j++) {
                double ddx = fabs(x0[i][0] - x0[j][0]);
                if (!th.solid[j] || (M[mode].front == 2 && j % NX != 3)) continue; /* 2: A only */
                ddx = fmin(ddx, NX * dx - ddx); /* periodic in x */
                r2 = ddx * ddx + (x0[i][1] - x0[j][1]) * (x0[i][1] - x0[j][1]);
                want = r2 < 4 * s.h * s.h;
            }
            want_n += want;
            namp += th.amp[i] == phi;
            wrong += (th.amp[i] == phi) != want || (th.amp[i] != phi && th.amp[i] != 1.0);
        }
        count[mode] = namp;
        printf("amplified region, %s: %d particles at Phi (want %d), %d wrong; %ld bonds\n", M[mode].what,
               namp, want_n, wrong, (long)th.net.nbond);
        CHECK_EQ_INT(wrong, 0);
        sph_thrombus_free(&th);
        sph_isph_free(&s);
        sph_mesh2d_free(&w);
    }
    /* each rule adds what it should: B's surface, A's, and without B's */
    CHECK(count[2] > count[1] && count[3] > count[2] && count[4] < count[3] && count[4] > count[1]);
}

/* The history's flux slabs (sph_clot_flow) on a plane Poiseuille flow,
 * u = 6 U y (H - y) / H^2, NY = 10 particles across: on the lattice every
 * slab reads U H exactly; with each particle jittered by up to 0.3 dx
 * (uniform, 400 draws and slab positions) the rms error of a one-spacing
 * slab against that of the SPH_CLOT_FLUX_SLAB one: the independent-jitter
 * estimate is a ratio of about the slab widths (only the particles near
 * the two faces matter, their weight 1 / width). */
static void test_flux(void)
{
    enum { FX = 200 };
    static double x[FX * NY][3], u[FX * NY][3], V[FX * NY];
    const double H = 1e-3, dx = H / NY, U = 0.1;
    sph_clot_desc cd = {0};
    double xs[2], fl[2], vr, e1 = 0, e8 = 0, lat = 0;
    unsigned long seed = 12345;
    int i, k, rep;
    cd.dx = dx; cd.x_step = 1e9;
    for (rep = 0; rep <= 400; rep++) {
        double q = 6 * U / (H * H);
        for (i = 0; i < FX * NY; i++) {
            double j[2];
            for (k = 0; k < 2; k++) { /* LCG, uniform in [-0.3, 0.3] dx; none on the lattice draw */
                seed = seed * 6364136223846793005UL + 1442695040888963407UL;
                j[k] = rep ? 0.6 * ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * dx : 0;
            }
            x[i][0] = (i % FX + 0.5) * dx + j[0]; x[i][1] = (i / FX + 0.5) * dx + j[1]; x[i][2] = 0;
            u[i][0] = q * x[i][1] * (H - x[i][1]); u[i][1] = u[i][2] = 0; V[i] = dx * dx;
        }
        xs[0] = 50 * dx + (rep % 7) * 0.13 * dx; xs[1] = 120 * dx + (rep % 5) * 0.21 * dx;
        sph_clot_flow(&cd, FX * NY, (const double (*)[3])x, (const double (*)[3])u, V, xs, fl, &vr);
        if (rep == 0) { /* the lattice: the sum of u V over one column is the midpoint rule's */
            double mid = 0;
            for (i = 0; i < NY; i++) mid += q * (i + 0.5) * dx * (H - (i + 0.5) * dx) * dx;
            lat = fmax(fabs(fl[0] - mid), fabs(fl[1] - mid)) / mid;
            continue;
        }
        for (k = 0; k < 2; k++) e8 += (fl[k] - U * H) * (fl[k] - U * H);
        { /* one spacing: the same particles */
            double f1[2] = {0, 0};
            for (i = 0; i < FX * NY; i++)
                for (k = 0; k < 2; k++)
                    if (fabs(x[i][0] - xs[k]) < 0.5 * dx) f1[k] += u[i][0] * V[i] / dx;
            for (k = 0; k < 2; k++) e1 += (f1[k] - U * H) * (f1[k] - U * H);
        }
    }
    e1 = sqrt(e1 / 800) / (U * H); e8 = sqrt(e8 / 800) / (U * H);
    printf("flux slabs: lattice exact to %.2g (midpoint rule); jittered 0.3 dx: rms error one spacing %.4f, "
           "%d spacings %.4f, ratio %.2f\n", lat, e1, SPH_CLOT_FLUX_SLAB, e8, e1 / e8);
    CHECK(lat < 1e-12);
    CHECK(e1 / e8 > 0.5 * SPH_CLOT_FLUX_SLAB);
    CHECK(e8 < 0.05);
}

/* The watch's fluxes are the window's time means (sph_clot_watch_step /
 * _row): the lattice's Poiseuille flow (a slab reads Q, one column's
 * midpoint sum) scaled by g_k = 1 + 0.25 (-1)^k sin(k) over 37 steps of
 * unequal dt_k; the row must read Q sum g_k dt_k / sum dt_k (summed here on
 * its own), not the last step's Q g_36, and after the reset a new window. */
static void test_watch_flux(void)
{
    enum { FX = 200 };
    static double x[FX * NY][3], u[FX * NY][3], u0[FX * NY], V[FX * NY];
    const double H = 1e-3, dx = H / NY, U = 0.1;
    sph_clot_desc cd = {0};
    sph_clot_watch w;
    sph_springs net;
    unsigned char solid[FX * NY] = {0};
    sph_error err;
    double gs = 0, ts = 0, g = 1, dt, Q = 0; /* Q: one lattice column's midpoint sum (test_flux) */
    int i, k;
    memset(&net, 0, sizeof net);
    for (i = 0; i < NY; i++) Q += 6 * U / (H * H) * (i + 0.5) * dx * (H - (i + 0.5) * dx) * dx;
    cd.dx = dx; cd.x_step = 5 * dx; cd.wall = 0; cd.dom.dim = 2;
    for (i = 0; i < FX * NY; i++) {
        x[i][0] = (i % FX + 0.5) * dx; x[i][1] = (i / FX + 0.5) * dx; x[i][2] = 0;
        u0[i] = 6 * U / (H * H) * x[i][1] * (H - x[i][1]); u[i][1] = u[i][2] = 0; V[i] = dx * dx;
    }
    CHECK_EQ_INT(sph_clot_watch_init(&w, &cd, 150 * dx, 50 * dx, 120 * dx, 3.0), SPH_OK);
    for (k = 0; k < 37; k++) {
        g = 1 + 0.25 * (k % 2 ? -1 : 1) * sin((double)k), dt = 1e-4 * (1 + 0.5 * (k % 3));
        for (i = 0; i < FX * NY; i++) u[i][0] = g * u0[i];
        sph_clot_watch_step(&w, FX * NY, (const double (*)[3])x, (const double (*)[3])u, V, dt);
        gs += g * dt, ts += dt;
    }
    CHECK_EQ_INT(sph_clot_watch_row(&w, FX * NY, (const double (*)[3])x, (const double (*)[3])u, V, solid, &net,
                                    1, &err), SPH_OK);
    printf("watch fluxes: row %.6f %.6f Q, window mean %.6f, last step %.6f\n", w.p.flux[0] / Q,
           w.p.flux[1] / Q, gs / ts, g);
    CHECK_NEAR(w.p.flux[0], Q * gs / ts, 1e-12 * Q);
    CHECK_NEAR(w.p.flux[1], Q * gs / ts, 1e-12 * Q);
    CHECK(fabs(gs / ts - g) > 0.1); /* the last step alone would read otherwise */
    for (i = 0; i < FX * NY; i++) u[i][0] = 0.5 * u0[i]; /* the next window: one step at 0.5 */
    sph_clot_watch_step(&w, FX * NY, (const double (*)[3])x, (const double (*)[3])u, V, 1e-4);
    CHECK_EQ_INT(sph_clot_watch_row(&w, FX * NY, (const double (*)[3])x, (const double (*)[3])u, V, solid, &net,
                                    1, &err), SPH_OK);
    CHECK_NEAR(w.p.flux[0], 0.5 * Q, 1e-12 * Q);
    sph_clot_watch_free(&w);
}

int main(void)
{
    test_stop();
    test_lists();
    test_stages();
    test_amp_region();
    test_flux();
    test_watch_flux();
    return CHECK_DONE();
}
