/* sph_stasis.h - stasis measures of a cavity (the left atrial appendage,
 * thesis 5.2): the wall area where the shear rate stays low through a
 * cycle, a tracer's residual fraction (washout), the mean speed in a
 * region, a thrombus's share of it.
 *
 * Needs sph_mesh.h and sph_status.h beside it (layer 2); libc and libm.
 *
 * Use:
 *     #include "sph/sph_mesh_build.h"
 *     #include "sph/sph_stasis.h"
 *     double lo[3] = {0, 0, 0}, hi[3] = {1e-3, 1e-3, 1e-3}, x[1][3] = {{5e-4, 5e-4, 5e-4}};
 *     double ssr[1] = {2.0}, u[1][3] = {{0.01, 0, 0}}, c[1] = {1.0};  // [1/s], [m/s], [-]
 *     double plane[4] = {0, 0, 1, -2.5e-4};                            // z > 0.25 mm
 *     sph_mesh m; sph_stasis_wall w;
 *     if (sph_mesh_build_box(lo, hi, 5e-4, &m) == SPH_OK && sph_stasis_wall_init(&w, &m, -1) == SPH_OK) {
 *         sph_stasis_wall_add(&w, &m, 1, (const double (*)[3])x, ssr, 1e-3);
 *         printf("SSR < 5: %.2f of the wall now, %.2f throughout; speed %.3g m/s, tracer %.2f\n",
 *                sph_stasis_wall_fraction(&w, &m, 5.0, 0), sph_stasis_wall_fraction(&w, &m, 5.0, 1),
 *                sph_stasis_mean_speed(1, (const double (*)[3])x, (const double (*)[3])u, plane),
 *                sph_stasis_sum(1, (const double (*)[3])x, c, plane));
 *         sph_stasis_wall_free(&w);
 *     }
 *     sph_mesh_free(&m);
 *
 * Wall shear rate. The SSR at a wall triangle is that of the fluid
 * particle nearest its centroid (within reach [m], e.g. the kernel's 2h;
 * none within reach: the triangle is not counted, and reported in
 * w.unseen): the first layer sits dx/2 off the wall, where a no-slip
 * shear flow's rate is the wall's. The caller gives each particle's SSR
 * = sqrt(2 D:D) (sph_ops_shear_rate from the velocity gradient).
 * sph_stasis_wall_add takes a sample: each triangle's current SSR and its
 * largest since init (or sph_stasis_wall_reset, e.g. each cycle);
 * sph_stasis_wall_fraction gives the area fraction (of the triangles of
 * the chosen region, among those seen) whose SSR is below a threshold now
 * (throughout = 0) or at every sample since the reset (throughout = 1:
 * "SSR < 5 1/s throughout the cycle", the thesis's stasis measure, under
 * 5 % in sinus rhythm, over 55 % in fibrillation). The nearest particle
 * is found on a uniform grid of cells of size reach (built per sample).
 *
 * Regions. A half space n.x + d > 0 given as plane[4] = (n, d) (NULL:
 * all space): the appendage beyond its ostium's plane.
 * sph_stasis_sum: the sum of a per-particle value there (a tracer's
 * residual amount: residual fraction = sum now / sum at the start);
 * sph_stasis_mean_speed: the mean |u| over the particles there;
 * sph_stasis_flagged: the share of flagged particles there (occlusion),
 * their distance from a point (mean, largest), a column's mean and max.
 *
 * Units SI. Memory: sph_stasis_wall_init allocates per triangle and per
 * cell arrays; sph_stasis_wall_free releases them. No globals, no output.
 * Errors: SPH_ERR_ARG (no triangle in the region), SPH_ERR_NOMEM.
 *
 * History: 2026-12 first version (issue 17); 2026-12 sph_stasis_flagged.
 */
#ifndef SPH_STASIS_H
#define SPH_STASIS_H

#ifndef SPH_MESH_H
#include "sph_mesh.h"
#endif
#ifndef SPH_MESH_H
#error "sph_stasis.h needs sph_mesh.h and sph_status.h"
#endif

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct sph_stasis_wall {
    int nt, region;     /* the mesh's triangles; region counted (-1: all) */
    double *now, *max;  /* [nt] SSR [1/s]: the last sample, largest since reset (-1: unseen) */
    int *head, *next;   /* the sample's cell grid (per cell, per particle) */
    int ncell, cap_next;
    long samples;
    int unseen;         /* triangles of the region with no particle within reach, last sample */
} sph_stasis_wall;

static inline void sph_stasis_wall_free(sph_stasis_wall *w)
{
    free(w->now); free(w->max); free(w->head); free(w->next);
    memset(w, 0, sizeof *w);
}

static inline void sph_stasis_wall_reset(sph_stasis_wall *w)
{
    int t;
    for (t = 0; t < w->nt; t++) w->max[t] = -1;
    w->samples = 0;
}

/* For mesh m's triangles of region (a SPH_MESH_REGION_* tag; -1: every
 * triangle that is not an open port). */
static inline int sph_stasis_wall_init(sph_stasis_wall *w, const sph_mesh *m, int region)
{
    int t, k = 0;
    memset(w, 0, sizeof *w);
    for (t = 0; t < m->nt; t++)
        if (region < 0 ? m->cond[t] != SPH_MESH_PRESSURE && m->cond[t] != SPH_MESH_INLET
                       : m->region[t] == region) k++;
    if (!k) return SPH_ERR_ARG;
    w->nt = m->nt;
    w->region = region;
    w->now = (double *)malloc((size_t)m->nt * sizeof *w->now);
    w->max = (double *)malloc((size_t)m->nt * sizeof *w->max);
    if (!w->now || !w->max) { sph_stasis_wall_free(w); return SPH_ERR_NOMEM; }
    for (t = 0; t < m->nt; t++) w->now[t] = -1;
    sph_stasis_wall_reset(w);
    return SPH_OK;
}

static inline int sph__stasis_in(const sph_stasis_wall *w, const sph_mesh *m, int t)
{
    return w->region < 0 ? m->cond[t] != SPH_MESH_PRESSURE && m->cond[t] != SPH_MESH_INLET
                         : m->region[t] == w->region;
}

/* One sample: n particles at x [m] with shear rates ssr [1/s]; reach [m]. */
static inline int sph_stasis_wall_add(sph_stasis_wall *w, const sph_mesh *m, int n,
                                      const double (*x)[3], const double *ssr, double reach)
{
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    int nc[3], i, t, a, ncell;
    if (!(reach > 0) || m->nt != w->nt) return SPH_ERR_ARG;
    for (i = 0; i < m->nn; i++)
        for (a = 0; a < 3; a++) { lo[a] = fmin(lo[a], m->x[i][a]); hi[a] = fmax(hi[a], m->x[i][a]); }
    for (a = 0; a < 3; a++) {
        double span = hi[a] - lo[a] + 2 * reach;
        lo[a] -= reach;
        nc[a] = (int)(span / reach) + 1;
        if (nc[a] > 1024) nc[a] = 1024;      /* a coarser grid: still correct (searched to reach) */
    }
    ncell = nc[0] * nc[1] * nc[2];
    if (ncell > w->ncell) {
        int *h = (int *)realloc(w->head, (size_t)ncell * sizeof *h);
        if (!h) return SPH_ERR_NOMEM;
        w->head = h; w->ncell = ncell;
    }
    if (n > w->cap_next) {
        int *q = (int *)realloc(w->next, (size_t)n * sizeof *q);
        if (!q) return SPH_ERR_NOMEM;
        w->next = q; w->cap_next = n;
    }
    for (i = 0; i < ncell; i++) w->head[i] = -1;
    {
        double cs[3];
        for (a = 0; a < 3; a++) cs[a] = (hi[a] + 2 * reach - lo[a]) / nc[a];
        for (i = 0; i < n; i++) {
            int c[3], k;
            for (a = 0; a < 3; a++) {
                c[a] = (int)floor((x[i][a] - lo[a]) / cs[a]);
                if (c[a] < 0 || c[a] >= nc[a]) break;
            }
            if (a < 3) continue;                /* outside the walls' box: never nearest */
            k = (c[2] * nc[1] + c[1]) * nc[0] + c[0];
            w->next[i] = w->head[k];
            w->head[k] = i;
        }
        w->unseen = 0;
        for (t = 0; t < m->nt; t++) {
            double g[3] = {0, 0, 0}, best = reach * reach;
            int c[3], lo_c[3], hi_c[3], j = -1, q0, q1, q2;
            if (!sph__stasis_in(w, m, t)) continue;
            for (a = 0; a < 3; a++) {
                int k;
                for (k = 0; k < 3; k++) g[a] += m->x[m->tri[t][k]][a] / 3;
                c[a] = (int)floor((g[a] - lo[a]) / cs[a]);
                lo_c[a] = c[a] - 1 < 0 ? 0 : c[a] - 1;
                hi_c[a] = c[a] + 1 >= nc[a] ? nc[a] - 1 : c[a] + 1;
            }
            for (q2 = lo_c[2]; q2 <= hi_c[2]; q2++)
                for (q1 = lo_c[1]; q1 <= hi_c[1]; q1++)
                    for (q0 = lo_c[0]; q0 <= hi_c[0]; q0++) {
                        int p;
                        for (p = w->head[(q2 * nc[1] + q1) * nc[0] + q0]; p >= 0; p = w->next[p]) {
                            double d2 = 0;
                            for (a = 0; a < 3; a++) d2 += (x[p][a] - g[a]) * (x[p][a] - g[a]);
                            if (d2 < best) { best = d2; j = p; }
                        }
                    }
            if (j < 0) { w->now[t] = -1; w->unseen++; continue; }
            w->now[t] = ssr[j];
            if (ssr[j] > w->max[t]) w->max[t] = ssr[j];
        }
    }
    w->samples++;
    return SPH_OK;
}

/* Area fraction [-] of the region's seen triangles with SSR < thr [1/s]:
 * at the last sample (throughout = 0) or at every sample since the reset
 * (throughout = 1). 0 when nothing was seen. */
static inline double sph_stasis_wall_fraction(const sph_stasis_wall *w, const sph_mesh *m, double thr,
                                              int throughout)
{
    double below = 0, all = 0;
    int t;
    for (t = 0; t < w->nt && t < m->nt; t++) {
        double v = throughout ? w->max[t] : w->now[t];
        if (!sph__stasis_in(w, m, t) || v < 0) continue;
        all += m->area[t];
        if (v < thr) below += m->area[t];
    }
    return all > 0 ? below / all : 0.0;
}

static inline int sph__stasis_side(const double *plane, const double *x)
{
    return !plane || plane[0] * x[0] + plane[1] * x[1] + plane[2] * x[2] + plane[3] > 0;
}

/* Sum of c over the n particles on the plane's positive side (NULL: all). */
static inline double sph_stasis_sum(int n, const double (*x)[3], const double *c, const double *plane)
{
    double s = 0;
    int i;
    for (i = 0; i < n; i++)
        if (sph__stasis_side(plane, x[i])) s += c[i];
    return s;
}

/* Mean |u| [m/s] over the n particles on the plane's positive side (0 if none). */
static inline double sph_stasis_mean_speed(int n, const double (*x)[3], const double (*u)[3],
                                           const double *plane)
{
    double s = 0;
    int i, k = 0;
    for (i = 0; i < n; i++)
        if (sph__stasis_side(plane, x[i])) {
            s += sqrt(u[i][0] * u[i][0] + u[i][1] * u[i][1] + u[i][2] * u[i][2]);
            k++;
        }
    return k ? s / k : 0.0;
}

/* Over the particles on the plane's positive side (NULL: all): f[0] the
 * share of them flagged (a thrombus's occlusion: solid particles over the
 * appendage's), f[1], f[2] the flagged ones' mean and largest distance
 * from the point p [m] (where a clot sits and which way it grows: p the
 * apex), f[3], f[4] the mean and largest of c[i * stride] (c NULL: 0; a
 * species' column). All 0 where nothing is counted. */
static inline void sph_stasis_flagged(int n, const double (*x)[3], const unsigned char *flag,
                                      const double *c, int stride, const double *plane,
                                      const double p[3], double f[5])
{
    int i, k = 0, kf = 0;
    f[0] = f[1] = f[2] = f[3] = f[4] = 0;
    for (i = 0; i < n; i++) {
        if (!sph__stasis_side(plane, x[i])) continue;
        if (c) {
            double v = c[(size_t)i * stride];
            f[3] += v;
            if (!k || v > f[4]) f[4] = v;
        }
        k++;
        if (flag && flag[i]) {
            double d = sqrt((x[i][0] - p[0]) * (x[i][0] - p[0]) + (x[i][1] - p[1]) * (x[i][1] - p[1]) +
                            (x[i][2] - p[2]) * (x[i][2] - p[2]));
            f[1] += d, f[2] = d > f[2] ? d : f[2];
            kf++;
        }
    }
    if (k) f[0] = (double)kf / k, f[3] /= k;
    if (kf) f[1] /= kf;
}

#endif /* SPH_STASIS_H */
