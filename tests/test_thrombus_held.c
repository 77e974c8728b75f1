/* test_thrombus_held.c - held particles of the thrombus step
 * (sph_thrombus_desc.held, held_th; sph_thrombus.h "Held particles"): a 2D
 * channel, periodic in x, driven by a body force, with a post of held
 * particles in its middle (a fixed device); species transported from
 * t_species on, nothing clots (t_clot past the end).
 *   - every step the held particles are exactly at their initial positions
 *     with u = 0, while the free ones move;
 *   - their thrombin is their own before t_species and held_th from then
 *     on, and it is released: the post's neighbours end with more thrombin
 *     than any particle far from it;
 *   - the rest behaves as before: the run with the option is the same, bit
 *     for bit (every particle's x, u and species, every step), as a run
 *     without it that holds the post by hand after each step (the way a
 *     driver did it before the option); a run with an all-zero held list
 *     is the same as one without any;
 *   - the post is felt: the channel's mean u_x is lower than without it;
 *   - held solids keep the blood's viscosity (held_solid below);
 *   - a negative held_th is refused at init.
 * H = 1 mm, 20 particles across, L = 2 mm, nu = 3.3e-6 m^2/s, rho = 1060.
 */
#include "sph/sph_thrombus.h"
#include "tests/check.h"

static const double H = 1e-3, NU = 3.3e-6, G = 0.5, T_SP = 2e-3, C_HELD = 0.09;
enum { NY = 20, NX = 40, N = NX * NY, STEPS = 40 };

/* The post: x in (0.9, 1.1) mm, y in (0.35, 0.65) mm. */
static int in_post(const double *x)
{
    return x[0] > 0.9e-3 && x[0] < 1.1e-3 && x[1] > 0.35e-3 && x[1] < 0.65e-3;
}

typedef struct {
    sph_mesh2d w;
    sph_isph s;
    sph_thrombus th;
    int st;
} chan;

/* mode 0: no held list; 1: the post held by the option; 2: an all-zero list;
 * t_clot: the clot stage's start (1 s: past the end) */
static void chan_init_clot(chan *c, int mode, double held_th, double t_clot, double re_s)
{
    sph_isph_desc d;
    sph_thrombus_desc td;
    unsigned char held[N];
    double dx = H / NY;
    int i;
    memset(c, 0, sizeof *c);
    sph_mesh2d_build_channel(NX * dx, H, &c->w);
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = dx; d.nu = NU; d.rho = 1060; d.g[0] = G;
    d.hi[0] = NX * dx; d.periodic[0] = 1; d.mesh2d = &c->w; d.u_blowup = 10.0;
    c->st = sph_isph_init(&c->s, &d, N);
    for (i = 0; i < N; i++) {
        double y = (i / NX + 0.5) * dx;
        c->s.x[i][0] = (i % NX + 0.5) * dx;
        c->s.x[i][1] = y;
        c->s.u[i][0] = in_post(c->s.x[i]) ? 0 : G / (2 * NU) * y * (H - y);
        held[i] = mode == 1 && in_post(c->s.x[i]);
    }
    memset(&td, 0, sizeof td);
    td.injured_region = -1; td.t_species = T_SP; td.t_clot = t_clot;
    td.held = mode ? held : NULL; td.held_th = held_th; td.solid_re = re_s;
    if (c->st == SPH_OK) c->st = sph_thrombus_init(&c->th, &td, &c->s);
}

static void chan_init(chan *c, int mode, double held_th)
{
    chan_init_clot(c, mode, held_th, 1.0, 0);
}

static void chan_free(chan *c)
{
    sph_thrombus_free(&c->th);
    sph_isph_free(&c->s);
    sph_mesh2d_free(&c->w);
}

/* The same bits: positions, velocities and species of every particle. */
/* The post held by hand after a step: back at x0 with u = 0, and its
 * thrombin set to c_th when c_th >= 0. */
static void hold_by_hand(chan *c, const double (*x0)[3], double c_th)
{
    int i;
    for (i = 0; i < c->s.n; i++)
        if (in_post(x0[i])) {
            memcpy(c->s.x[i], x0[i], sizeof x0[i]);
            c->s.u[i][0] = c->s.u[i][1] = c->s.u[i][2] = 0;
            if (c_th >= 0) c->th.c[i][SPH_TH] = c_th;
        }
}

static int same(const chan *a, const chan *b)
{
    return a->s.n == b->s.n && !memcmp(a->s.x, b->s.x, (size_t)a->s.n * sizeof *a->s.x) &&
           !memcmp(a->s.u, b->s.u, (size_t)a->s.n * sizeof *a->s.u) &&
           !memcmp(a->th.c, b->th.c, (size_t)a->s.n * sizeof *a->th.c);
}

/* Held solids keep the blood's viscosity: the post's bound platelets set
 * above C_bp* at the start, so it turns solid at t_clot = T_SP; every step
 * its nu must be the fluid's, and the run must be, bit for bit, the run in
 * which nothing clots (t_clot past the end): a solid device with no clot
 * on it is the same device. The naive variant, the post held by hand
 * (ordinary solids with the clot's viscosity nu_s = Umax dx / Re_s, the
 * treatment of the held particles before), is shown to differ. Re_s =
 * 0.03 makes nu_s about 10 nu in this slow channel (Umax 0.019 m/s; the
 * aneurysm's wires at Re_s = 3 had 20 nu: 0.43 m/s, dx 0.4 mm). */
static const double RE_S = 0.03;
static void held_solid(void)
{
    static chan clot, flow, hand;
    static double x0[N][3];
    double ux_clot = 0, ux_flow = 0, ux_hand = 0, nu_hand = 0;
    int i, k, nu_blood = 1, same_flow = 1, same_hand = 1, solid_post = 0, solid_free = 0;
    chan_init_clot(&clot, 1, 0, T_SP, RE_S);
    chan_init_clot(&flow, 1, 0, 1.0, RE_S);
    chan_init_clot(&hand, 0, 0, T_SP, RE_S);
    CHECK(clot.st == SPH_OK && flow.st == SPH_OK && hand.st == SPH_OK);
    if (clot.st || flow.st || hand.st) return;
    for (i = 0; i < N; i++) {
        memcpy(x0[i], clot.s.x[i], sizeof x0[i]);
        if (in_post(x0[i]))
            clot.th.c[i][SPH_BP] = flow.th.c[i][SPH_BP] = hand.th.c[i][SPH_BP] = 2 * clot.th.sp.c_bp_star;
    }
    for (k = 0; k < STEPS && clot.st == SPH_OK && flow.st == SPH_OK && hand.st == SPH_OK; k++) {
        clot.st = sph_thrombus_step(&clot.th);
        flow.st = sph_thrombus_step(&flow.th);
        hand.st = sph_thrombus_step(&hand.th);
        if (hand.st == SPH_OK) hold_by_hand(&hand, (const double (*)[3])x0, -1);
        for (i = 0; i < clot.s.n; i++)
            if (clot.th.held[i] && clot.th.solid[i]) nu_blood &= clot.s.nuv[i] == NU;
        for (i = 0; i < hand.s.n; i++)
            if (in_post(x0[i]) && hand.th.solid[i]) nu_hand = fmax(nu_hand, hand.s.nuv[i]);
        same_flow &= same(&clot, &flow);
        same_hand &= same(&hand, &flow);
    }
    CHECK(clot.st == SPH_OK && flow.st == SPH_OK && hand.st == SPH_OK);
    for (i = 0; i < clot.s.n; i++) {
        if (in_post(x0[i])) solid_post += clot.th.solid[i];
        else solid_free += clot.th.solid[i];
        ux_clot += clot.s.u[i][0] / clot.s.n;
        ux_flow += flow.s.u[i][0] / flow.s.n;
        ux_hand += hand.s.u[i][0] / hand.s.n;
    }
    printf("  held solid post: %d of 24 solid (%d free solids), nu %s the blood's every step; "
           "mean u_x %.6g m/s, %.6g without clotting (bit for bit: %s); held by hand as plain solids: "
           "nu up to %.3g m^2/s (%.1f x), mean u_x %.6g m/s at t %.3g s (its dt: the clot's viscous limit)\n",
           solid_post, solid_free,
           nu_blood ? "is" : "is NOT", ux_clot, ux_flow, same_flow ? "yes" : "no", nu_hand, nu_hand / NU,
           ux_hand, hand.s.t);
    CHECK_EQ_INT(solid_post, 24);
    CHECK_EQ_INT(solid_free, 0);
    CHECK(nu_blood);
    CHECK(same_flow);
    CHECK(nu_hand > 2 * NU); /* the naive variant: the clot's viscosity on the device */
    CHECK(!same_hand);
    chan_free(&clot); chan_free(&flow); chan_free(&hand);
}

int main(void)
{
    static chan opt, hand, none, zero;
    static double x0[N][3];
    double dx = H / NY, ux_opt = 0, ux_none = 0, moved = 0, near = 0, far = 0, c_init;
    int i, k, n_post = 0, stay = 1, th_before = 1, th_after = 1, same_hand = 1, same_zero = 1;
    int steps_before = 0;
    chan_init(&opt, 1, C_HELD);
    chan_init(&hand, 0, 0);
    chan_init(&none, 0, 0);
    chan_init(&zero, 2, C_HELD);
    CHECK(opt.st == SPH_OK && hand.st == SPH_OK && none.st == SPH_OK && zero.st == SPH_OK);
    if (opt.st || hand.st || none.st || zero.st) return CHECK_DONE();
    for (i = 0; i < N; i++) {
        memcpy(x0[i], opt.s.x[i], sizeof x0[i]);
        n_post += in_post(x0[i]);
    }
    c_init = opt.th.c[0][SPH_TH];
    CHECK_EQ_INT(opt.th.n_held, n_post);
    CHECK_EQ_INT(zero.th.n_held, 0);
    CHECK(n_post == 4 * 6); /* x: 0.925 .. 1.075 mm, y: 0.375 .. 0.625 mm */
    for (k = 0; k < STEPS && opt.st == SPH_OK && hand.st == SPH_OK; k++) {
        int on = hand.s.t >= T_SP * (1 - 1e-12); /* the stage at the step's start */
        steps_before += !on;
        opt.st = sph_thrombus_step(&opt.th);
        hand.st = sph_thrombus_step(&hand.th);
        none.st = sph_thrombus_step(&none.th);
        zero.st = sph_thrombus_step(&zero.th);
        if (hand.st == SPH_OK) hold_by_hand(&hand, (const double (*)[3])x0, on ? C_HELD : -1);
        for (i = 0; i < opt.s.n; i++) {
            if (!in_post(x0[i])) continue;
            stay &= !memcmp(opt.s.x[i], x0[i], sizeof x0[i]) && opt.s.u[i][0] == 0 &&
                    opt.s.u[i][1] == 0 && opt.s.u[i][2] == 0;
            if (on) th_after &= opt.th.c[i][SPH_TH] == C_HELD;
            else th_before &= opt.th.c[i][SPH_TH] != C_HELD;
        }
        same_hand &= same(&opt, &hand);
        same_zero &= same(&zero, &none);
    }
    CHECK(opt.st == SPH_OK && hand.st == SPH_OK && none.st == SPH_OK && zero.st == SPH_OK);
    CHECK(steps_before > 0 && steps_before < STEPS); /* both stages seen */
    CHECK(stay);
    CHECK(th_before && th_after);
    CHECK(same_hand);
    CHECK(same_zero);
    for (i = 0; i < opt.s.n; i++) { /* r: the distance from the post now; e: the move (x wraps) */
        double e[3], r = hypot(fmax(fabs(opt.s.x[i][0] - 1e-3) - 0.1e-3, 0),
                               fmax(fabs(opt.s.x[i][1] - 0.5e-3) - 0.15e-3, 0));
        ux_opt += opt.s.u[i][0] / opt.s.n;
        if (in_post(x0[i])) continue;
        if (x0[i][1] > 3 * dx && x0[i][1] < H - 3 * dx)
            moved = fmax(moved, sqrt(sph_domain_xij(&opt.s.od, opt.s.x[i], x0[i], e)));
        if (r < dx) near = fmax(near, opt.th.c[i][SPH_TH]);
        if (r > 6 * dx) far = fmax(far, opt.th.c[i][SPH_TH]);
    }
    for (i = 0; i < none.s.n; i++) ux_none += none.s.u[i][0] / none.s.n;
    printf("  %d held of %d, %d steps (%d before t_species), t %.3g s: free particles moved up to "
           "%.3g dx; mean u_x %.4g m/s held, %.4g m/s without; thrombin at start %.3g, next to the "
           "post now up to %.3g, 6 dx away up to %.3g mol/m^3\n", n_post, N, k, steps_before, opt.s.t,
           moved / dx, ux_opt, ux_none, c_init, near, far);
    CHECK(moved > 0.5 * dx);
    CHECK(ux_opt < 0.95 * ux_none);
    CHECK(near > far && far >= c_init * (1 - 1e-12));
    chan_free(&opt); chan_free(&hand); chan_free(&none); chan_free(&zero);
    held_solid();
    chan_init(&opt, 1, -1); /* refused */
    CHECK(opt.st == SPH_ERR_ARG);
    if (opt.st != SPH_OK) sph_isph_free(&opt.s), sph_mesh2d_free(&opt.w);
    else chan_free(&opt);
    return CHECK_DONE();
}
