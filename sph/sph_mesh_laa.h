/* sph_mesh_laa.h - a synthetic chicken-wing left atrial appendage: the
 * closed wall mesh (a tapered elliptic tube bent at a third of its length,
 * a rounded tip, a short atrial stub whose far face is a zero-pressure
 * opening), its sinus-rhythm wall motion, and the thesis's files for it
 * (boundary.inp and wall_K.txt, Appendix A).
 *
 * Needs sph_wallmotion.h, sph_mesh_io.h, sph_mesh.h and sph_status.h
 * beside it (layer 1); libc and libm. Every function is static inline.
 *
 * Use:
 *     #include "sph/sph_mesh_laa.h"
 *     sph_laa_desc d = {0}; sph_laa L; sph_error err;
 *     d.h = 1e-3;                                   // [m] triangle size
 *     if (sph_laa_build(&d, &L, &err) != SPH_OK ||
 *         sph_laa_write(&L, "out/laa_geo", 40, 0.86, 1, &err) != SPH_OK)
 *         fprintf(stderr, "%s\n", err.msg);
 *     else printf("%d triangles, appendage %.3g ml, contraction a_max %.3f\n",
 *                 L.mesh.nt, L.v_app * 1e6, L.a_max);
 *     sph_laa_free(&L);
 *
 * Geometry (defaults in brackets; the thesis's patient geometry is not
 * public, so these are the round figures for the commonest shape):
 * centre-line in the x-z plane, the ostium's centre at the origin, the
 * appendage along +z first; s the arc length from the ostium.
 *   - section: an ellipse, semi-axis a along y (out of the bend's plane),
 *     b in the bend's plane; a, b linear in s from the ostium's (10, 7 mm:
 *     20 x 14 mm) to the tip's (4, 3 mm) where the tip cap begins;
 *   - bend: the tangent turns by bend_deg (100) about y on a circular arc
 *     of radius bend_radius (8 mm, above the section's in-plane half width
 *     there, so the wall does not fold) centred at bend_at (1/3) of the
 *     centre-line;
 *   - tip: a half ellipsoid of semi-axes (a, b) of the tube's end and
 *     (a + b) / 2 along the centre-line; length (35 mm) is ostium to apex;
 *   - atrial stub: the ostium's section continued straight back (-z) by
 *     stub (5 mm); its far face, the opening, is SPH_MESH_PRESSURE (0 Pa,
 *     region SPH_MESH_REGION_OUTLET), the stub's wall ADHERENCE region
 *     SPH_MESH_REGION_WALL, the appendage's (s >= 0) ADHERENCE region
 *     SPH_MESH_REGION_SAC.
 * Rings of nodes normal to the centre-line about h apart, each with about
 * its perimeter / h nodes (a multiple of 4, at least 8: the tip's last
 * ring has 8, so no particle near the apex sees a fan of many near-
 * coplanar triangles, each of which would make a mirror), the bands
 * between rings zipped by angle, then every ridge between two zipped
 * triangles (an edge that bulges into the fluid: a particle over it has
 * no mirror from either face, sph_mirror.h) swapped for the quad's other
 * diagonal (sph__laa_band; the tip's convex cap is then ridge-free at
 * every phase, tests/test_mesh_laa.c); the opening a set of concentric rings
 * (of the ostium's count) and a centre node. Node order as
 * Appendix A writes it: the opening's nodes first (its rim included), then
 * every other node, so the wall files list nodes L.first .. nn - 1.
 *
 * Motion (sinus rhythm): node i moves toward its ring's centre-line point
 * c_i by the factor 1 - a f_i, x_i = c_i + (1 - a f_i) (x0_i - c_i) (along
 * the inward normal on a circular section; within the ellipse's
 * eccentricity on these), f_i = 1 - (1 - s_i / l)^2, l = length - cap,
 * rising from 0 at the ostium to 1 where the cap begins (with zero slope,
 * so it joins the cap's f = 1 smoothly), 1 on the cap (which shrinks
 * toward its base's centre: the tip moves the most); the stub (s < 0)
 * rests. (f = s / l cannot take 60 % off: the wide sections near the
 * ostium hold most of the volume; at most 54 % with the defaults.) The contraction a(t) = a_max (1 + cos(2 pi t / T)) / 2: most
 * contracted at t = 0, relaxed (largest) at T / 2, as the thesis's maximal
 * expansion at mid-cycle (Figure 67); a_max makes the appendage's volume
 * fall by volume_drop (0.6, thesis 5.2.2) of its largest. Atrial
 * fibrillation: the wall at rest (a = 0). desc.min_scale g_min > 0 floors
 * the factor, max(1 - a f_i, g_min), rounded over desc.floor_width w
 * (0.2: a parabola where |1 - a f_i - g_min| < w; the sharp max's kink in
 * s is a ridge of the wall, up to 37 deg at h = 1 mm, 17 rounded): the
 * distal sections stop at g_min of their rest size (without it the tip's
 * reach 24 %, one or two particles across at dx = 1 mm) and a_max grows
 * to keep the drop, above 1 if need be (searched in [0, 4]; the floor
 * keeps every g > 0, so no section inverts; without a floor a_max <= 1):
 * g_min 0.4: a_max 0.8368 (0.8142 sharp); 0.55 (examples/laa.c's default:
 * the tip's section 4.4 x 3.3 mm across at its smallest) 1.3732 (1.3004
 * sharp), every section from s = 6 mm on reaching g_min before
 * the most contracted instant and resting there until the relaxation
 * takes it back above; 0.65 cannot take 60 % off (55.7 % at a = 4).
 *
 * Units SI. Memory: sph_laa_build fills L (its mesh and per-node arrays);
 * sph_laa_free releases them. Errors: SPH_ERR_ARG (desc: a bend that
 * folds the wall, a drop the motion cannot reach), SPH_ERR_NOMEM,
 * SPH_ERR_MESH (the built mesh fails sph_mesh_check), SPH_ERR_IO (files),
 * with the reason in the sph_error.
 *
 * References: thesis 5.2.2 (60 % volume change, cycle 0.86 s), 5.2.3 and
 * Appendix A (files), 5.2.4 (the chicken wing, Table 3: 0.0215 s);
 * MODEL.md section 7.
 *
 * History: 2026-12 first version; 2026-12 desc.min_scale; 2026-12 a_max above 1
 * with a floor; 2026-12 ridges swapped out of the zipped bands
 * (desc.naive_zipper keeps them), the floor rounded (desc.floor_width).
 */
#ifndef SPH_MESH_LAA_H
#define SPH_MESH_LAA_H

#ifndef SPH_WALLMOTION_H
#include "sph_wallmotion.h"
#endif
#ifndef SPH_WALLMOTION_H
#error "sph_mesh_laa.h needs sph_wallmotion.h, sph_mesh_io.h, sph_mesh.h, sph_status.h"
#endif

typedef struct sph_laa_desc {
    double h;            /* [m] triangle size (> 0) */
    double ostium_a, ostium_b; /* [m] ostium semi-axes (0: 10 mm, 7 mm) */
    double tip_a, tip_b; /* [m] semi-axes where the tip cap begins (0: 4, 3 mm) */
    double length;       /* [m] centre-line, ostium to apex (0: 35 mm) */
    double bend_deg;     /* [deg] turn of the centre-line (0: 100) */
    double bend_at;      /* [-] the bend's middle, fraction of length (0: 1/3) */
    double bend_radius;  /* [m] centre-line radius in the bend (0: 8 mm) */
    double stub;         /* [m] atrial stub (0: 5 mm) */
    double volume_drop;  /* [-] sinus: fall of the appendage's volume (0: 0.6) */
    double min_scale;    /* [-] sinus: floor on a section's scale 1 - a f (0: none;
                            the tip otherwise shrinks to 24 % of its rest size) */
    double floor_width;  /* [-] the floor's rounding w: 1 - a f within w of
                            min_scale blends into it (0: 0.2; < 0: the sharp
                            max, whose kink is a ridge of up to 37 deg) */
    int naive_zipper;    /* 1: the bands zipped by angle alone, with the ridges
                            that leaves (the naive variant, for
                            tests/test_mesh_laa.c; 0: ridges swapped out) */
} sph_laa_desc;

typedef struct sph_laa {
    sph_laa_desc d;      /* defaults resolved */
    sph_mesh mesh;       /* at rest (relaxed: the largest appendage) */
    int first;           /* first node the wall files list (after the opening's) */
    double (*c)[3];      /* [nn] centre-line point of each node's ring [m] */
    double *f;           /* [nn] motion weight: 0 stub and ostium .. 1 tip */
    double *s;           /* [nn] centre-line coordinate of the ring [m] */
    double v_app;        /* [m^3] volume beyond the ostium at rest */
    double v_stub;       /* [m^3] the stub's volume */
    double a_max;        /* contraction giving volume_drop */
    double cap;          /* [m] tip cap's length along the centre-line */
    double tip[3];       /* [m] the apex at rest */
} sph_laa;

static inline void sph_laa_free(sph_laa *L)
{
    sph_mesh_free(&L->mesh);
    free(L->c); free(L->f); free(L->s);
    memset(L, 0, sizeof *L);
}

/* Centre-line point p and unit tangent t at arc length s (s < 0: the
 * stub, straight back along -z). */
static inline void sph__laa_line(const sph_laa_desc *d, double s, double p[3], double t[3])
{
    double th = d->bend_deg * SPH_MESH_PI / 180, R = d->bend_radius;
    double s1 = d->bend_at * d->length - 0.5 * th * R, s2 = s1 + th * R;
    p[1] = 0; t[1] = 0;
    if (s <= s1) { p[0] = 0; p[2] = s; t[0] = 0; t[2] = 1; return; }
    if (s <= s2) {
        double ph = (s - s1) / R;
        p[0] = R * (1 - cos(ph)); p[2] = s1 + R * sin(ph);
        t[0] = sin(ph); t[2] = cos(ph);
        return;
    }
    t[0] = sin(th); t[2] = cos(th);
    p[0] = R * (1 - cos(th)) + (s - s2) * t[0];
    p[2] = s1 + R * sin(th) + (s - s2) * t[2];
}

/* Adds a ring of nc nodes: centre p, in-plane axis e1 (bend plane, semi-
 * axis b), out-of-plane axis y (semi-axis a); records c, s, f. */
static inline int sph__laa_ring(sph_laa *L, const double p[3], const double t[3], double a,
                                double b, int nc, double s, double f, const double cc[3])
{
    double e1[3];
    int k, first = L->mesh.nn;
    e1[0] = t[2]; e1[1] = 0; e1[2] = -t[0];   /* t rotated by -90 deg about y */
    for (k = 0; k < nc; k++) {
        double ph = 2 * SPH_MESH_PI * k / nc, ca = cos(ph), sa = sin(ph);
        int i = sph_mesh_add_node(&L->mesh, p[0] + b * ca * e1[0], p[1] + a * sa,
                                  p[2] + b * ca * e1[2]);
        if (i < 0) return i;
    }
    for (k = first; k < L->mesh.nn; k++) {
        memcpy(L->c[k], cc, sizeof L->c[k]);
        L->s[k] = s; L->f[k] = f;
    }
    return first;
}

/* Is the edge q-r shared by triangles (p, q, r) and (q, r, s) a ridge seen
 * from c (a point inside the wall: the bands' centre-line)? It is when s
 * lies beyond the plane of p, q, r from c (the wall bulges into the
 * fluid there); 1e-9 of the edge's scale squared keeps coplanar pairs. */
static inline int sph__laa_ridge(const double *p, const double *q, const double *r, const double *s,
                                 const double *c)
{
    double u[3], v[3], nn[3], ds = 0, dc = 0, l2 = 0;
    int k;
    for (k = 0; k < 3; k++) u[k] = q[k] - p[k], v[k] = r[k] - p[k], l2 += u[k] * u[k] + v[k] * v[k];
    nn[0] = u[1] * v[2] - u[2] * v[1]; nn[1] = u[2] * v[0] - u[0] * v[2]; nn[2] = u[0] * v[1] - u[1] * v[0];
    for (k = 0; k < 3; k++) ds += nn[k] * (s[k] - q[k]), dc += nn[k] * (c[k] - q[k]);
    return (dc > 0 ? ds : -ds) < -1e-9 * l2 * sqrt(l2);
}

/* The band between ring r0 (n0 nodes) and the next ring r1 (n1 nodes),
 * both starting at angle 0: a zipper, n0 + n1 triangles, each a move on
 * one ring (mv 1: r0's next node, 0: r1's). First the move whose next
 * node comes first in angle (with n0 = n1 two per quad); then, where two
 * moves on different rings meet at a ridge (the edge they share bulges
 * into the fluid, seen from the rings' centres), the two are swapped: the
 * quad's other diagonal, which the same test sees as a valley. Each swap
 * adds volume, so the sweeps end; the first edge (node 0 to node 0) stays.
 * Why: the angle rule alone left ridges of up to 4.7 deg on the tip's
 * convex cap (rings of 12 and 8 nodes) and, at such a ridge, a particle
 * whose foot point falls in neither triangle has no mirror from them
 * (sph_mirror.h: convex edges) and nothing holds it off the wall there:
 * the sinus run lost a particle through one at t = 1.66 s (doc/laa.md). */
static inline int sph__laa_band(sph_laa *L, int r0, int n0, int r1, int n1, int region)
{
    sph_mesh *m = &L->mesh;
    unsigned char *mv = (unsigned char *)malloc((size_t)(n0 + n1));
    double c[3];
    int i = 0, j = 0, k, sweep, changed = 1;
    if (!mv) return SPH_ERR_NOMEM;
    for (k = 0; k < 3; k++) c[k] = 0.5 * (L->c[r0][k] + L->c[r1][k]);
    for (k = 0; k < n0 + n1; k++) {
        mv[k] = j == n1 || (i < n0 && (double)(i + 1) / n0 <= (double)(j + 1) / n1);
        if (mv[k]) i++; else j++;
    }
    for (sweep = 0; changed && sweep < 4 * (n0 + n1); sweep++)
        for (changed = 0, i = j = k = 0; k + 1 < n0 + n1; k++) {
            /* moves k, k + 1 from (i, j): (1, 0) share r0 + i + 1 - r1 + j, (0, 1) r0 + i - r1 + j + 1 */
            const double *a0 = m->x[r0 + i % n0], *a1 = m->x[r0 + (i + 1) % n0];
            const double *b0 = m->x[r1 + j % n1], *b1 = m->x[r1 + (j + 1) % n1];
            if (mv[k] != mv[k + 1] && !L->d.naive_zipper &&
                (mv[k] ? sph__laa_ridge(a0, a1, b0, b1, c) : sph__laa_ridge(b0, a0, b1, a1, c))) {
                mv[k] = (unsigned char)!mv[k], mv[k + 1] = (unsigned char)!mv[k + 1];
                changed = 1;
            }
            if (mv[k]) i++; else j++;
        }
    for (i = j = k = 0; k < n0 + n1; k++) {
        int t;
        if (mv[k]) {
            t = sph_mesh_add_tri(m, r0 + i, r0 + (i + 1) % n0, r1 + j % n1, SPH_MESH_ADHERENCE, NULL,
                                 region);
            i++;
        } else {
            t = sph_mesh_add_tri(m, r0 + i % n0, r1 + (j + 1) % n1, r1 + j, SPH_MESH_ADHERENCE, NULL,
                                 region);
            j++;
        }
        if (t < 0) { free(mv); return SPH_ERR_NOMEM; }
    }
    free(mv);
    return SPH_OK;
}

/* Nodes of a ring of semi-axes a, b: about h apart, a multiple of 4 (a
 * node on each axis), at least 8. */
static inline int sph__laa_count(double a, double b, double h)
{
    double per = SPH_MESH_PI * (3 * (a + b) - sqrt((3 * a + b) * (a + 3 * b))); /* Ramanujan */
    int n = 4 * (int)ceil(per / (4 * h));
    return n < 8 ? 8 : n;
}

/* The shape at contraction a (0: rest) into x[nn] (may be L's own mesh.x
 * only through a copy: x0 is read from L->mesh.x). */
static inline void sph_laa_shape(const sph_laa *L, double a, double (*x)[3])
{
    int i, k;
    double gm = L->d.min_scale, w = L->d.floor_width;
    for (i = 0; i < L->mesh.nn; i++) {
        double g = 1 - a * L->f[i];
        /* max(g, gm), rounded over |g - gm| < w (C1: a parabola meeting both
         * with their slopes), so that the sections stop at the floor without
         * a kink in s; the rest shape (g = 1 >= gm + w) keeps g = 1 */
        if (w > 0 && gm > 0 && g < gm + w) g = g <= gm - w ? gm : gm + (g - gm + w) * (g - gm + w) / (4 * w);
        else if (g < gm) g = gm;
        for (k = 0; k < 3; k++) x[i][k] = L->c[i][k] + g * (L->mesh.x[i][k] - L->c[i][k]);
    }
}

/* Appendage volume [m^3] at contraction a (mesh volume less the stub's). */
static inline double sph_laa_volume(const sph_laa *L, double a, double (*work)[3])
{
    sph_mesh m = L->mesh;
    double v;
    sph_laa_shape(L, a, work);
    m.x = work;
    v = sph_mesh_volume(&m);
    return v - L->v_stub;
}

/* Builds the rest mesh, the per-node motion data and a_max. L needs no
 * init; on failure it is freed and e says why. */
static inline int sph_laa_build(const sph_laa_desc *desc, sph_laa *L, sph_error *e)
{
    sph_laa_desc d;
    double th, ltube, p[3], t[3], zero[3] = {0, 0, 0}, (*work)[3] = NULL;
    int nc, nd, nr, ncap, k, j, st = SPH_OK, rim, prev, nprev, cap_cnt, apex;
    long nn_est;
    memset(L, 0, sizeof *L);
    sph_error_clear(e);
    d = desc ? *desc : L->d;
    if (!(d.ostium_a > 0)) d.ostium_a = 10e-3;
    if (!(d.ostium_b > 0)) d.ostium_b = 7e-3;
    if (!(d.tip_a > 0)) d.tip_a = 4e-3;
    if (!(d.tip_b > 0)) d.tip_b = 3e-3;
    if (!(d.length > 0)) d.length = 35e-3;
    if (!(d.bend_deg > 0)) d.bend_deg = 100;
    if (!(d.bend_at > 0)) d.bend_at = 1.0 / 3;
    if (!(d.bend_radius > 0)) d.bend_radius = 8e-3;
    if (!(d.stub > 0)) d.stub = 5e-3;
    if (!(d.volume_drop > 0)) d.volume_drop = 0.6;
    if (d.floor_width == 0) d.floor_width = 0.2;
    L->d = d;
    L->cap = 0.5 * (d.tip_a + d.tip_b);
    ltube = d.length - L->cap;
    th = d.bend_deg * SPH_MESH_PI / 180;
    {   /* the section's in-plane half width at the bend's inner side */
        double s1 = d.bend_at * d.length - 0.5 * th * d.bend_radius, bmax = d.ostium_b;
        if (!(d.h > 0) || !isfinite(d.h) || d.h > d.ostium_b || !(ltube > 0) || s1 < 0 ||
            s1 + th * d.bend_radius > ltube || d.bend_radius <= bmax * (1 + 1e-9) ||
            d.bend_deg >= 180 || d.volume_drop >= 1 || d.tip_a > d.ostium_a ||
            !(d.min_scale >= 0 && d.min_scale < 1) || !(d.floor_width < 1 - d.min_scale) ||
            d.tip_b > d.ostium_b)
            return sph_error_set(e, SPH_ERR_ARG, -1, "laa: bad desc (h %g m, the bend from "
                                 "s = %g to %g m of a %g m tube, radius %g m against the "
                                 "in-plane half width %g m, drop %g)", d.h, s1,
                                 s1 + th * d.bend_radius, ltube, d.bend_radius, bmax,
                                 d.volume_drop);
    }
    nc = sph__laa_count(d.ostium_a, d.ostium_b, d.h);   /* the opening's and the stub's rings */
    nd = (int)ceil(d.ostium_b / d.h);             /* opening rings */
    nr = (int)ceil((d.stub + ltube) / d.h);       /* tube bands */
    ncap = (int)ceil(0.5 * SPH_MESH_PI * 0.5 * (d.tip_a + d.tip_b) / d.h);
    if (ncap < 2) ncap = 2;
    nn_est = (long)nc * (nd + nr + ncap + 2) + 2;
    if (nn_est > 50000000L)
        return sph_error_set(e, SPH_ERR_ARG, -1, "laa: h %g m gives %ld nodes", d.h, nn_est);
    sph_mesh_init(&L->mesh);
    L->c = (double (*)[3])calloc((size_t)nn_est, sizeof *L->c);
    L->s = (double *)calloc((size_t)nn_est, sizeof *L->s);
    L->f = (double *)calloc((size_t)nn_est, sizeof *L->f);
    if (!L->c || !L->s || !L->f || sph_mesh_reserve(&L->mesh, (int)nn_est, 2 * (int)nn_est)) {
        sph_laa_free(L);
        return sph_error_set(e, SPH_ERR_NOMEM, -1, "laa: out of memory (%ld nodes)", nn_est);
    }
    /* the opening: centre node, nd - 1 inner rings, the rim (the stub's
     * first ring); p at s = -stub */
    sph__laa_line(&d, -d.stub, p, t);
    {
        int ctr = sph_mesh_add_node(&L->mesh, p[0], p[1], p[2]), r0;
        memcpy(L->c[ctr], p, sizeof p); L->s[ctr] = -d.stub; L->f[ctr] = 0;
        prev = -1;
        for (j = 1; j <= nd; j++) {
            double g = (double)j / nd;
            r0 = sph__laa_ring(L, p, t, g * d.ostium_a, g * d.ostium_b, nc, -d.stub, 0, p);
            if (r0 < 0) { st = r0; goto fail; }
            if (prev < 0) {
                for (k = 0; k < nc; k++)
                    if (sph_mesh_add_tri(&L->mesh, ctr, r0 + (k + 1) % nc, r0 + k,
                                         SPH_MESH_PRESSURE, zero, SPH_MESH_REGION_OUTLET) < 0) {
                        st = SPH_ERR_NOMEM; goto fail;
                    }
            } else {
                for (k = 0; k < nc; k++) {
                    int a = prev + k, b = prev + (k + 1) % nc, c = r0 + k, q = r0 + (k + 1) % nc;
                    if (sph_mesh_add_tri(&L->mesh, a, q, c, SPH_MESH_PRESSURE, zero,
                                         SPH_MESH_REGION_OUTLET) < 0 ||
                        sph_mesh_add_tri(&L->mesh, a, b, q, SPH_MESH_PRESSURE, zero,
                                         SPH_MESH_REGION_OUTLET) < 0) {
                        st = SPH_ERR_NOMEM; goto fail;
                    }
                }
            }
            prev = r0;
        }
        rim = prev;
        nprev = nc;
    }
    L->first = L->mesh.nn;
    /* the stub and the tube: rings at s_j, -stub < s_j <= ltube */
    for (j = 1; j <= nr; j++) {
        double s = -d.stub + (d.stub + ltube) * j / nr, a, b, f, g;
        /* a ring at the ostium exactly, so that the stub's wall ends there */
        int ost = (int)floor(d.stub / (d.stub + ltube) * nr + 0.5), r0, n1;
        if (ost < 1) ost = 1;
        if (j == ost) s = 0;
        g = s <= 0 ? 0 : s / ltube;
        a = d.ostium_a + g * (d.tip_a - d.ostium_a);
        b = d.ostium_b + g * (d.tip_b - d.ostium_b);
        f = s <= 0 ? 0 : 1 - (1 - s / ltube) * (1 - s / ltube);
        sph__laa_line(&d, s, p, t);
        n1 = sph__laa_count(a, b, d.h);
        r0 = sph__laa_ring(L, p, t, a, b, n1, s, f, p);
        if (r0 < 0) { st = r0; goto fail; }
        st = sph__laa_band(L, prev, nprev, r0, n1,
                           s <= 0 ? SPH_MESH_REGION_WALL : SPH_MESH_REGION_SAC);
        if (st) goto fail;
        prev = r0; nprev = n1;
    }
    /* the cap: rings at latitude phi_j, then the apex; all move toward the
     * cap's base centre (f = 1) */
    sph__laa_line(&d, ltube, p, t);
    cap_cnt = ncap;
    for (j = 1; j < cap_cnt; j++) {
        double ph = 0.5 * SPH_MESH_PI * j / cap_cnt, q[3];
        int r0, n1 = sph__laa_count(d.tip_a * cos(ph), d.tip_b * cos(ph), d.h);
        for (k = 0; k < 3; k++) q[k] = p[k] + L->cap * sin(ph) * t[k];
        r0 = sph__laa_ring(L, q, t, d.tip_a * cos(ph), d.tip_b * cos(ph), n1, ltube, 1, p);
        if (r0 < 0) { st = r0; goto fail; }
        st = sph__laa_band(L, prev, nprev, r0, n1, SPH_MESH_REGION_SAC);
        if (st) goto fail;
        prev = r0; nprev = n1;
    }
    for (k = 0; k < 3; k++) L->tip[k] = p[k] + L->cap * t[k];
    apex = sph_mesh_add_node(&L->mesh, L->tip[0], L->tip[1], L->tip[2]);
    if (apex < 0) { st = apex; goto fail; }
    memcpy(L->c[apex], p, sizeof p); L->s[apex] = ltube; L->f[apex] = 1;
    for (k = 0; k < nprev; k++)
        if (sph_mesh_add_tri(&L->mesh, prev + k, prev + (k + 1) % nprev, apex, SPH_MESH_ADHERENCE,
                             NULL, SPH_MESH_REGION_SAC) < 0) { st = SPH_ERR_NOMEM; goto fail; }
    (void)rim;
    sph_mesh_update(&L->mesh);
    if (sph_mesh_volume(&L->mesh) < 0) {    /* normals into the fluid */
        int tt;
        for (tt = 0; tt < L->mesh.nt; tt++) {
            int sw = L->mesh.tri[tt][1];
            L->mesh.tri[tt][1] = L->mesh.tri[tt][2]; L->mesh.tri[tt][2] = sw;
        }
        sph_mesh_update(&L->mesh);
    }
    st = sph_mesh_check(&L->mesh, 0, e);
    if (st) goto fail;
    /* the stub: a prism of the rim's polygon */
    {
        double area = 0;
        for (k = 0; k < nc; k++) {   /* polygon area in the x-y plane at z = -stub */
            const double *u = L->mesh.x[rim + k], *v = L->mesh.x[rim + (k + 1) % nc];
            area += 0.5 * (u[0] * v[1] - v[0] * u[1]);
        }
        L->v_stub = fabs(area) * d.stub;
    }
    work = (double (*)[3])malloc((size_t)L->mesh.nn * sizeof *work);
    if (!work) { st = SPH_ERR_NOMEM; goto fail; }
    L->v_app = sph_laa_volume(L, 0, work);
    {   /* a_max by bisection: V(a) falls monotonically in a */
        double lo = 0, hi = d.min_scale > 0 ? 4 : 1, want = (1 - d.volume_drop) * L->v_app;
        double v1 = sph_laa_volume(L, hi, work); /* (a > 1 only with a floor: no section inverts) */
        if (!(v1 < want)) {
            free(work);
            st = sph_error_set(e, SPH_ERR_ARG, -1, "laa: the motion cannot reduce the volume "
                               "by %g (at most %g)", d.volume_drop, 1 - v1 / L->v_app);
            goto fail;
        }
        for (k = 0; k < 60; k++) {
            double mid = 0.5 * (lo + hi);
            if (sph_laa_volume(L, mid, work) > want) lo = mid; else hi = mid;
        }
        L->a_max = 0.5 * (lo + hi);
    }
    free(work);
    return SPH_OK;
fail:
    {
        sph_error keep;
        if (e) keep = *e;
        sph_laa_free(L);
        if (e) {
            *e = keep;
            if (e->status == SPH_OK) sph_error_set(e, st, -1, "laa: build: %s", sph_status_str(st));
        }
    }
    return st;
}

/* Contraction at time t [s] of a cycle T [s]: a_max (1 + cos(2 pi t / T)) / 2. */
static inline double sph_laa_contraction(const sph_laa *L, double t, double T)
{
    return L->a_max * 0.5 * (1 + cos(2 * SPH_MESH_PI * t / T));
}

/* Writes dir/boundary.inp (the shape at t = 0) and dir/wall_K.txt, K = 0 ..
 * nfiles - 1 at t = K T / nfiles (nodes first .. nn - 1); sinus = 0
 * writes the wall at rest (fibrillation: every file the rest shape, the
 * boundary file too). dir must exist. */
static inline int sph_laa_write(const sph_laa *L, const char *dir, int nfiles, double T,
                                int sinus, sph_error *e)
{
    char path[512];
    sph_mesh m;
    int k, st;
    if (nfiles < 2 || !(T > 0))
        return sph_error_set(e, SPH_ERR_ARG, -1, "laa: write: nfiles %d, T %g s", nfiles, T);
    m = L->mesh;
    m.x = (double (*)[3])malloc((size_t)L->mesh.nn * sizeof *m.x);
    m.plane = (double (*)[4])malloc((size_t)L->mesh.nt * sizeof *m.plane);
    m.area = (double *)malloc((size_t)L->mesh.nt * sizeof *m.area);
    if (!m.x || !m.plane || !m.area) {
        free(m.x); free(m.plane); free(m.area);
        return sph_error_set(e, SPH_ERR_NOMEM, -1, "laa: write: out of memory");
    }
    sph_laa_shape(L, sinus ? sph_laa_contraction(L, 0, T) : 0, m.x);
    snprintf(path, sizeof path, "%s/boundary.inp", dir);
    st = sph_mesh_write_boundary(path, &m, e);
    for (k = 0; st == SPH_OK && k < nfiles; k++) {
        sph_laa_shape(L, sinus ? sph_laa_contraction(L, k * T / nfiles, T) : 0, m.x);
        st = sph_wallmotion_write(dir, k, &m, L->first, e);
    }
    free(m.x); free(m.plane); free(m.area);
    return st;
}

#endif /* SPH_MESH_LAA_H */
