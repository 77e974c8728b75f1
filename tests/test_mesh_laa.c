/* test_mesh_laa.c - sph_mesh_laa.h, the synthetic chicken-wing appendage:
 *   - the mesh passes every check (closed, oriented, no degenerate or
 *     duplicate triangle) at two triangle sizes;
 *   - its figures against the desc, measured on the mesh: the ostium
 *     ring's extents (20 x 14 mm), the centre-line's length ostium to apex
 *     (the sum of the ring centres' distances, 35 mm), the turn between
 *     the first and last tangent (100 deg), the opening planar at z =
 *     -stub with its normal into the fluid along +z, its area against the
 *     ellipse's (to the polygon's deficit);
 *   - the sinus motion: the appendage's volume at a_max against (1 - 0.6)
 *     of the rest's (bisection, to 1e-9), volume monotonic in a, stub and
 *     opening nodes at rest, the contraction a f zero at the ostium and
 *     a_max on the cap;
 *   - the files: boundary.inp and 40 wall_K.txt written, read back by
 *     sph_mesh_read_boundary and sph_wallmotion_open (the jump check at
 *     dx = 0.4 mm passes), played at t = T / 2: the relaxed shape; at 0:
 *     the most contracted, the mesh volume there against the stub + the
 *     contracted appendage.
 *   - no ridge on the tip's cap: over the 40 shapes of a cycle (floor
 *     0.55 and none), no edge of the cap bulges into the fluid (the
 *     opposite vertex of one triangle behind the other's plane), and a
 *     point a quarter h off each cap edge, along the mean of its two
 *     normals, lies over some triangle (it would get a mirror,
 *     sph_mirror.h); the naive zipper (desc.naive_zipper: the bands by
 *     angle alone) fails both (its ridges of up to 4.7 deg at h = 1 mm:
 *     a particle there has no mirror from either face).
 * Writes under out/test/laa/<pid>/.
 */
#include <sys/stat.h>
#include <unistd.h>
#include "sph/sph_mesh_laa.h"
#include "tests/check.h"

static void figures(double h)
{
    sph_laa_desc d;
    sph_laa L;
    sph_error e;
    double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL, len = 0;
    double (*w)[3], vprev, area = 0, zmin = HUGE_VAL, zmax = -HUGE_VAL, t0[3] = {0, 0, 1}, t1[3];
    double pc[3] = {0, 0, 0}, moved_max = 0, apex_move, cang;
    int i, t, st, mono = 1, rest_ok = 1, nring = 0, k;
    memset(&d, 0, sizeof d);
    d.h = h;
    st = sph_laa_build(&d, &L, &e);
    CHECK_EQ_INT(st, SPH_OK);
    if (st) { printf("  %s\n", e.msg); return; }
    CHECK_EQ_INT(sph_mesh_check(&L.mesh, 0, &e), SPH_OK);
    {   /* no node in many triangles: a pole fan of near-coplanar facets
         * gives a particle near it one mirror per facet (more than the
         * 16 of SPH_MIRROR_MAX_PER_PARTICLE once the tip contracts) */
        int *val = (int *)calloc((size_t)L.mesh.nn, sizeof *val), vmax = 0;
        for (t = 0; t < L.mesh.nt; t++)
            for (k = 0; k < 3; k++) val[L.mesh.tri[t][k]]++;
        for (i = L.first; i < L.mesh.nn; i++) if (val[i] > vmax) vmax = val[i];
        printf("  h %.1f mm: at most %d triangles at a wall node\n", h * 1e3, vmax);
        CHECK(vmax <= 10);
        free(val);
    }
    /* the ostium ring: nodes with s = 0 */
    for (i = 0; i < L.mesh.nn; i++)
        if (L.s[i] == 0 && i >= L.first) {
            if (L.mesh.x[i][0] < xmin) xmin = L.mesh.x[i][0];
            if (L.mesh.x[i][0] > xmax) xmax = L.mesh.x[i][0];
            if (L.mesh.x[i][1] < ymin) ymin = L.mesh.x[i][1];
            if (L.mesh.x[i][1] > ymax) ymax = L.mesh.x[i][1];
        }
    /* centre-line: distinct ring centres with s >= 0 in order, then the apex */
    for (i = L.first; i < L.mesh.nn; i++) {
        const double *c = L.c[i];
        if (L.s[i] < 0) continue;
        if (nring && c[0] == pc[0] && c[1] == pc[1] && c[2] == pc[2]) continue;
        if (nring) len += sqrt((c[0] - pc[0]) * (c[0] - pc[0]) + (c[1] - pc[1]) * (c[1] - pc[1]) +
                               (c[2] - pc[2]) * (c[2] - pc[2]));
        memcpy(pc, c, sizeof pc);
        nring++;
    }
    len += sqrt((L.tip[0] - pc[0]) * (L.tip[0] - pc[0]) + (L.tip[2] - pc[2]) * (L.tip[2] - pc[2]));
    for (k = 0; k < 3; k++) t1[k] = (L.tip[k] - pc[k]) / L.cap;
    cang = t0[0] * t1[0] + t0[1] * t1[1] + t0[2] * t1[2];
    for (t = 0; t < L.mesh.nt; t++)
        if (L.mesh.cond[t] == SPH_MESH_PRESSURE) {
            int j;
            area += L.mesh.area[t];
            for (j = 0; j < 3; j++) {
                double z = L.mesh.x[L.mesh.tri[t][j]][2];
                if (z < zmin) zmin = z;
                if (z > zmax) zmax = z;
            }
            CHECK_NEAR(L.mesh.plane[t][2], 1.0, 1e-12);   /* into the fluid: +z */
        }
    printf("  h %.1f mm: %d nodes, %d triangles; ostium %.2f x %.2f mm, centre-line %.2f mm "
           "(chords), turn %.2f deg, opening at z %.3f..%.3f mm, area %.2f mm^2 "
           "(ellipse %.2f)\n", h * 1e3, L.mesh.nn, L.mesh.nt, (ymax - ymin) * 1e3,
           (xmax - xmin) * 1e3, len * 1e3, acos(cang) * 180 / SPH_MESH_PI, zmin * 1e3, zmax * 1e3,
           area * 1e6, SPH_MESH_PI * 10 * 7.0);
    CHECK_NEAR(ymax - ymin, 20e-3, 1e-9);       /* a node at phi = 90 deg */
    CHECK_NEAR(xmax - xmin, 14e-3, 1e-9);       /* at 0 and 180 deg */
    CHECK_NEAR(len, 35e-3, 0.01 * 35e-3);       /* chords of the arc and the cap line */
    CHECK_NEAR(acos(cang) * 180 / SPH_MESH_PI, 100.0, 1e-9);
    CHECK_NEAR(zmin, -5e-3, 1e-15);
    CHECK_NEAR(zmax, -5e-3, 1e-15);
    CHECK(area < SPH_MESH_PI * 70e-6 && area > 0.98 * SPH_MESH_PI * 70e-6);
    /* the motion */
    w = (double (*)[3])malloc((size_t)L.mesh.nn * sizeof *w);
    vprev = L.v_app;
    for (k = 1; k <= 10; k++) {
        double v = sph_laa_volume(&L, L.a_max * k / 10, w);
        mono &= v < vprev;
        vprev = v;
    }
    sph_laa_shape(&L, L.a_max, w);
    for (i = 0; i < L.mesh.nn; i++) {
        double dd = sqrt((w[i][0] - L.mesh.x[i][0]) * (w[i][0] - L.mesh.x[i][0]) +
                         (w[i][1] - L.mesh.x[i][1]) * (w[i][1] - L.mesh.x[i][1]) +
                         (w[i][2] - L.mesh.x[i][2]) * (w[i][2] - L.mesh.x[i][2]));
        if (dd > moved_max) moved_max = dd;
        if (L.s[i] <= 0) rest_ok &= dd == 0;
    }
    apex_move = sqrt((w[L.mesh.nn - 1][0] - L.tip[0]) * (w[L.mesh.nn - 1][0] - L.tip[0]) +
                     (w[L.mesh.nn - 1][2] - L.tip[2]) * (w[L.mesh.nn - 1][2] - L.tip[2]));
    printf("  appendage %.3f ml at rest, %.3f ml at a_max %.4f (ratio %.6f); largest node move "
           "%.2f mm; stub %.3f ml\n", L.v_app * 1e6, sph_laa_volume(&L, L.a_max, w) * 1e6,
           L.a_max, sph_laa_volume(&L, L.a_max, w) / L.v_app, moved_max * 1e3, L.v_stub * 1e6);
    CHECK_NEAR(sph_laa_volume(&L, L.a_max, w) / L.v_app, 0.4, 1e-9);
    CHECK(mono);
    CHECK(rest_ok);
    /* the contraction (move / distance from the centre-line) is a f: zero
     * on the stub and at the ostium, a_max on the cap; the apex moves
     * a_max cap (the largest move is where a f times the section peaks) */
    CHECK_NEAR(apex_move, L.a_max * L.cap, 1e-12);
    {
        double cmax = 0, cost = 0;
        for (i = L.first; i < L.mesh.nn - 1; i++) {
            double r0 = 0, r1 = 0, c;
            for (k = 0; k < 3; k++) {
                r0 += (L.mesh.x[i][k] - L.c[i][k]) * (L.mesh.x[i][k] - L.c[i][k]);
                r1 += (w[i][k] - L.c[i][k]) * (w[i][k] - L.c[i][k]);
            }
            c = 1 - sqrt(r1 / r0);
            if (c > cmax) cmax = c;
            if (L.s[i] == 0 && c > cost) cost = c;
        }
        CHECK_NEAR(cmax, L.a_max, 1e-12);
        CHECK(cost == 0);
    }
    {   /* the stub alone: the closed mesh's volume at rest less the appendage */
        CHECK_NEAR(sph_mesh_volume(&L.mesh) - L.v_app, L.v_stub, 1e-12 * L.v_stub);
        CHECK_NEAR(L.v_stub, area * 5e-3, 1e-9 * L.v_stub);   /* prism on the opening's polygon */
    }
    free(w);
    sph_laa_free(&L);
}


typedef struct { int a, b, t; } edge_t;
static int edge_cmp(const void *p, const void *q)
{
    const edge_t *x = (const edge_t *)p, *y = (const edge_t *)q;
    return x->a != y->a ? (x->a > y->a) - (x->a < y->a) : (x->b > y->b) - (x->b < y->b);
}

/* Over the 40 shapes of a cycle: the cap's ridges (count over the shapes,
 * largest angle between the two normals [deg]) and its edges whose off-
 * edge point lies over no triangle; the ridges elsewhere (reported). */
static void ridge_count(const sph_laa *L, int *n_cap, double *ang_cap, int *n_gap, int *n_tube,
                        double *ang_tube)
{
    sph_mesh m = L->mesh;
    int ne = 3 * m.nt, k, t, q, ph;
    edge_t *E = (edge_t *)malloc((size_t)ne * sizeof *E);
    double smax = 0;
    for (k = 0; k < m.nn; k++) if (L->s[k] > smax) smax = L->s[k];
    m.x = (double (*)[3])malloc((size_t)m.nn * sizeof *m.x);
    m.plane = (double (*)[4])malloc((size_t)m.nt * sizeof *m.plane);
    m.area = (double *)malloc((size_t)m.nt * sizeof *m.area);
    m.vel = NULL;
    for (t = 0; t < m.nt; t++)
        for (k = 0; k < 3; k++) {
            int a = m.tri[t][k], b = m.tri[t][(k + 1) % 3];
            E[3 * t + k].a = a < b ? a : b; E[3 * t + k].b = a < b ? b : a; E[3 * t + k].t = t;
        }
    qsort(E, (size_t)ne, sizeof *E, edge_cmp);
    *n_cap = *n_gap = *n_tube = 0; *ang_cap = *ang_tube = 0;
    for (ph = 0; ph < 40; ph++) {
        sph_laa_shape(L, sph_laa_contraction(L, ph * 0.86 / 40, 0.86), m.x);
        sph_mesh_update(&m);
        for (q = 0; q + 1 < ne; q++) {
            const edge_t *e1 = &E[q], *e2 = &E[q + 1];
            int t1 = e1->t, t2 = e2->t, opp = -1, cap = 1, over = 0;
            double dd, c, ang, pt[3], nm[3], len = 0;
            if (e1->a != e2->a || e1->b != e2->b) continue;
            for (k = 0; k < 3; k++) {
                int v = m.tri[t2][k];
                if (v != e1->a && v != e1->b) opp = v;
                cap &= L->s[m.tri[t1][k]] >= smax * (1 - 1e-12) && L->s[v] >= smax * (1 - 1e-12);
            }
            dd = m.plane[t1][0] * m.x[opp][0] + m.plane[t1][1] * m.x[opp][1] +
                 m.plane[t1][2] * m.x[opp][2] + m.plane[t1][3];
            c = m.plane[t1][0] * m.plane[t2][0] + m.plane[t1][1] * m.plane[t2][1] +
                m.plane[t1][2] * m.plane[t2][2];
            ang = acos(c > 1 ? 1 : c) * 180 / SPH_MESH_PI;
            if (dd < -1e-9 * L->d.h) {
                if (cap) { (*n_cap)++; if (ang > *ang_cap) *ang_cap = ang; }
                else { (*n_tube)++; if (ang > *ang_tube) *ang_tube = ang; }
            }
            if (!cap) continue;
            for (k = 0; k < 3; k++) nm[k] = m.plane[t1][k] + m.plane[t2][k], len += nm[k] * nm[k];
            for (k = 0; k < 3; k++)
                pt[k] = 0.5 * (m.x[e1->a][k] + m.x[e1->b][k]) + 0.25 * L->d.h * nm[k] / sqrt(len);
            for (t = 0; t < m.nt && !over; t++) { /* the cap's triangles (and the band below) */
                double xi[3], d; int in;
                if (L->s[m.tri[t][0]] < smax - 2 * L->d.h) continue;
                d = sph_mesh_foot(&m, t, pt, xi, &in);
                over = in && d >= 0 && d < 2.82 * L->d.h;
            }
            *n_gap += !over;
        }
    }
    free(E); free(m.x); free(m.plane); free(m.area);
}

static void ridges(double h)
{
    int naive, fl;
    for (fl = 0; fl < 2; fl++)
        for (naive = 1; naive >= 0; naive--) {
            sph_laa_desc d;
            sph_laa L;
            sph_error e;
            int nc, ng, nt, st;
            double ac, at;
            memset(&d, 0, sizeof d);
            d.h = h; d.min_scale = fl ? 0.55 : 0; d.naive_zipper = naive;
            st = sph_laa_build(&d, &L, &e);
            CHECK_EQ_INT(st, SPH_OK);
            if (st) { printf("  %s\n", e.msg); continue; }
            ridge_count(&L, &nc, &ac, &ng, &nt, &at);
            printf("  h %.1f mm, floor %.2f, %-12s cap: %3d ridges (largest %.1f deg), %3d edges with "
                   "no triangle under; elsewhere %d ridges (largest %.1f deg); 40 shapes\n", h * 1e3,
                   d.min_scale, naive ? "naive zipper" : "ridges out", nc, ac, ng, nt, at);
            if (naive) { CHECK(nc > 0); CHECK(ng > 0); }
            else { CHECK_EQ_INT(nc, 0); CHECK_EQ_INT(ng, 0); }
            sph_laa_free(&L);
        }
}

static void files(void)
{
    char dir[128], path[200];
    sph_laa_desc d;
    sph_laa L;
    sph_mesh m;
    sph_wallmotion wm;
    sph_wallmotion_desc wd;
    sph_error e;
    const double T = 0.86;
    int st, i;
    snprintf(dir, sizeof dir, "out/test/laa/%ld", (long)getpid());
    mkdir("out", 0777); mkdir("out/test", 0777); mkdir("out/test/laa", 0777); mkdir(dir, 0777);
    memset(&d, 0, sizeof d);
    d.h = 1e-3;
    CHECK_EQ_INT(sph_laa_build(&d, &L, &e), SPH_OK);
    st = sph_laa_write(&L, dir, 40, T, 1, &e);
    CHECK_EQ_INT(st, SPH_OK);
    if (st) { printf("  %s\n", e.msg); sph_laa_free(&L); return; }
    snprintf(path, sizeof path, "%s/boundary.inp", dir);
    st = sph_mesh_read_boundary(path, NULL, &m, &e);
    CHECK_EQ_INT(st, SPH_OK);
    if (st) { printf("  %s\n", e.msg); sph_laa_free(&L); return; }
    CHECK_EQ_INT(m.nn, L.mesh.nn);
    CHECK_EQ_INT(m.nt, L.mesh.nt);
    memset(&wd, 0, sizeof wd);
    wd.dir = dir; wd.nfiles = 40; wd.dt_wall = 0.0215; wd.dx = 0.4e-3;
    st = sph_wallmotion_open(&wm, &wd, &m, &e);
    CHECK_EQ_INT(st, SPH_OK);
    if (st == SPH_OK) {
        double vr, v0;
        CHECK_EQ_INT(wm.first, L.first);
        printf("  files: %d moving nodes of %d, largest move between files %.3f mm (%.2f dx at "
               "0.4 mm)\n", wm.nn, m.nn, wm.jump * 1e3, wm.jump / 0.4e-3);
        CHECK_EQ_INT(sph_wallmotion_apply(&wm, &m, 0.5 * T, &e), SPH_OK);
        vr = sph_mesh_volume(&m);
        CHECK_NEAR(vr, L.v_app + L.v_stub, 1e-9 * vr);       /* relaxed at T / 2 */
        CHECK_EQ_INT(sph_wallmotion_apply(&wm, &m, 3 * T, &e), SPH_OK);
        v0 = sph_mesh_volume(&m);
        CHECK_NEAR(v0 - L.v_stub, 0.4 * L.v_app, 1e-6 * L.v_app);  /* contracted at 0 (3T) */
        printf("  played back: volume %.3f ml at T/2, %.3f ml at 3T\n", vr * 1e6, v0 * 1e6);
        {
            double umax = 0;
            int imax = 0;
            for (i = 0; i < 40; i++) {
                sph_wallmotion_apply(&wm, &m, (i + 0.5) * 0.0215, &e);
                if (wm.umax > umax) { umax = wm.umax; imax = i; }
            }
            printf("  fastest node %.2f mm/s, in the interval from %.4f s\n", umax * 1e3,
                   imax * 0.0215);
        }
        sph_wallmotion_free(&wm);
    }
    sph_mesh_free(&m);
    sph_laa_free(&L);
}

/* desc.min_scale: no section shrinks below the floor (each node's distance
 * to its centre-line point at a_max against its rest distance), the drop
 * still reached; a floor that cannot reach it is refused. */
static void floor_scale(void)
{
    sph_laa_desc d = {0};
    sph_laa L;
    sph_error e;
    double (*w)[3], gmin = HUGE_VAL;
    int i, k;
    d.h = 1e-3; d.min_scale = 0.4;
    CHECK_EQ_INT(sph_laa_build(&d, &L, &e), SPH_OK);
    w = (double (*)[3])malloc((size_t)L.mesh.nn * sizeof *w);
    CHECK(w != NULL);
    if (!w) { sph_laa_free(&L); return; }
    CHECK_NEAR(sph_laa_volume(&L, L.a_max, w) / L.v_app, 0.4, 1e-9);
    sph_laa_shape(&L, L.a_max, w);
    for (i = 0; i < L.mesh.nn; i++) {
        double r0 = 0, r1 = 0;
        for (k = 0; k < 3; k++) {
            r0 += (L.mesh.x[i][k] - L.c[i][k]) * (L.mesh.x[i][k] - L.c[i][k]);
            r1 += (w[i][k] - L.c[i][k]) * (w[i][k] - L.c[i][k]);
        }
        if (r0 > 1e-12 && sqrt(r1 / r0) < gmin) gmin = sqrt(r1 / r0);
    }
    printf("  floor 0.4: a_max %.4f, smallest section scale %.6f at a_max\n", L.a_max, gmin);
    CHECK_NEAR(gmin, 0.4, 1e-12);
    free(w);
    sph_laa_free(&L);
    d.min_scale = 0.55;    /* the example's floor: a_max above 1 (the floor keeps every g > 0) */
    CHECK_EQ_INT(sph_laa_build(&d, &L, &e), SPH_OK);
    w = e.status == SPH_OK ? (double (*)[3])malloc((size_t)L.mesh.nn * sizeof *w) : NULL;
    if (w) {
        double r = sph_laa_volume(&L, L.a_max, w) / L.v_app;
        printf("  floor 0.55: a_max %.4f, volume at a_max / rest %.6f\n", L.a_max, r);
        CHECK(L.a_max > 1);
        CHECK_NEAR(r, 0.4, 1e-9);
        free(w);
    }
    sph_laa_free(&L);
    d.min_scale = 0.65;                    /* 55.7 % at most (a <= 4) */
    CHECK_EQ_INT(sph_laa_build(&d, &L, &e), SPH_ERR_ARG);
    CHECK(strstr(e.msg, "at most") != NULL);
    d.min_scale = 1;
    CHECK_EQ_INT(sph_laa_build(&d, &L, &e), SPH_ERR_ARG);
}

int main(void)
{
    printf("synthetic chicken-wing appendage:\n");
    figures(1e-3);
    figures(0.5e-3);
    files();
    floor_scale();
    ridges(1e-3);
    ridges(0.5e-3);
    return CHECK_DONE();
}
