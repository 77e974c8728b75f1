/* test_mirror_ridge.c - ridge mirrors (sph_mirror.h desc.ridges).
 *
 * Two planes meeting along the x axis at z = 0, z = -k |y| (k = tan 10
 * deg), fluid above, each side two triangles: for k > 0 a ridge (the wall
 * bulges into the fluid), k < 0 a valley, k = 0 one flat wall. A particle
 * above the edge at (x, 0, delta), delta = 0.1 h: its foot point on either
 * plane falls on the other side of the edge, outside that triangle, so
 * the thesis's rule gives it no mirror however small delta is (the naive
 * variant: 0 mirrors); with ridges = 1 it gets one, at (x, 0, -delta): p
 * reflected in its nearest wall point q = (x, 0, 0), exactly. The valley
 * (both feet inside: two mirrors) and the flat wall (one, the coplanar
 * pair made one) are the same with and without, and so is a particle off
 * the edge (its foot inside one face). Particles farther than the range
 * from every wall get none.
 */
#include "sph/sph_mirror.h"
#include "tests/check.h"

static int roof(double k, sph_mesh *m)
{
    const double L = 4e-3, W = 3e-3;
    int t;
    sph_mesh_init(m);
    sph_mesh_add_node(m, 0, 0, 0); sph_mesh_add_node(m, L, 0, 0);         /* the edge: 0, 1 */
    sph_mesh_add_node(m, 0, W, -k * W); sph_mesh_add_node(m, L, W, -k * W);   /* y > 0: 2, 3 */
    sph_mesh_add_node(m, 0, -W, -k * W); sph_mesh_add_node(m, L, -W, -k * W); /* y < 0: 4, 5 */
    sph_mesh_add_tri(m, 0, 1, 3, SPH_MESH_ADHERENCE, NULL, 0);
    sph_mesh_add_tri(m, 0, 3, 2, SPH_MESH_ADHERENCE, NULL, 0);
    sph_mesh_add_tri(m, 0, 5, 1, SPH_MESH_ADHERENCE, NULL, 0);
    sph_mesh_add_tri(m, 0, 4, 5, SPH_MESH_ADHERENCE, NULL, 0);
    sph_mesh_update(m);
    for (t = 0; t < m->nt; t++) if (!(m->plane[t][2] > 0)) return 1; /* normals up, into the fluid */
    return 0;
}

/* Mirrors of the particles x[0..n-1]; y: the first particle's first mirror. */
static int mirrors(const sph_mesh *m, int ridges, int n, const double (*x)[3], int *cnt, double y[3])
{
    sph_mirror sm;
    sph_mirror_desc md = {0};
    sph_error e;
    double xx[16][3];
    int i, st;
    md.h = 1e-3; md.ridges = ridges;
    sph_mirror_init(&sm);
    if ((st = sph_mirror_setup(&sm, &md, m)) != SPH_OK) return st;
    for (i = 0; i < n; i++) memcpy(xx[i], x[i], sizeof xx[i]);
    st = sph_mirror_generate(&sm, n, xx, 16, &e);
    for (i = 0; i < n; i++) cnt[i] = 0;
    for (i = 0; st == SPH_OK && i < sm.n; i++) cnt[sm.src[i]]++;
    for (i = 0; st == SPH_OK && i < sm.n; i++)
        if (sm.src[i] == 0) { memcpy(y, xx[n + i], 3 * sizeof *y); break; }
    sph_mirror_free(&sm);
    return st;
}

int main(void)
{
    const double k = tan(10 * 3.14159265358979323846 / 180), h = 1e-3, dl = 0.1 * h;
    const double x[3][3] = {{2e-3, 0, 0.1e-3}, {2e-3, 1e-3, 0.3e-3}, {2e-3, 0, 2.5e-3}};
    const double kk[3] = {k, -k, 0};
    const char *name[3] = {"ridge", "valley", "flat"};
    int c0[3], c1[3], j;
    double y0[3] = {0, 0, 0}, y1[3] = {0, 0, 0};
    printf("ridge mirrors: planes z = -k |y|, k = tan 10 deg; particles at y = 0, z = %.2g h, y = 1 mm "
           "z = 0.3 mm, y = 0, z = 2.5 h\n", dl / h);
    for (j = 0; j < 3; j++) {
        sph_mesh m;
        CHECK_EQ_INT(roof(kk[j], &m), 0);
        CHECK_EQ_INT(mirrors(&m, 0, 3, x, c0, y0), SPH_OK);
        CHECK_EQ_INT(mirrors(&m, 1, 3, x, c1, y1), SPH_OK);
        printf("  %-6s  thesis's rule: %d %d %d mirrors   ridges: %d %d %d; first at z = %.3g h\n", name[j],
               c0[0], c0[1], c0[2], c1[0], c1[1], c1[2], (c1[0] ? y1[2] : 0) / h);
        if (j == 0) {                    /* the ridge: none by the rule, one at (x, 0, -delta) */
            CHECK_EQ_INT(c0[0], 0);
            CHECK_EQ_INT(c1[0], 1);
            CHECK_NEAR(y1[0], x[0][0], 1e-18);
            CHECK_NEAR(y1[1], 0.0, 1e-18);
            CHECK_NEAR(y1[2], -x[0][2], 1e-18);
        } else {                         /* the valley, the flat wall: unchanged */
            CHECK_EQ_INT(c1[0], c0[0]);
            CHECK_EQ_INT(c0[0], j == 1 ? 2 : 1);
            CHECK(!memcmp(y0, y1, sizeof y0));
        }
        CHECK_EQ_INT(c0[1], 1);          /* off the edge: its own face's mirror */
        CHECK_EQ_INT(c1[1], 1);
        CHECK_EQ_INT(c0[2] + c1[2], 0);  /* beyond the range 2h */
        sph_mesh_free(&m);
    }
    return CHECK_DONE();
}
