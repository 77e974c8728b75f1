/* test_clot.c - the clot measures of sph_clot.h on constructed clots, and
 * the step-face trigger region of built expansion meshes.
 *   - 2D: a lattice block of N x M particles in the corner of the step
 *     face x = 0 and the wall y = 0 (mirrors across both, as a wall
 *     continues the fluid), bonded within 2h, anchored along the wall,
 *     and a detached 3 x 3 block in the fluid: length N dx, height M dx,
 *     volume N M dx^2 exactly, the detached block embolised (9, one
 *     group without anchor), the surface layer N + M - 1 particles, the
 *     exposed area (N + M) dx (the top and the downstream face; the faces
 *     on the walls are not exposed) less the blur of the one convex
 *     corner, 0 < loss < (4 - 2 sqrt 2) h (the chamfer of the 2h band;
 *     measured 0.55 dx = 0.42 h); with the bonds across y = K dx cut, the
 *     part above is embolised although it touches the rest: height K dx,
 *     area (N + K) dx less the same corner's loss (to 1e-9 dx);
 *   - a flat layer along a periodic wall: area = the period to 1e-9;
 *   - 3D: an annulus of cubic-lattice particles (the fill's lattice) on
 *     the wall r = R2 of a sudden expansion against its step face, mirrors
 *     across the cylinder (radius 2 R2 - r) and the annular step face,
 *     with a detached cube on the axis: length exact, height within dx / 2
 *     of R2 - r_in (the lattice's innermost site), volume within 5 % of
 *     pi (R2^2 - r_in^2) L (the lattice count's fluctuation over a
 *     10 dx radius), area below the inner cylinder plus the downstream
 *     annulus by less than the chamfer loss along the convex edge between
 *     them, (4 - 2 sqrt 2) h 2 pi r_in (measured: 1.4 % below, 0.21 dx
 *     per unit edge length);
 *   - the trigger region: on sph_mesh_build_expansion's mesh the selected
 *     triangles are exactly those the builder tagged STEP, their area that
 *     of the annulus between the inscribed polygons, within 1 % of
 *     pi (R2^2 - R1^2); the inlet disc at x = 0 (not adherence) is never
 *     selected; 2D: the step's segments sum to the step height;
 *   - the wall layer's reattachment (sph_clot_wallflow) on a constructed
 *     u_x with a corner eddy, 2D and 3D: exact, and 0 / the end without
 *     backflow / with backflow everywhere.
 * About 1.5 s.
 */
#include "sph/sph_clot.h"
#include "sph/sph_mesh_build.h"
#include "tests/check.h"

enum { CAP = 40000, MCAP = 40000, BCAP = 2000000 };
static double X[CAP + MCAP][3];
static int MSRC[MCAP];
static unsigned char SOLID[CAP];
static int GROUP[CAP]; /* 0 fluid, 1 attached block, 2 detached block */
static sph_springs_bond BOND[BCAP];
static sph_springs_anchor ANCHOR[CAP];

static int n, nm;

static int add(double x, double y, double z, int solid, int group)
{
    X[n][0] = x; X[n][1] = y; X[n][2] = z;
    SOLID[n] = (unsigned char)solid; GROUP[n] = group;
    return n++;
}

static void mirror(int src, double x, double y, double z)
{
    X[n + nm][0] = x; X[n + nm][1] = y; X[n + nm][2] = z;
    MSRC[nm++] = src;
}

/* bonds between solid particles of the same group closer than r (brute
 * force), optionally none across y = ycut */
static void bond_all(sph_springs *net, double r, double ycut)
{
    int i, j;
    net->nbond = 0;
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            double e0 = X[i][0] - X[j][0], e1 = X[i][1] - X[j][1], e2 = X[i][2] - X[j][2];
            if (!SOLID[i] || !SOLID[j] || GROUP[i] != GROUP[j]) continue;
            if (e0 * e0 + e1 * e1 + e2 * e2 >= r * r) continue;
            if ((X[i][1] - ycut) * (X[j][1] - ycut) < 0) continue;
            BOND[net->nbond].i = i; BOND[net->nbond].j = j;
            BOND[net->nbond].rest = 0;
            net->nbond++;
        }
    net->bond = BOND;
}

static void test_2d(void)
{
    const double dx = 1e-4, h = 1.3 * dx;
    const int NX = 40, NY = 20, N = 12, M = 5, K = 3;
    sph_springs net;
    sph_clot_desc cd;
    sph_clot_metrics cm;
    sph_error err;
    double loss;
    int i, j, k;
    n = nm = 0;
    for (j = 0; j < NY; j++)
        for (i = 0; i < NX; i++) {
            int blk = i < N && j < M, det = i >= 25 && i < 28 && j >= 10 && j < 13;
            add((i + 0.5) * dx, (j + 0.5) * dx, 0, blk || det, blk ? 1 : det ? 2 : 0);
        }
    for (i = 0; i < n; i++) { /* mirrors across y = 0 and x = 0 and the corner */
        int ny = X[i][1] < 2 * h, nx = X[i][0] < 2 * h;
        if (ny) mirror(i, X[i][0], -X[i][1], 0);
        if (nx) mirror(i, -X[i][0], X[i][1], 0);
        if (nx && ny) mirror(i, -X[i][0], -X[i][1], 0);
    }
    memset(&net, 0, sizeof net);
    bond_all(&net, 2 * h, -1);
    net.nanchor = 0;
    for (i = 0; i < n; i++)
        if (SOLID[i] && X[i][1] < 0.6 * dx) {
            ANCHOR[net.nanchor].i = i;
            ANCHOR[net.nanchor].x[0] = X[i][0];
            ANCHOR[net.nanchor].x[1] = ANCHOR[net.nanchor].x[2] = 0;
            ANCHOR[net.nanchor].rest = 0.5 * dx;
            net.nanchor++;
        }
    net.anchor = ANCHOR;
    memset(&cd, 0, sizeof cd);
    cd.dom.dim = 2; cd.dx = dx; cd.x_step = 0; cd.wall = 0;
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_OK);
    printf("  2D block %d x %d + detached 3 x 3: length %.4f dx, height %.4f dx, volume %.4f dx^2, "
           "area %.4f dx (exact %d), exposed %d, solid %d, attached %d, embolised %d, groups %d, "
           "emboli %d, anchors %ld, bonds %ld\n", N, M, cm.length / dx, cm.height / dx,
           cm.volume / (dx * dx), cm.area / dx, N + M, cm.exposed, cm.solid, cm.attached,
           cm.embolised, cm.groups, cm.emboli, (long)cm.anchors, (long)cm.bonds);
    CHECK_NEAR(cm.length / dx, N, 1e-9);
    CHECK_NEAR(cm.height / dx, M, 1e-9);
    CHECK_NEAR(cm.volume / (dx * dx), N * M, 1e-9);
    CHECK_EQ_INT(cm.solid, N * M + 9);
    CHECK_EQ_INT(cm.attached, N * M);
    CHECK_EQ_INT(cm.embolised, 9);
    CHECK_NEAR(cm.volume_embolised / (dx * dx), 9, 1e-9);
    CHECK_EQ_INT(cm.groups, 2);
    CHECK_EQ_INT(cm.emboli, 1);
    CHECK_EQ_INT(cm.anchors, N);
    CHECK_EQ_INT(cm.bonds, net.nbond);
    CHECK_EQ_INT(cm.exposed, N + M - 1);
    loss = (N + M) * dx - cm.area; /* the one convex corner (N dx, M dx) */
    CHECK(loss > 0 && loss < (4 - 2 * sqrt(2.0)) * h);
    /* without the mirrors (printed: the correction B^-1 makes up for the
     * missing support next to the walls, 16.63 dx against 16.45) */
    {
        sph_clot_metrics c0;
        CHECK_EQ_INT(sph_clot_measure(&cd, n, 0, (const double (*)[3])X, NULL, SOLID, &net, NULL,
                                      NULL, &c0, &err), SPH_OK);
        printf("  without mirrors: area %.4f dx (with %.4f)\n", c0.area / dx, cm.area / dx);
    }
    /* the same with the neighbour lists (CSR within 2h over fluid + mirrors) */
    {
        static int64_t st[CAP + 1];
        static int nb[CAP * 40];
        sph_clot_metrics c2;
        int64_t c = 0;
        for (i = 0; i < n; i++) {
            st[i] = c;
            for (k = 0; k < n + nm; k++) {
                double e0 = X[i][0] - X[k][0], e1 = X[i][1] - X[k][1];
                if (k != i && e0 * e0 + e1 * e1 < 4 * h * h) nb[c++] = k;
            }
        }
        st[n] = c;
        CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, st,
                                      nb, &c2, &err), SPH_OK);
        CHECK_NEAR(c2.area, cm.area, 1e-12 * cm.area);
        CHECK_EQ_INT(c2.exposed, cm.exposed);
    }
    /* the bonds across y = K dx cut: the part above is embolised although
     * it lies against the rest */
    bond_all(&net, 2 * h, K * dx);
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_OK);
    printf("  cut at %d dx: length %.4f dx, height %.4f dx, area %.4f dx (exact %d), attached %d, "
           "embolised %d, groups %d, emboli %d\n", K, cm.length / dx, cm.height / dx, cm.area / dx,
           N + K, cm.attached, cm.embolised, cm.groups, cm.emboli);
    CHECK_NEAR(cm.length / dx, N, 1e-9);
    CHECK_NEAR(cm.height / dx, K, 1e-9);
    CHECK_EQ_INT(cm.attached, N * K);
    CHECK_EQ_INT(cm.embolised, N * (M - K) + 9);
    CHECK_EQ_INT(cm.groups, 3);
    CHECK_EQ_INT(cm.emboli, 2);
    CHECK_NEAR((N + K) * dx - cm.area, loss, 1e-9 * dx); /* the same corner */
    /* no anchors: everything embolised, nothing attached */
    net.nanchor = 0;
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_OK);
    CHECK_EQ_INT(cm.attached, 0);
    CHECK_EQ_INT(cm.embolised, N * M + 9);
    CHECK_NEAR(cm.length + cm.height + cm.volume + cm.area, 0, 0);
    /* bad input */
    BOND[0].j = n;
    net.nanchor = 1;
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_ERR_ARG);
    cd.dx = 0;
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_ERR_ARG);
}

/* A layer of M rows on the wall y = 0 along a periodic x axis: no edge,
 * no corner, the area is the period (exactly on the lattice with the
 * corrected gradient, at h/dx 1.3 and 1.5; the uncorrected sum gives the
 * lattice's moment, 0.974 and 0.997). Jittered by up to 0.1 dx the
 * estimate is printed (the interface is rough, |grad c| adds the noise). */
static void test_flat(double h_dx, double jitter)
{
    const double dx = 1e-4, h = h_dx * dx;
    const int NX = 30, NY = 16, M = 4;
    sph_springs net;
    sph_clot_desc cd;
    sph_clot_metrics cm;
    sph_error err;
    int i, j;
    n = nm = 0;
    check_rnd_seed(7);
    for (j = 0; j < NY; j++)
        for (i = 0; i < NX; i++) {
            double jx = jitter * dx * (2 * check_rnd() - 1), jy = jitter * dx * (2 * check_rnd() - 1);
            add((i + 0.5) * dx + jx, (j + 0.5) * dx + (j == 0 ? 0 : jy), 0, j < M, j < M);
        }
    for (i = 0; i < n; i++)
        if (X[i][1] < 2 * h) mirror(i, X[i][0], -X[i][1], 0);
    memset(&net, 0, sizeof net);
    net.nanchor = 1; /* one anchor holds the layer (bonded through) */
    ANCHOR[0].i = 0;
    net.anchor = ANCHOR;
    bond_all(&net, 2 * h, -1);
    memset(&cd, 0, sizeof cd);
    cd.dom.dim = 2; cd.dom.h = h; cd.dom.period[0] = NX * dx; cd.dx = dx;
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_OK);
    printf("  flat layer, h/dx %.1f, jitter %.1f dx: area / period %.6f, exposed %d of %d, "
           "attached %d\n", h_dx, jitter, cm.area / (NX * dx), cm.exposed, NX, cm.attached);
    CHECK_EQ_INT(cm.attached, NX * M);
    if (jitter == 0) { /* (jittered: printed, +2.1 % at 0.1 dx; the figure in sph_clot.h) */
        CHECK_NEAR(cm.area / (NX * dx), 1.0, 1e-9);
        CHECK_EQ_INT(cm.exposed, NX);
    }
}

static void test_3d(void)
{
    const double dx = 1.0, h = 1.3 * dx, R1 = 6 * dx, R2 = 10 * dx, HC = 3 * dx, LC = 12 * dx;
    const double XU = -6 * dx, XD = 24 * dx, rin = R2 - HC, PI = 3.14159265358979323846;
    double rmin = 1e30, vol, area;
    sph_springs net;
    sph_clot_desc cd;
    sph_clot_metrics cm;
    sph_error err;
    int i, j, k, m = (int)(R2 / dx), ndet = 0;
    n = nm = 0;
    for (i = (int)(XU / dx); i < (int)(XD / dx); i++)
        for (j = -m; j < m; j++)
            for (k = -m; k < m; k++) {
                double x = (i + 0.5) * dx, y = (j + 0.5) * dx, z = (k + 0.5) * dx;
                double r = sqrt(y * y + z * z);
                int clot = x < LC && r >= rin, det = fabs(x - 18 * dx) < 1.1 * dx && r < 1.5 * dx;
                if (r >= (x < 0 ? R1 : R2)) continue;
                add(x, y, z, clot || det, clot ? 1 : det ? 2 : 0);
                if (clot) rmin = fmin(rmin, r);
                ndet += det;
            }
    for (i = 0; i < n; i++) { /* mirrors: the cylinder r = R2, the step face x = 0, R1 < r < R2 */
        double r = sqrt(X[i][1] * X[i][1] + X[i][2] * X[i][2]), f = (2 * R2 - r) / r;
        int nr = X[i][0] > 0 && R2 - r < 2 * h, nx = X[i][0] > 0 && X[i][0] < 2 * h && r > R1;
        if (nr) mirror(i, X[i][0], f * X[i][1], f * X[i][2]);
        if (nx) mirror(i, -X[i][0], X[i][1], X[i][2]);
        if (nr && nx) mirror(i, -X[i][0], f * X[i][1], f * X[i][2]);
    }
    memset(&net, 0, sizeof net);
    bond_all(&net, 2 * h, -1e30);
    for (i = 0; i < n; i++)
        if (SOLID[i] && R2 - sqrt(X[i][1] * X[i][1] + X[i][2] * X[i][2]) < dx) {
            ANCHOR[net.nanchor].i = i;
            net.nanchor++;
        }
    net.anchor = ANCHOR;
    memset(&cd, 0, sizeof cd);
    cd.dom.dim = 3; cd.dx = dx; cd.x_step = 0; cd.wall = R2;
    CHECK_EQ_INT(sph_clot_measure(&cd, n, nm, (const double (*)[3])X, MSRC, SOLID, &net, NULL,
                                  NULL, &cm, &err), SPH_OK);
    vol = PI * (R2 * R2 - rin * rin) * LC;
    area = 2 * PI * rin * LC + PI * (R2 * R2 - rin * rin);
    printf("  3D annulus R2 %g, height %g, length %g dx (%d particles, %d mirrors): length %.4f, "
           "height %.4f (R2 - innermost site + dx/2: %.4f), volume %.1f (annulus %.1f), area %.1f "
           "(inner cylinder + end face %.1f), exposed %d, attached %d, embolised %d, emboli %d\n",
           R2, HC, LC, n, nm, cm.length, cm.height, R2 - rmin + 0.5 * dx, cm.volume, vol, cm.area,
           area, cm.exposed, cm.attached, cm.embolised, cm.emboli);
    CHECK_NEAR(cm.length, LC, 1e-9);
    CHECK_NEAR(cm.height, R2 - rmin + 0.5 * dx, 1e-9);
    CHECK_NEAR(cm.height, HC, 0.5 * dx);
    CHECK_NEAR(cm.volume / vol, 1.0, 0.05);
    CHECK(area - cm.area > 0 && area - cm.area < (4 - 2 * sqrt(2.0)) * h * 2 * PI * rin);
    CHECK_EQ_INT(cm.embolised, ndet);
    CHECK_EQ_INT(cm.emboli, 1);
}

static void test_trigger(void)
{
    const double l1 = 2e-3, d1 = 10e-3, l2 = 10e-3, d2 = 15e-3, PI = 3.14159265358979323846;
    double he[2] = {1e-3, 0.5e-3}, a, poly;
    int k;
    for (k = 0; k < 2; k++) {
        sph_mesh m;
        int t, cnt, tagged = 0, hit = 0, n1, n2;
        CHECK_EQ_INT(sph_mesh_build_expansion(l1, d1, l2, d2, he[k], &m), SPH_OK);
        for (t = 0; t < m.nt; t++) tagged += m.region[t] == SPH_MESH_REGION_STEP;
        CHECK_EQ_INT(sph_clot_step_face(&m, 0.0, 1e-9, -1, &a), 0); /* the inlet disc */
        cnt = sph_clot_step_face(&m, l1, 1e-9, 9, &a);
        for (t = 0; t < m.nt; t++) hit += m.region[t] == 9;
        n1 = (int)ceil(PI * d1 / he[k] - 1e-9); n1 += n1 % 2; if (n1 < 12) n1 = 12;
        n2 = (int)ceil(PI * d2 / he[k] - 1e-9); n2 += n2 % 2; if (n2 < 12) n2 = 12;
        poly = 0.5 * n2 * 0.25 * d2 * d2 * sin(2 * PI / n2) - 0.5 * n1 * 0.25 * d1 * d1 * sin(2 * PI / n1);
        printf("  expansion, edges %g mm: %d step-face triangles (builder's STEP tag: %d), area %.6g mm^2, "
               "polygon annulus %.6g, pi (R2^2 - R1^2) %.6g (ratio %.5f)\n", he[k] * 1e3, cnt, tagged,
               a * 1e6, poly * 1e6, 0.25 * PI * (d2 * d2 - d1 * d1) * 1e6,
               a / (0.25 * PI * (d2 * d2 - d1 * d1)));
        CHECK_EQ_INT(cnt, tagged);
        CHECK_EQ_INT(hit, tagged);
        CHECK_NEAR(a / poly, 1.0, 1e-9);
        CHECK_NEAR(a / (0.25 * PI * (d2 * d2 - d1 * d1)), 1.0, 0.01);
        sph_mesh_free(&m);
    }
    {
        sph_mesh2d w;
        double len;
        int s, tagged = 0, cnt;
        CHECK_EQ_INT(sph_mesh2d_build_step(1e-3, 8e-3, 0.5e-3, 1e-3, 0.1e-3, &w), SPH_OK);
        for (s = 0; s < w.ns; s++) tagged += w.region[s] == SPH_MESH_REGION_STEP;
        cnt = sph_clot_step_face2d(&w, 1e-3, 1e-12, 9, &len);
        printf("  2D step: %d segments (STEP tag: %d), length %.6g mm (step height 0.5)\n", cnt,
               tagged, len * 1e3);
        CHECK_EQ_INT(cnt, tagged);
        CHECK_NEAR(len, 0.5e-3, 1e-15);
        CHECK_EQ_INT(sph_clot_step_face2d(&w, 0.0, 1e-12, -1, &len), 0); /* the inlet */
        sph_mesh2d_free(&w);
    }
}

/* The wall layer's reattachment: particles of a 3D lattice in a pipe of
 * radius R2 with u_x = (x - xr) past a corner eddy (u_x = xs - x > 0 for
 * x < xs), the layers deeper than the band flowing forward at speed 1:
 * the last sign change is xr (linear in x: exact between the bin
 * centres); 2D the same along the wall y = 0; none: 0; all back: the end. */
static void test_wallflow(void)
{
    const double dx = 1.0, R2 = 6.0, xs = 2.2, xr = 13.3;
    static double u[CAP][3];
    sph_clot_desc cd;
    sph_clot_wallflow f;
    int dim, i, j, k;
    for (dim = 2; dim <= 3; dim++) {
        double got, none, all;
        n = 0;
        for (i = 0; i < 30; i++)
            for (j = -6; j < 6; j++)
                for (k = dim == 2 ? 0 : -6; k < (dim == 2 ? 1 : 6); k++) {
                    double x = (i + 0.5) * dx, y = (j + 0.5) * dx + (dim == 2 ? 6 : 0);
                    double z = dim == 2 ? 0 : (k + 0.5) * dx, r = sqrt(y * y + z * z);
                    double dw = dim == 2 ? y : R2 - r;
                    if (dim == 3 && r >= R2) continue;
                    u[n][0] = dw < dx ? (x < xs ? xs - x : x - xr) : 1.0;
                    u[n][1] = u[n][2] = 0;
                    add(x, y, z, 0, 0);
                }
        memset(&cd, 0, sizeof cd);
        cd.dom.dim = dim; cd.dx = dx; cd.wall = dim == 2 ? 0 : R2;
        CHECK_EQ_INT(sph_clot_wallflow_init(&f, 0, dx, 30, dx), SPH_OK);
        sph_clot_wallflow_add(&f, &cd, n, (const double (*)[3])X, (const double (*)[3])u);
        sph_clot_wallflow_add(&f, &cd, n, (const double (*)[3])X, (const double (*)[3])u);
        got = sph_clot_wallflow_reattach(&f);
        for (i = 0; i < n; i++) u[i][0] = fabs(u[i][0]);
        sph_clot_wallflow_reset(&f);
        sph_clot_wallflow_add(&f, &cd, n, (const double (*)[3])X, (const double (*)[3])u);
        none = sph_clot_wallflow_reattach(&f);
        for (i = 0; i < n; i++) u[i][0] = -u[i][0];
        sph_clot_wallflow_reset(&f);
        sph_clot_wallflow_add(&f, &cd, n, (const double (*)[3])X, (const double (*)[3])u);
        all = sph_clot_wallflow_reattach(&f);
        printf("  wall layer %dD: reattachment %.6f (exact %.6f), no backflow %g, all back %g\n", dim,
               got, xr, none, all);
        CHECK_NEAR(got, xr, 1e-12);
        CHECK_NEAR(none, 0, 0);
        CHECK_NEAR(all, 30 * dx, 1e-12);
        sph_clot_wallflow_free(&f);
    }
    CHECK_EQ_INT(sph_clot_wallflow_init(&f, 0, 0, 30, dx), SPH_ERR_ARG);
}

int main(void)
{
    test_2d();
    test_flat(1.3, 0);
    test_flat(1.5, 0);
    test_flat(1.3, 0.1);
    test_3d();
    test_trigger();
    test_wallflow();
    return CHECK_DONE();
}
