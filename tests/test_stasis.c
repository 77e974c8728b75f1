/* test_stasis.c - the stasis measures (sph_stasis.h) on constructed fields
 * with known answers.
 *
 * A box [0, LX] x [0, LY] x [0, LZ] meshed at dx (sph_mesh_build_box), the
 * particles a lattice at (i + 1/2) dx. Each particle's SSR is set to
 * G x / LX: the triangles whose nearest particle has SSR < thr are exactly
 * those with centroid x below thr LX / G (thr LX / G on a lattice plane
 * between cells), so the wall area fraction below thr is, from the box's
 * faces alone, (xc 2 (LY + LZ) + LY LZ) / (2 (LX LY + LX LZ + LY LZ)),
 * xc = thr LX / G (the face x = 0 all below, x = LX none). Two samples,
 * G1 then G2 < G1: "now" follows the second, "throughout" the first (the
 * largest). The walls' region filter (the open ports excluded by default,
 * one region only), a triangle beyond reach (unseen), the tracer sum and
 * the mean speed in a half space: u = (U x / LX, 0, 0) over z > LZ / 2 has
 * mean |u| U / 2 exactly on the symmetric lattice, and a tracer of 1 on
 * the particles with x < LX / 4 sums to a quarter of them; flagged where
 * that tracer is 1, their share of z > LZ / 2 is 1/4 and their farthest
 * from the origin the corner particle's; with c = x (stride 3) its mean
 * there LX / 2 and its max LX - dx / 2; two flagged particles at known
 * distances give the mean distance.
 */
#include "sph/sph_mesh_build.h"
#include "sph/sph_stasis.h"
#include "tests/check.h"

int main(void)
{
    const double LX = 8e-3, LY = 4e-3, LZ = 2e-3, dx = 0.5e-3, G1 = 20, G2 = 8, thr = 5, U = 0.02;
    double lo[3] = {0, 0, 0}, hi[3], (*x)[3], (*u)[3], *ssr, *c, plane[4] = {0, 0, 1, 0};
    int nx = 16, ny = 8, n = 16 * 8 * 4, i, t; /* nz = 4 */
    sph_mesh m;
    sph_stasis_wall w;
    double tot, f1, f2, fa, xc, all_area = 0;
    hi[0] = LX; hi[1] = LY; hi[2] = LZ;
    plane[3] = -LZ / 2;
    x = (double (*)[3])malloc((size_t)n * sizeof *x);
    u = (double (*)[3])calloc((size_t)n, sizeof *u);
    ssr = (double *)malloc((size_t)n * sizeof *ssr);
    c = (double *)calloc((size_t)n, sizeof *c);
    CHECK(x && u && ssr && c);
    if (!x || !u || !ssr || !c) return CHECK_DONE();
    for (i = 0; i < n; i++) {
        x[i][0] = (i % nx + 0.5) * dx;
        x[i][1] = (i / nx % ny + 0.5) * dx;
        x[i][2] = (i / (nx * ny) + 0.5) * dx;
        u[i][0] = U * x[i][0] / LX;
        c[i] = x[i][0] < LX / 4;
    }
    CHECK_EQ_INT(sph_mesh_build_box(lo, hi, dx, &m), SPH_OK);
    for (t = 0; t < m.nt; t++) all_area += m.area[t];
    tot = 2 * (LX * LY + LX * LZ + LY * LZ);
    CHECK_NEAR(all_area, tot, 1e-12 * tot);
    /* the ports (x = 0 inlet, x = LX outlet of the box builder) made walls */
    for (t = 0; t < m.nt; t++) m.cond[t] = SPH_MESH_ADHERENCE;
    CHECK_EQ_INT(sph_stasis_wall_init(&w, &m, -1), SPH_OK);
    for (i = 0; i < n; i++) ssr[i] = G1 * x[i][0] / LX;
    CHECK_EQ_INT(sph_stasis_wall_add(&w, &m, n, (const double (*)[3])x, ssr, 2 * dx), SPH_OK);
    for (i = 0; i < n; i++) ssr[i] = G2 * x[i][0] / LX;
    CHECK_EQ_INT(sph_stasis_wall_add(&w, &m, n, (const double (*)[3])x, ssr, 2 * dx), SPH_OK);
    CHECK_EQ_INT(w.unseen, 0);
    xc = thr * LX / G1;                                   /* 2 mm: a lattice plane */
    f1 = (xc * 2 * (LY + LZ) + LY * LZ) / tot;
    xc = thr * LX / G2;                                   /* 5 mm */
    f2 = (xc * 2 * (LY + LZ) + LY * LZ) / tot;
    fa = sph_stasis_wall_fraction(&w, &m, thr, 1);
    printf("  SSR < %g: throughout %.6f (exact %.6f), now %.6f (exact %.6f)\n", thr, fa, f1,
           sph_stasis_wall_fraction(&w, &m, thr, 0), f2);
    CHECK_NEAR(fa, f1, 1e-12);
    CHECK_NEAR(sph_stasis_wall_fraction(&w, &m, thr, 0), f2, 1e-12);
    /* reset: the next sample alone */
    sph_stasis_wall_reset(&w);
    CHECK_EQ_INT(sph_stasis_wall_add(&w, &m, n, (const double (*)[3])x, ssr, 2 * dx), SPH_OK);
    CHECK_NEAR(sph_stasis_wall_fraction(&w, &m, thr, 1), f2, 1e-12);
    sph_stasis_wall_free(&w);
    /* one region: the face x = 0 alone (tagged), every SSR below */
    for (t = 0; t < m.nt; t++) m.region[t] = m.plane[t][0] > 0.99 ? SPH_MESH_REGION_SAC : SPH_MESH_REGION_WALL;
    CHECK_EQ_INT(sph_stasis_wall_init(&w, &m, SPH_MESH_REGION_SAC), SPH_OK);
    CHECK_EQ_INT(sph_stasis_wall_add(&w, &m, n, (const double (*)[3])x, ssr, 2 * dx), SPH_OK);
    CHECK_NEAR(sph_stasis_wall_fraction(&w, &m, thr, 1), 1.0, 1e-12);
    CHECK_NEAR(sph_stasis_wall_fraction(&w, &m, 1e-9, 1), 0.0, 1e-12);
    sph_stasis_wall_free(&w);
    /* the x = LX face an open port: excluded; particles only at x < LX / 2: that face's
     * neighbours unseen within reach, and not counted */
    for (t = 0; t < m.nt; t++) m.cond[t] = m.plane[t][0] < -0.99 ? SPH_MESH_PRESSURE : SPH_MESH_ADHERENCE;
    CHECK_EQ_INT(sph_stasis_wall_init(&w, &m, -1), SPH_OK);
    for (i = 0; i < n; i++) ssr[i] = 0;
    {
        int k = 0;
        for (i = 0; i < n; i++)
            if (x[i][0] < LX / 2) { memcpy(x[k], x[i], sizeof x[k]); k++; }
        CHECK_EQ_INT(sph_stasis_wall_add(&w, &m, k, (const double (*)[3])x, ssr, 2 * dx), SPH_OK);
        printf("  half the box filled: %d triangles unseen of %d\n", w.unseen, m.nt);
        CHECK(w.unseen > 0);
        CHECK_NEAR(sph_stasis_wall_fraction(&w, &m, thr, 1), 1.0, 1e-12);
    }
    sph_stasis_wall_free(&w);
    /* no triangle in the region */
    CHECK_EQ_INT(sph_stasis_wall_init(&w, &m, 99), SPH_ERR_ARG);
    /* the region measures (x was compacted: rebuild the lattice) */
    for (i = 0; i < n; i++) {
        x[i][0] = (i % nx + 0.5) * dx;
        x[i][1] = (i / nx % ny + 0.5) * dx;
        x[i][2] = (i / (nx * ny) + 0.5) * dx;
    }
    CHECK_NEAR(sph_stasis_mean_speed(n, (const double (*)[3])x, (const double (*)[3])u, plane), U / 2,
               1e-12 * U);
    CHECK_NEAR(sph_stasis_sum(n, (const double (*)[3])x, c, NULL), n / 4.0, 1e-12);
    CHECK_NEAR(sph_stasis_sum(n, (const double (*)[3])x, c, plane), n / 8.0, 1e-12);
    printf("  mean speed %.6g m/s (exact %.6g), tracer %.0f of %d\n",
           sph_stasis_mean_speed(n, (const double (*)[3])x, (const double (*)[3])u, plane), U / 2,
           sph_stasis_sum(n, (const double (*)[3])x, c, NULL), n);
    {
        unsigned char *fl = (unsigned char *)malloc((size_t)n), two[3] = {1, 1, 0};
        double f[5], o[3] = {0, 0, 0}, y[3][3] = {{1e-3, 0, 1e-3}, {0, 2e-3, 1e-3}, {0, 0, -1e-3}};
        double far = sqrt(pow(LX / 4 - dx / 2, 2) + pow(LY - dx / 2, 2) + pow(LZ - dx / 2, 2));
        for (i = 0; i < n; i++) fl[i] = c[i] > 0;
        sph_stasis_flagged(n, (const double (*)[3])x, fl, x[0], 3, plane, o, f);
        printf("  flagged: share %.6f (1/4), farthest %.6g m (%.6g), x mean %.6g (%.6g) max %.6g (%.6g)\n",
               f[0], f[2], far, f[3], LX / 2, f[4], LX - dx / 2);
        CHECK_NEAR(f[0], 0.25, 1e-15);
        CHECK_NEAR(f[2], far, 1e-15);
        CHECK_NEAR(f[3], LX / 2, 1e-15);
        CHECK_NEAR(f[4], LX - dx / 2, 1e-15);
        sph_stasis_flagged(3, (const double (*)[3])y, two, NULL, 1, plane + 0 * 4, o, f); /* z > LZ / 2 */
        CHECK_NEAR(f[0], 0.0, 0); /* none above 1 mm */
        plane[3] = 0;                                    /* z > 0: the two */
        sph_stasis_flagged(3, (const double (*)[3])y, two, NULL, 1, plane, o, f);
        CHECK_NEAR(f[0], 1.0, 1e-15);
        CHECK_NEAR(f[1], (sqrt(2.0) + sqrt(5.0)) / 2 * 1e-3, 1e-18);
        CHECK_NEAR(f[2], sqrt(5.0) * 1e-3, 1e-18);
        sph_stasis_flagged(3, (const double (*)[3])y, two, NULL, 1, NULL, o, f); /* all space: 2 of 3 */
        CHECK_NEAR(f[0], 2.0 / 3, 1e-15);
        CHECK(f[3] == 0 && f[4] == 0);
        free(fl);
    }
    sph_mesh_free(&m);
    free(x); free(u); free(ssr); free(c);
    return CHECK_DONE();
}
