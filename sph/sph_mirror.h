/* sph_mirror.h - mirror particles at triangle (3D) and segment (2D) walls:
 * generation through a virtual grid, the wall conditions on the mirrors'
 * fields (velocity, scalars, PPE coefficients), escaped-particle check.
 *
 * Needs sph_mesh.h (3D walls), sph_mesh2d.h (2D walls), sph_cells.h
 * (neighbour-search domain) and sph_status.h beside it; libc and libm
 * otherwise. Every function is static inline (no IMPLEMENTATION macro).
 * Optional OpenMP: the per-particle loops run in parallel and give the same
 * mirrors, in the same order, for any number of threads.
 *
 * Use (one time step, 3D; 2D: sph_mirror_setup2d with a sph_mesh2d):
 *     #include "sph/sph_mesh_build.h"              // the walls (a box)
 *     #include "sph/sph_mesh_fill.h"               // a fluid lattice in it
 *     #include "sph/sph_cells.h"
 *     double dx = 1e-3, lo[3] = {0, 0, 0}, hi[3] = {1e-2, 1e-2, 1e-2}; // [m]
 *     int nf, nm, cap, i, st;
 *     double (*x)[3] = NULL, (*u)[3], *V;          // fluid rows first, mirrors after
 *     sph_mesh mesh;
 *     sph_mesh_fill_desc fd = {0};
 *     sph_mesh_init(&mesh);
 *     if (sph_mesh_build_box(lo, hi, dx, &mesh) != SPH_OK) return 1;
 *     fd.dx = dx;
 *     if (sph_mesh_fill(&mesh, &fd, &nf, &x) != SPH_OK) return 1;  // a fluid lattice
 *     sph_mirror_desc md = {0};
 *     md.h = 1.3 * dx;                                 // [m]
 *     sph_mirror sm; sph_error me;
 *     sph_mirror_init(&sm);
 *     sph_mirror_setup(&sm, &md, &mesh);        // once, and after walls move
 *     sph_cells_desc cd = {0};
 *     sph_mirror_cells_desc(&sm, &cd);          // box padded 2h beyond walls
 *     sph_cells c;
 *     sph_cells_init(&c, &cd);
 *     // each step; x needs room for cap >= nf + nm rows:
 *     cap = nf;
 *     while ((st = sph_mirror_generate(&sm, nf, x, cap, &me)) == SPH_ERR_CAPACITY) {
 *         cap = nf + sm.err_count;                      // mirrors needed
 *         x = (double (*)[3])realloc(x, (size_t)cap * sizeof *x);
 *     }
 *     nm = sm.n;                                        // mirrors at x[nf + k]
 *     u = (double (*)[3])calloc((size_t)cap, sizeof *u);
 *     V = (double *)malloc((size_t)cap * sizeof *V);
 *     for (i = 0; i < nf; i++) V[i] = dx * dx * dx;    // [m^3]
 *     sph_cells_build(&c, nf + nm, (const double (*)[3])x);
 *     sph_mirror_fill_velocity(&sm, nf, u);            // u'(u_src, wall rule)
 *     sph_mirror_copy(&sm, nf, sizeof *V, V);          // V, m, rho: copied
 *     // sph_mirror_fill_scalar(&sm, nf, injured, cw, C); // 2 C_w - C there
 *     // sph_mirror_ppe_coef(&sm, rho0, ma, mb);          // psi' = a psi + b, then
 *     // sph_ppe_setup(&ppe, nf, nm, c.nb_start, c.nb, x, V, sm.src, ma, mb);
 *     if (sph_mirror_escaped(&sm, nf, (const double (*)[3])x, &me) != SPH_OK)
 *         fprintf(stderr, "%s\n", me.msg);             // names particle me.index
 *     printf("%d fluid particles, %d mirrors\n", nf, nm);
 *     sph_cells_free(&c); sph_mirror_free(&sm); sph_mesh_free(&mesh);
 *     free(x); free(u); free(V);
 *
 * The rule (thesis 3.4 steps 4-5; MODEL.md section 4). A fluid particle S
 * at signed distance 0 <= d < range (default 2h, the kernel support) from a
 * wall's plane whose foot point x_I = x_S - d n lies inside the closed
 * triangle (segment) gets one mirror S' at x_S' = 2 x_I - x_S = x_S - 2 d n,
 * carrying S's index (src) and the wall's index (wall); the wall's
 * condition decides the mirror's fields (below). Hence:
 *   - concave edges and corners (fluid inside the angle, e.g. inside a box):
 *     one mirror per wall whose foot test passes: two at an edge, three at
 *     a box corner. The diagonal image (reflected in both planes) is NOT
 *     made by default: the thesis's rule makes none, so the kernel sum
 *     there is short by the part of the support behind both walls (2D box
 *     corner, h = 1.3 dx: 4.6 %; 3D box corner 11.4 %, edge 4.4 %:
 *     tests/test_isph_cavity.c; tests/test_mirror_wall.c). desc.corners =
 *     1 adds corner images: for each pair (and, in 3D, triple) of mutually
 *     orthogonal no-slip walls (ADHERENCE, VELOCITY) that both mirror S,
 *     one more mirror at x_S - 2 sum_k d_k n_k (S reflected in each of
 *     them), which continues a lattice across both walls: the kernel sum
 *     at the corner is then the bulk's. Their fields: PPE Neumann (a = 1,
 *     b = 0); a scalar 2 C_w - C when an odd number of its walls are
 *     Dirichlet, else C (reflection in each wall in turn); the velocity u
 *     for a pair, 2 mean(u_w) - u for a triple: the reflections in turn
 *     give u + 2 (u_w2 - u_w1) in one order and its mirror in the other,
 *     which agree when the walls move alike (u exactly for two walls at
 *     rest); where they differ (a lid's corner, where the velocity jumps)
 *     the image takes the mean of the orders. Corners with a slip wall,
 *     an inlet or an outlet, and walls not at right angles, get no image.
 *     A corner image records its first wall in sm.wall[k] and the others
 *     in sm.wall2[k][0..1] (-1 for plain mirrors).
 *   - convex edges and corners (fluid outside the angle, the tip of a
 *     step): a particle whose foot point falls outside every wall gets no
 *     mirror; next to such an edge some mirrors of the two faces overlap.
 *     desc.ridges = 1 (3D) adds one: when the nearest no-slip wall within
 *     range (nearest point q on its closed triangle, p on its fluid side)
 *     made no mirror (q on an edge or vertex where the faces meet at a
 *     ridge, the wall bulging into the fluid), a mirror at 2 q - p (p
 *     reflected in q) of that wall's condition. Without it a particle
 *     over a faceted wall's ridge has no mirror however near it comes,
 *     and nothing holds it off the wall (doc/laa.md: the appendage's
 *     escapes; tests/test_mirror_ridge.c). Off by default: the thesis's
 *     rule.
 *   - coplanar walls (a flat face split into triangles, a straight outline
 *     split into segments): a foot point on a shared edge or vertex lies in
 *     every triangle that touches it (the inside test is closed, tolerance
 *     1e-12 in barycentric coordinates, as sph_mesh_foot). Of candidates
 *     whose planes agree (normals within coplanar_tol, offsets within
 *     coplanar_tol x range) only the first, the lowest wall index, is kept:
 *     the mirror is the same point, so a second one would double count.
 *   - a particle with d < 0 (behind the wall: escaped) gets no mirror from
 *     that wall; d = 0 gives a mirror on top of its source.
 *   Curved walls are faceted: next to a facet edge on the concave side
 *   (inside a pipe) both facets mirror the particle; that and the missing
 *   diagonal images are the wall treatment's accuracy, reported by the
 *   tests.
 *
 * Virtual grid (thesis 3.4 and footnote 4, Step 2). sph_mirror_setup lays
 * cubic (square) cells of side `cell` (default range) over the walls'
 * bounding box padded by range, and registers each wall in every cell that
 * its range-thickened bounding box touches and whose centre lies within
 * range + half the cell diagonal of its plane. A particle tests only the
 * walls of its own cell, so the cost is O(N) cell look-ups plus O(particles
 * near walls x walls per cell), not O(N x walls) (bench/bench_mirror.c).
 * Empty cells are classified once, inside or outside the walls, by a flood
 * fill over face-connected empty cells and one winding number per
 * component (the thesis's cell types 1-4: wall cells = types 2-3). The grid
 * is fixed until the next setup: when walls move, call setup again.
 *
 * Mirror contract (sph_ops.h, sph_ppe.h): fluid particles first, then the
 * mirrors: generate writes mirror k at x[n_fluid + k]; sm.src[k] is its
 * source. The neighbour search must cover the mirrors: its domain has to
 * extend 2h (range) beyond every wall; sph_mirror_cells_desc sets that box.
 * Fields on mirrors, from their sources (k < sm.n, s = src[k]):
 *   velocity (sph_mirror_fill_velocity), by the wall's condition:
 *     SPH_MESH_ADHERENCE  u' = 2 u_w - u,  u_w = vel[t] + val[t]
 *     SPH_MESH_VELOCITY   u' = 2 u_w - u,  u_w = val[t]
 *     SPH_MESH_SLIP       u' = u - 2 ((u - u_w) . n) n,  u_w = vel + val
 *     SPH_MESH_PRESSURE   u' = u (copied)
 *     SPH_MESH_INLET      u' = u_in = val[t] (prescribed; desc
 *                         inlet_dirichlet = 1: u' = 2 u_in - u instead)
 *   scalars (sph_mirror_fill_scalar): copied (zero normal flux), or
 *     C' = 2 C_w - C on the walls of one region (Dirichlet: the injured
 *     wall trigger of the species, thesis 4.2).
 *   anything copied (sph_mirror_copy): mass, density, volume, viscosity.
 *   PPE (sph_mirror_ppe_coef): psi' = a psi + b, a = 1, b = 0 on every wall
 *     but SPH_MESH_PRESSURE: a = -1, b = 2 p_w / rho0 (Dirichlet).
 * Why 2 u_w - u: the wall point x_I is the midpoint of S and S', and the
 * kernel weighs both alike there, so the interpolated velocity at the wall
 * is the mean of the pair: u_w (tests/test_mirror_wall.c, no slip).
 *
 * Conventions: SI units; positions rows of double[3] (2D: z = 0 kept);
 * walls' inward unit normals and signed distance n.p + d > 0 in the fluid
 * (sph_mesh.h); indices 0-based. Wall values are copied from the mesh at
 * setup: a change of conditions or values needs a new setup too.
 *
 * Memory: the set owns the grid, the per-wall table and the mirror index
 * arrays (src, wall), grown as needed and reused by later calls; the
 * caller owns every per-particle array (x, u, V, ...) and passes arrays of
 * n_fluid + sm.n rows; sph_mirror_ppe_coef writes the caller's a[sm.n],
 * b[sm.n]. sph_mirror_free releases what the set owns. The mesh is read
 * only during setup.
 *
 * Errors: int status; details in the caller's sph_error (may be NULL; index
 * the particle, msg one line naming it) and the numbers to act on in plain
 * fields of the set: sm.err_count, sm.err_wall, sm.err_dist:
 *   SPH_ERR_ARG       bad desc (h <= 0, range <= 0), n_fluid < 0, cap < n,
 *                     no setup, or a grid above SPH_MIRROR_MAX_CELLS cells
 *   SPH_ERR_NAN       a non-finite particle coordinate (index) or node
 *   SPH_ERR_CAPACITY  n_fluid + mirrors > cap (err_count = mirrors needed; no
 *                     row of x is written, sm.n = 0), or a particle with
 *                     more than SPH_MIRROR_MAX_PER_PARTICLE mirrors (index)
 *   SPH_ERR_NOMEM     an allocation failed
 *   SPH_ERR_ESCAPE    sph_mirror_escaped (closed walls),
 *                     sph_mirror_escaped_open (walls cut by a periodic axis:
 *                     near-wall test only) and sph_mirror_escaped_ball
 *                     (either, testing only who left a ball): index of
 *                     the first escaped particle, err_count of all,
 *                     err_wall and err_dist the wall and signed distance
 *
 * Configuration macros:
 *   SPH_MIRROR_MAX_CELLS         virtual-grid cap (default 1 << 26 cells)
 *   SPH_MIRROR_MAX_PER_PARTICLE  mirrors of one particle (default 16)
 *
 * References: thesis section 3.4 (mirror particles, virtual grid, cell
 * types, "x_S' = 2 x_I - x_S"), section 3.6 Steps 2, 4, 11, 14 (virtual
 * grid; mirrors regenerated after every move), section 4.2 and Figure 17
 * (species mirrors, injured wall); MODEL.md section 4; Baerentzen & Aanaes (2005) IEEE TVCG 11:243
 * (angle-weighted pseudo-normal, for the escape sign); Ericson, Real-Time
 * Collision Detection (2005) 5.1.5 (closest point on a triangle).
 *
 * History: 2026-12 first version; 2026-12 errors as sph_error (was
 * sph_mirror_error), its count, wall and distance as sm.err_count,
 * sm.err_wall, sm.err_dist; 2026-12 corner images (desc.corners,
 * sm.wall2); 2026-12 sph_mirror_escaped_ball (the escape check of the
 * particles that left their wall-free ball, sm.tested); 2026-12 ridge
 * mirrors (desc.ridges); 2026-12 sph_mirror_move_scale (a move kept off
 * the walls); 2026-12 generate tests only the walls whose prism meets the
 * particle's cell (sm.cell_mwall), the same mirrors.
 */
#ifndef SPH_MIRROR_H
#define SPH_MIRROR_H

#ifndef SPH_STATUS_H
#include "sph_status.h"
#endif
#ifndef SPH_STATUS_H
#error "sph_mirror.h needs sph_status.h (copy it beside this header)"
#endif
#ifndef SPH_MESH_H
#include "sph_mesh.h"
#endif
#ifndef SPH_MESH_H
#error "sph_mirror.h needs sph_mesh.h (copy it beside this header)"
#endif
#ifndef SPH_MESH2D_H
#include "sph_mesh2d.h"
#endif
#ifndef SPH_MESH2D_H
#error "sph_mirror.h needs sph_mesh2d.h (copy it beside this header)"
#endif
#ifndef SPH_CELLS_H
#include "sph_cells.h"
#endif
#ifndef SPH_CELLS_H
#error "sph_mirror.h needs sph_cells.h (copy it beside this header)"
#endif

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef SPH_MIRROR_MAX_CELLS
#define SPH_MIRROR_MAX_CELLS (1L << 26)
#endif
#ifndef SPH_MIRROR_MAX_PER_PARTICLE
#define SPH_MIRROR_MAX_PER_PARTICLE 16
#endif

/* Settings; zero means the documented default. */
typedef struct sph_mirror_desc {
    double h;            /* [m] smoothing length (> 0) */
    double range;        /* [m] mirror distance: 0 <= d < range (0: 2h) */
    double cell;         /* [m] virtual-grid cell side (0: range) */
    double coplanar_tol; /* [-] planes this close are one (0: 1e-9) */
    int inlet_dirichlet; /* 0: inlet mirrors carry u_in; 1: 2 u_in - u */
    int corners;         /* 1: corner images at concave right-angled corners
                            of no-slip walls (below); 0: none, the thesis's
                            rule */
    int ridges;          /* 1: ridge mirrors (3D, below); 0: none, the
                            thesis's rule */
} sph_mirror_desc;

/* One wall (triangle or segment) as the set keeps it (copied at setup). */
typedef struct sph_mirror_wall {
    double n[4];     /* unit inward normal n[0..2], signed distance n.p + n[3] */
    double e[3][4];  /* 3D: barycentric coordinate of the foot point of p on
                        vertex k = e[k].p + e[k][3]; 2D: e[0] gives the
                        segment parameter in [0, 1] the same way */
    double v[3][3];  /* [m] vertices (2D: v[0] = a, v[1] = b) */
    double ang[3];   /* [rad] interior angles at the vertices (3D) */
    double uw[3];    /* [m/s] velocity the condition uses (u_w or u_in) */
    double pw;       /* [Pa] outlet pressure (SPH_MESH_PRESSURE) */
    int cond, region, ok; /* ok = 0: degenerate, never mirrors */
} sph_mirror_wall;

typedef struct sph_mirror {
    /* Results of the last generate (read only). */
    int n;              /* mirrors: rows x[n_fluid .. n_fluid + n - 1] */
    int n_fluid;        /* fluid particles of the last generate */
    int *src;           /* [n] generating fluid particle */
    int *wall;          /* [n] triangle (3D) or segment (2D) index; of a
                           corner image its first wall */
    int (*wall2)[2];    /* [n] a corner image's second and third walls (-1:
                           none); both -1 for a plain mirror */
    /* The last generate / escape check's figures (the sph_error names the
     * particle): */
    int err_count;      /* mirrors needed (CAPACITY) or particles escaped */
    int err_wall;       /* wall of the first escaped particle, -1 if none */
    double err_dist;    /* [m] its signed distance to that wall (ESCAPE: < 0) */
    int tested;         /* particles the last escape check tested in full
                           (sph_mirror_escaped_ball passes the others) */
    /* Setup (read only). */
    int dim, nwall, inlet_dirichlet, corners, ridges;
    double h, range, tol;
    sph_mirror_wall *w; /* [nwall] */
    int nc[3], ncell;
    double lo[3], hi[3], cs, inv_cs; /* [m] grid box, cell side; [1/m] */
    int *cell_start;    /* [ncell + 1] into cell_wall */
    int *cell_wall;     /* walls of each cell, ascending */
    int *cell_mstart;   /* [ncell + 1] into cell_mwall */
    int *cell_mwall;    /* of each cell's walls those that can mirror a
                           point of it (sph__mirror_prism), ascending */
    signed char *cell_type; /* 0 walls, 1 empty inside, 2 empty outside */
    /* Work arrays. */
    int *off;           /* [cap_n + 1] per-particle counts, then offsets */
    int cap_n, cap_m;
} sph_mirror;

/* ------------------------------------------------------------------ */
/* Memory                                                               */

static inline void sph_mirror_init(sph_mirror *sm) { memset(sm, 0, sizeof *sm); }

/* Releases everything the set owns; leaves it in the init state. */
static inline void sph_mirror_free(sph_mirror *sm)
{
    free(sm->src); free(sm->wall); free(sm->wall2); free(sm->w); free(sm->cell_start);
    free(sm->cell_wall); free(sm->cell_type); free(sm->off);
    free(sm->cell_mstart); free(sm->cell_mwall);
    memset(sm, 0, sizeof *sm);
}

/* ------------------------------------------------------------------ */
/* Private helpers                                                      */

static inline void sph__mirror_figs(sph_mirror *sm, int count, int wall, double dist)
{
    sm->err_count = count; sm->err_wall = wall; sm->err_dist = dist;
}

static inline double sph__mirror_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void sph__mirror_crs(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static inline int sph__mirror_grow(void **p, size_t n, size_t size)
{
    void *q;
    if (n == 0) n = 1;
    if (n > SIZE_MAX / size) return SPH_ERR_NOMEM;
    q = realloc(*p, n * size);
    if (!q) return SPH_ERR_NOMEM;
    *p = q;
    return SPH_OK;
}

/* Cell of p, or -1 outside the grid (or non-finite p). */
static inline int sph__mirror_cell(const sph_mirror *sm, const double *p)
{
    int a, c[3] = {0, 0, 0};
    for (a = 0; a < sm->dim; a++) {
        double f = (p[a] - sm->lo[a]) * sm->inv_cs;
        if (!(f >= 0.0) || !(f < (double)sm->nc[a])) return -1;
        c[a] = (int)f;
        if (c[a] >= sm->nc[a]) c[a] = sm->nc[a] - 1;
    }
    return c[0] + sm->nc[0] * (c[1] + sm->nc[1] * c[2]);
}

/* Corner images are made between no-slip walls at right angles only. */
static inline int sph__mirror_noslip(const sph_mirror_wall *w)
{
    return w->cond == SPH_MESH_ADHERENCE || w->cond == SPH_MESH_VELOCITY;
}

static inline int sph__mirror_orth(const sph_mirror *sm, int a, int b)
{
    return fabs(sph__mirror_dot(sm->w[a].n, sm->w[b].n)) <= 1e-6;
}

/* Corner images of p after its cnt plain mirrors (walls wl[0 .. cnt-1]):
 * one per pair, and per triple (3D), of mutually orthogonal no-slip walls;
 * wl[] takes the first wall, w2[] the others (-1). Returns the new count,
 * or -2 past SPH_MIRROR_MAX_PER_PARTICLE. */
static inline int sph__mirror_corner_images(const sph_mirror *sm, int cnt, int *wl,
                                            double *dl, int (*w2)[2])
{
    int a, b, c, tot = cnt;
    for (a = 0; a < cnt; a++) {
        if (!sph__mirror_noslip(&sm->w[wl[a]])) continue;
        for (b = a + 1; b < cnt; b++) {
            if (!sph__mirror_noslip(&sm->w[wl[b]]) || !sph__mirror_orth(sm, wl[a], wl[b]))
                continue;
            if (tot == SPH_MIRROR_MAX_PER_PARTICLE) return -2;
            wl[tot] = wl[a]; dl[tot] = dl[a]; w2[tot][0] = wl[b]; w2[tot][1] = -1; tot++;
            for (c = b + 1; c < cnt; c++) {
                if (!sph__mirror_noslip(&sm->w[wl[c]]) || !sph__mirror_orth(sm, wl[a], wl[c]) ||
                    !sph__mirror_orth(sm, wl[b], wl[c]))
                    continue;
                if (tot == SPH_MIRROR_MAX_PER_PARTICLE) return -2;
                wl[tot] = wl[a]; dl[tot] = dl[a];
                w2[tot][0] = wl[b]; w2[tot][1] = wl[c]; tot++;
            }
        }
    }
    return tot;
}

/* Walls that mirror p: fills wl[], dl[] (signed distances) in ascending
 * wall order, then (sm.corners) the corner images with their other walls
 * in w2[] (-1 for plain mirrors), and returns their number, or -1
 * (non-finite p), -2 (more than SPH_MIRROR_MAX_PER_PARTICLE). The one
 * function both passes of generate call, so counting and filling cannot
 * disagree. */
static inline double sph__mirror_closest(const sph_mirror *sm, const sph_mirror_wall *w,
                                         const double *p, double *wt, double *qo);

static inline int sph__mirror_find(const sph_mirror *sm, const double *p,
                                   int *wl, double *dl, int (*w2)[2])
{
    int c, k, cnt = 0;
    double tb = -1e-12; /* closed inside test, as sph_mesh_foot */
    if (!isfinite(p[0]) || !isfinite(p[1]) || (sm->dim == 3 && !isfinite(p[2])))
        return -1;
    c = sph__mirror_cell(sm, p);
    if (c < 0) return 0;
    /* only the walls whose prism meets the cell: the others fail a test
     * below for every p in it (sph__mirror_prism) */
    for (k = sm->cell_mstart[c]; k < sm->cell_mstart[c + 1]; k++) {
        int wi = sm->cell_mwall[k], j, dup = 0;
        const sph_mirror_wall *w = &sm->w[wi];
        double d = sph__mirror_dot(w->n, p) + w->n[3];
        if (!(d >= 0.0 && d < sm->range)) continue;
        /* The barycentric coordinates are linear and constant along n, so
         * they are evaluated at p itself: no foot point needed. */
        if (sm->dim == 3) {
            if (sph__mirror_dot(w->e[0], p) + w->e[0][3] < tb ||
                sph__mirror_dot(w->e[1], p) + w->e[1][3] < tb ||
                sph__mirror_dot(w->e[2], p) + w->e[2][3] < tb)
                continue;
        } else {
            double s = sph__mirror_dot(w->e[0], p) + w->e[0][3];
            if (s < tb || s > 1.0 - tb) continue;
        }
        for (j = 0; j < cnt && !dup; j++) {
            const sph_mirror_wall *o = &sm->w[wl[j]];
            dup = sph__mirror_dot(o->n, w->n) >= 1.0 - sm->tol &&
                  fabs(dl[j] - d) <= sm->tol * sm->range;
        }
        if (dup) continue;
        if (cnt == SPH_MIRROR_MAX_PER_PARTICLE) return -2;
        wl[cnt] = wi; dl[cnt] = d; w2[cnt][0] = w2[cnt][1] = -1; cnt++;
    }
    if (sm->corners && cnt > 1) cnt = sph__mirror_corner_images(sm, cnt, wl, dl, w2);
    if (sm->ridges && sm->dim == 3) { /* the nearest no-slip wall made none: a ridge */
        int best = -1, j;
        double dmin = sm->range * sm->range, wt, q[3], r = 0;
        for (k = sm->cell_start[c]; k < sm->cell_start[c + 1]; k++) {
            const sph_mirror_wall *w = &sm->w[sm->cell_wall[k]];
            double d2 = w->ok ? sph__mirror_closest(sm, w, p, &wt, NULL) : HUGE_VAL;
            if (d2 < dmin) { dmin = d2; best = sm->cell_wall[k]; }
        }
        for (j = 0; j < cnt && best >= 0; j++) if (wl[j] == best) best = -1;
        if (best >= 0 && sph__mirror_noslip(&sm->w[best])) {
            sph__mirror_closest(sm, &sm->w[best], p, &wt, q);
            for (j = 0; j < 3; j++) r += (p[j] - q[j]) * sm->w[best].n[j];
            if (r > 0 && dmin > 0) { /* on the fluid side of the nearest wall's plane */
                if (cnt == SPH_MIRROR_MAX_PER_PARTICLE) return -2;
                wl[cnt] = best; dl[cnt] = sqrt(dmin); w2[cnt][0] = -2; w2[cnt][1] = -1; cnt++;
            }
        }
    }
    return cnt;
}

/* Grid and registration after the wall table is filled; classification of
 * empty cells by flood fill, the winding callback giving inside (1) or not
 * (0) at a point. */
typedef int (*sph__mirror_inside_fn)(const void *mesh, const double p[3]);

static inline int sph__mirror_inside3(const void *mesh, const double p[3])
{
    return sph_mesh_winding((const sph_mesh *)mesh, p) > 0.5;
}

static inline int sph__mirror_inside2(const void *mesh, const double p[3])
{
    return sph_mesh2d_winding((const sph_mesh2d *)mesh, p) > 0;
}

/* The range of f . p + f[3] over the cell box of centre cc, half side hs
 * [m] (dim axes): *lo, *hi. */
static inline void sph__mirror_span(const double *f, const double *cc, double hs, int dim,
                                    double *lo, double *hi)
{
    double m = sph__mirror_dot(f, cc) + f[3], r = 0.0;
    int a;
    for (a = 0; a < dim; a++) r += fabs(f[a]);
    *lo = m - hs * r;
    *hi = m + hs * r;
}

/* 0 when no point of the cell box (centre cc, half side hs [m]) can pass
 * find's tests of wall w (0 <= d < range, foot point inside the closed
 * triangle or segment), else 1. Each test is a half-space (d and the
 * barycentric coordinates are linear in p), and a box wholly outside one
 * of them fails it everywhere; a box that meets each half-space but not
 * their intersection is kept, so the test only ever keeps too many. The
 * slacks (1e-6 in barycentric units, 1e-6 range, 1e-6 of the box) lie far
 * above the rounding of find's sums. Why: a cell holds every wall within
 * range of it, which the escape check and the ridges need, about 3 times
 * the walls whose prism (the triangle swept range along its normal) meets
 * it in the pipe tracer's faceted pipe (166 against 54 for the mean
 * particle); find tested them all, twice a step (doc/ppe_perf.md section
 * 8). */
static inline int sph__mirror_prism(const sph_mirror *sm, const sph_mirror_wall *w,
                                    const double *cc, double hs)
{
    double lo, hi, tb = -1e-6;
    int k;
    hs *= 1.0 + 1e-6;
    sph__mirror_span(w->n, cc, hs, sm->dim, &lo, &hi);
    if (hi < -1e-6 * sm->range || lo >= sm->range * (1.0 + 1e-6)) return 0;
    for (k = 0; k < (sm->dim == 3 ? 3 : 1); k++) {
        sph__mirror_span(w->e[k], cc, hs, sm->dim, &lo, &hi);
        if (hi < tb || (sm->dim == 2 && lo > 1.0 - tb)) return 0;
    }
    return 1;
}

static inline int sph__mirror_grid(sph_mirror *sm, const sph_mirror_desc *d,
                                   const void *mesh, sph__mirror_inside_fn inside)
{
    double blo[3] = {HUGE_VAL, HUGE_VAL, 0}, bhi[3] = {-HUGE_VAL, -HUGE_VAL, 0};
    double hd;
    long total = 1;
    int a, t, k, pass, *queue = NULL;
    int64_t nent = 0, ment = 0;
    for (t = 0; t < sm->nwall; t++)
        for (k = 0; k < (sm->dim == 3 ? 3 : 2); k++)
            for (a = 0; a < sm->dim; a++) {
                if (sm->w[t].v[k][a] < blo[a]) blo[a] = sm->w[t].v[k][a];
                if (sm->w[t].v[k][a] > bhi[a]) bhi[a] = sm->w[t].v[k][a];
            }
    sm->cs = d->cell > 0 ? d->cell : sm->range;
    if (!isfinite(sm->cs)) return SPH_ERR_ARG;
    sm->inv_cs = 1.0 / sm->cs;
    for (a = 0; a < 3; a++) {
        if (a >= sm->dim || sm->nwall == 0) {
            sm->nc[a] = 1; sm->lo[a] = 0; sm->hi[a] = 0;
            if (a < sm->dim) { sm->hi[a] = sm->cs; }
            continue;
        }
        /* Padded by range (mirrors lie within range behind a wall) and a
         * hair more, so no mirror or near-wall particle sits on the edge. */
        sm->lo[a] = blo[a] - sm->range * (1.0 + 1e-6);
        sm->hi[a] = bhi[a] + sm->range * (1.0 + 1e-6);
        {
            double nc = ceil((sm->hi[a] - sm->lo[a]) * sm->inv_cs);
            if (!(nc >= 1.0) || nc > (double)SPH_MIRROR_MAX_CELLS) return SPH_ERR_ARG;
            sm->nc[a] = (int)nc;
        }
        sm->hi[a] = sm->lo[a] + sm->nc[a] * sm->cs;
        total *= sm->nc[a];
        if (total > SPH_MIRROR_MAX_CELLS) return SPH_ERR_ARG;
    }
    sm->ncell = (int)total;
    sm->cell_start = (int *)calloc((size_t)sm->ncell + 1, sizeof *sm->cell_start);
    sm->cell_mstart = (int *)calloc((size_t)sm->ncell + 1, sizeof *sm->cell_mstart);
    sm->cell_type = (signed char *)calloc((size_t)sm->ncell, 1);
    if (!sm->cell_start || !sm->cell_mstart || !sm->cell_type) return SPH_ERR_NOMEM;
    hd = 0.5 * sm->cs * sqrt((double)sm->dim);
    /* Two passes over the walls in index order (count, then fill), so each
     * cell's list is ascending: the mirrors of a particle come in wall
     * order and the coplanar dedupe keeps the lowest index. */
    for (pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            int c;
            for (c = 0; c < sm->ncell; c++) {
                int64_t cnt = sm->cell_start[c], mc = sm->cell_mstart[c];
                sm->cell_start[c] = (int)nent;
                sm->cell_mstart[c] = (int)ment;
                nent += cnt;
                ment += mc;
                if (nent > INT_MAX) return SPH_ERR_CAPACITY;
            }
            sm->cell_start[sm->ncell] = (int)nent;
            sm->cell_mstart[sm->ncell] = (int)ment;
            sm->cell_wall = (int *)malloc(((size_t)nent + 1) * sizeof *sm->cell_wall);
            sm->cell_mwall = (int *)malloc(((size_t)ment + 1) * sizeof *sm->cell_mwall);
            if (!sm->cell_wall || !sm->cell_mwall) return SPH_ERR_NOMEM;
        }
        for (t = 0; t < sm->nwall; t++) {
            const sph_mirror_wall *w = &sm->w[t];
            int i0[3] = {0, 0, 0}, i1[3] = {0, 0, 0}, i, j, l;
            if (!w->ok) continue;
            for (a = 0; a < sm->dim; a++) {
                double mn = w->v[0][a], mx = w->v[0][a];
                for (k = 1; k < (sm->dim == 3 ? 3 : 2); k++) {
                    if (w->v[k][a] < mn) mn = w->v[k][a];
                    if (w->v[k][a] > mx) mx = w->v[k][a];
                }
                i0[a] = (int)floor((mn - sm->range - sm->lo[a]) * sm->inv_cs);
                i1[a] = (int)floor((mx + sm->range - sm->lo[a]) * sm->inv_cs);
                if (i0[a] < 0) i0[a] = 0;
                if (i1[a] > sm->nc[a] - 1) i1[a] = sm->nc[a] - 1;
            }
            for (l = i0[2]; l <= i1[2]; l++)
                for (j = i0[1]; j <= i1[1]; j++)
                    for (i = i0[0]; i <= i1[0]; i++) {
                        double cc[3];
                        int c = i + sm->nc[0] * (j + sm->nc[1] * l);
                        cc[0] = sm->lo[0] + (i + 0.5) * sm->cs;
                        cc[1] = sm->lo[1] + (j + 0.5) * sm->cs;
                        cc[2] = sm->dim == 3 ? sm->lo[2] + (l + 0.5) * sm->cs : 0.0;
                        /* a cell farther from the plane than range cannot
                         * hold a particle this wall mirrors */
                        if (fabs(sph__mirror_dot(w->n, cc) + w->n[3]) > sm->range + hd)
                            continue;
                        if (pass == 0) sm->cell_start[c]++;
                        else sm->cell_wall[sm->cell_start[c]++] = t;
                        if (!sph__mirror_prism(sm, w, cc, 0.5 * sm->cs)) continue;
                        if (pass == 0) sm->cell_mstart[c]++;
                        else sm->cell_mwall[sm->cell_mstart[c]++] = t;
                    }
        }
        if (pass == 1) { /* the starts were advanced to the ends: shift back */
            int c;
            for (c = sm->ncell; c > 0; c--) {
                sm->cell_start[c] = sm->cell_start[c - 1];
                sm->cell_mstart[c] = sm->cell_mstart[c - 1];
            }
            sm->cell_start[0] = sm->cell_mstart[0] = 0;
        }
    }
    /* Cell types: walls (0), or empty: flood fill over face neighbours;
     * a wall between two empty cells would be registered in one of them,
     * so a component is all inside or all outside: one winding each. */
    queue = (int *)malloc((size_t)sm->ncell * sizeof *queue);
    if (!queue) return SPH_ERR_NOMEM;
    {
        int c;
        for (c = 0; c < sm->ncell; c++) sm->cell_type[c] = -1;
        for (c = 0; c < sm->ncell; c++)
            if (sm->cell_start[c + 1] > sm->cell_start[c]) sm->cell_type[c] = 0;
        for (c = 0; c < sm->ncell; c++) {
            int head = 0, tail = 0, ty;
            double p[3];
            if (sm->cell_type[c] != -1) continue;
            p[0] = sm->lo[0] + (c % sm->nc[0] + 0.5) * sm->cs;
            p[1] = sm->lo[1] + ((c / sm->nc[0]) % sm->nc[1] + 0.5) * sm->cs;
            p[2] = sm->dim == 3
                       ? sm->lo[2] + (c / (sm->nc[0] * sm->nc[1]) + 0.5) * sm->cs
                       : 0.0;
            ty = sm->nwall > 0 && inside(mesh, p) ? 1 : 2;
            sm->cell_type[c] = (signed char)ty;
            queue[tail++] = c;
            while (head < tail) {
                int q = queue[head++], ci[3], b;
                ci[0] = q % sm->nc[0];
                ci[1] = (q / sm->nc[0]) % sm->nc[1];
                ci[2] = q / (sm->nc[0] * sm->nc[1]);
                for (b = 0; b < 2 * sm->dim; b++) {
                    int cj[3], r;
                    cj[0] = ci[0]; cj[1] = ci[1]; cj[2] = ci[2];
                    cj[b / 2] += b % 2 ? 1 : -1;
                    if (cj[b / 2] < 0 || cj[b / 2] >= sm->nc[b / 2]) continue;
                    r = cj[0] + sm->nc[0] * (cj[1] + sm->nc[1] * cj[2]);
                    if (sm->cell_type[r] != -1) continue;
                    sm->cell_type[r] = (signed char)ty;
                    queue[tail++] = r;
                }
            }
        }
    }
    free(queue);
    return SPH_OK;
}

static inline int sph__mirror_begin(sph_mirror *sm, const sph_mirror_desc *d,
                                    int dim, int nwall)
{
    sph_mirror_free(sm);
    sm->dim = dim;
    if (!d || !(d->h > 0) || !isfinite(d->h) || d->range < 0 || d->cell < 0 ||
        d->coplanar_tol < 0 || nwall < 0)
        return SPH_ERR_ARG;
    sm->h = d->h;
    sm->range = d->range > 0 ? d->range : 2.0 * d->h;
    sm->tol = d->coplanar_tol > 0 ? d->coplanar_tol : 1e-9;
    sm->inlet_dirichlet = d->inlet_dirichlet != 0;
    sm->corners = d->corners != 0;
    sm->ridges = d->ridges != 0;
    if (!isfinite(sm->range)) return SPH_ERR_ARG;
    sm->nwall = nwall;
    sm->w = (sph_mirror_wall *)calloc((size_t)nwall + 1, sizeof *sm->w);
    return sm->w ? SPH_OK : SPH_ERR_NOMEM;
}

/* The velocity the wall's condition uses (see the doc block). */
static inline void sph__mirror_uw(sph_mirror_wall *w, int cond, const double *val,
                                  const double *vel)
{
    int k;
    w->cond = cond;
    for (k = 0; k < 3; k++) {
        if (cond == SPH_MESH_ADHERENCE || cond == SPH_MESH_SLIP)
            w->uw[k] = vel[k] + val[k];
        else if (cond == SPH_MESH_VELOCITY || cond == SPH_MESH_INLET)
            w->uw[k] = val[k];
        else
            w->uw[k] = 0.0;
    }
    w->pw = cond == SPH_MESH_PRESSURE ? val[0] : 0.0;
}

/* ------------------------------------------------------------------ */
/* Setup                                                                */

/* Copies the triangles of m (planes, vertices, conditions, values,
 * velocities vel + val) and builds the virtual grid. Enters with an
 * initialised (or previously set up) sm, leaves it ready for generate,
 * without mirrors. Degenerate triangles (zero area) are kept in the table
 * but never mirror. Call again after sph_mesh_move or any change of
 * conditions. On failure sm is freed. */
static inline int sph_mirror_setup(sph_mirror *sm, const sph_mirror_desc *d,
                                   const sph_mesh *m)
{
    int t, k, st;
    st = sph__mirror_begin(sm, d, 3, m ? m->nt : -1);
    if (st) { sph_mirror_free(sm); return st; }
    for (t = 0; t < m->nt; t++) {
        sph_mirror_wall *w = &sm->w[t];
        const int *q = m->tri[t];
        double e1[3], e2[3], nr[3], a2;
        for (k = 0; k < 3; k++)
            if (q[k] < 0 || q[k] >= m->nn) { sph_mirror_free(sm); return SPH_ERR_ARG; }
        for (k = 0; k < 3; k++) {
            int j;
            for (j = 0; j < 3; j++) w->v[k][j] = m->x[q[k]][j];
            if (!isfinite(w->v[k][0]) || !isfinite(w->v[k][1]) || !isfinite(w->v[k][2])) {
                sph_mirror_free(sm); return SPH_ERR_NAN;
            }
        }
        for (k = 0; k < 3; k++) {
            e1[k] = w->v[1][k] - w->v[0][k];
            e2[k] = w->v[2][k] - w->v[0][k];
        }
        sph__mirror_crs(e1, e2, nr);
        a2 = sqrt(sph__mirror_dot(nr, nr)); /* twice the area */
        sph__mirror_uw(w, m->cond[t], m->val[t], m->vel[t]);
        w->region = m->region[t];
        if (!(a2 > 0.0)) continue;
        w->ok = 1;
        for (k = 0; k < 3; k++) w->n[k] = nr[k] / a2;
        w->n[3] = -sph__mirror_dot(w->n, w->v[0]);
        /* lambda_k(p) = ((v_{k+1} - p) x (v_{k+2} - p)) . n / 2A
         *             = p . (n x (v_{k+2} - v_{k+1})) / 2A
         *               + (v_{k+1} x v_{k+2}) . n / 2A                */
        for (k = 0; k < 3; k++) {
            const double *b = w->v[(k + 1) % 3], *c = w->v[(k + 2) % 3];
            double cb[3], g[3], bc[3];
            int j;
            for (j = 0; j < 3; j++) cb[j] = c[j] - b[j];
            sph__mirror_crs(w->n, cb, g);
            sph__mirror_crs(b, c, bc);
            for (j = 0; j < 3; j++) w->e[k][j] = g[j] / a2;
            w->e[k][3] = sph__mirror_dot(bc, w->n) / a2;
        }
        for (k = 0; k < 3; k++) {
            const double *o = w->v[k], *b = w->v[(k + 1) % 3], *c = w->v[(k + 2) % 3];
            double u[3], v[3], x[3];
            int j;
            for (j = 0; j < 3; j++) { u[j] = b[j] - o[j]; v[j] = c[j] - o[j]; }
            sph__mirror_crs(u, v, x);
            w->ang[k] = atan2(sqrt(sph__mirror_dot(x, x)), sph__mirror_dot(u, v));
        }
    }
    st = sph__mirror_grid(sm, d, m, sph__mirror_inside3);
    if (st) sph_mirror_free(sm);
    return st;
}

/* The same for 2D segment walls (sph_mesh2d); particles use x and y. */
static inline int sph_mirror_setup2d(sph_mirror *sm, const sph_mirror_desc *d,
                                     const sph_mesh2d *m)
{
    int s, k, st;
    st = sph__mirror_begin(sm, d, 2, m ? m->ns : -1);
    if (st) { sph_mirror_free(sm); return st; }
    for (s = 0; s < m->ns; s++) {
        sph_mirror_wall *w = &sm->w[s];
        const int *q = m->seg[s];
        double tx, ty, l;
        for (k = 0; k < 2; k++) {
            if (q[k] < 0 || q[k] >= m->nn) { sph_mirror_free(sm); return SPH_ERR_ARG; }
            w->v[k][0] = m->x[q[k]][0]; w->v[k][1] = m->x[q[k]][1]; w->v[k][2] = 0;
            if (!isfinite(w->v[k][0]) || !isfinite(w->v[k][1])) {
                sph_mirror_free(sm); return SPH_ERR_NAN;
            }
        }
        sph__mirror_uw(w, m->cond[s], m->val[s], m->vel[s]);
        w->uw[2] = 0.0;
        w->region = m->region[s];
        tx = w->v[1][0] - w->v[0][0]; ty = w->v[1][1] - w->v[0][1];
        l = sqrt(tx * tx + ty * ty);
        if (!(l > 0.0)) continue;
        w->ok = 1;
        w->n[0] = -ty / l; w->n[1] = tx / l; w->n[2] = 0.0; /* left normal */
        w->n[3] = -(w->n[0] * w->v[0][0] + w->n[1] * w->v[0][1]);
        w->e[0][0] = tx / (l * l); w->e[0][1] = ty / (l * l); w->e[0][2] = 0.0;
        w->e[0][3] = -(w->e[0][0] * w->v[0][0] + w->e[0][1] * w->v[0][1]);
    }
    st = sph__mirror_grid(sm, d, m, sph__mirror_inside2);
    if (st) sph_mirror_free(sm);
    return st;
}

/* Sets dim, radius (2h) and the box of a neighbour-search desc to the
 * grid's box: the walls' bounding box padded by range, which holds every
 * mirror and every fluid particle inside a closed mesh. Periodic axes and
 * max_neighbours are left to the caller (a periodic axis must have no
 * walls across it). */
static inline void sph_mirror_cells_desc(const sph_mirror *sm, sph_cells_desc *cd)
{
    int a;
    cd->dim = sm->dim;
    cd->radius = 2.0 * sm->h;
    for (a = 0; a < 3; a++) {
        cd->lo[a] = sm->lo[a];
        cd->hi[a] = sm->hi[a];
    }
}

/* ------------------------------------------------------------------ */
/* Generation                                                           */

/* Mirrors of the fluid particles x[0 .. n_fluid - 1] [m]: writes mirror k
 * at x[n_fluid + k] (k < sm.n) and sm.src[k], sm.wall[k]. x must have cap
 * rows; when n_fluid + mirrors > cap nothing is written, sm.n = 0, and the
 * status is SPH_ERR_CAPACITY with sm.err_count = the number needed (grow x
 * to n_fluid + err_count rows and call again). Order: by source particle, then by
 * wall index; the same for any thread count. Cost: one cell look-up per
 * particle plus the walls of its cell for particles in wall cells (twice:
 * count, then fill, for those with a mirror). */
static inline int sph_mirror_generate(sph_mirror *sm, int n_fluid, double (*x)[3],
                                      int cap, sph_error *err)
{
    int i, bad = -1, badst = SPH_OK;
    int64_t total = 0;
    sph_error_clear(err);
    sph__mirror_figs(sm, 0, -1, 0.0);
    sm->n = 0;
    sm->n_fluid = n_fluid;
    if (!sm->w || !sm->cell_start || n_fluid < 0 || cap < n_fluid ||
        (n_fluid > 0 && !x))
        return sph_error_set(err, SPH_ERR_ARG, -1,
                             "mirror generate: no setup, no x, or n_fluid %d not in 0 .. cap %d",
                             n_fluid, cap);
    if (n_fluid + 1 > sm->cap_n) { /* 1/8 headroom: n moves with open boundaries */
        size_t nn = (size_t)n_fluid + 1 + (size_t)n_fluid / 8 + 16;
        if (sph__mirror_grow((void **)&sm->off, nn, sizeof *sm->off))
            return sph_error_set(err, SPH_ERR_NOMEM, -1, "mirror generate: out of memory");
        sm->cap_n = (int)(nn < INT_MAX ? nn : INT_MAX);
    }
    SPH_OMP(omp parallel for schedule(SPH_OMP_SCHED) if(n_fluid >= SPH_OMP_MIN))
    for (i = 0; i < n_fluid; i++) {
        int wl[SPH_MIRROR_MAX_PER_PARTICLE], w2[SPH_MIRROR_MAX_PER_PARTICLE][2];
        double dl[SPH_MIRROR_MAX_PER_PARTICLE];
        sm->off[i] = sph__mirror_find(sm, x[i], wl, dl, w2);
    }
    /* serial scan: the first bad particle, then counts -> offsets */
    for (i = 0; i < n_fluid; i++) {
        int c = sm->off[i];
        if (c < 0) { bad = i; badst = c == -1 ? SPH_ERR_NAN : SPH_ERR_CAPACITY; break; }
        sm->off[i] = (int)(total < INT_MAX ? total : INT_MAX);
        total += c;
    }
    if (bad >= 0)
        return badst == SPH_ERR_NAN
                   ? sph_error_set(err, badst, bad,
                                   "mirror generate: particle %d has a non-finite coordinate", bad)
                   : sph_error_set(err, badst, bad,
                                   "mirror generate: particle %d needs more than %d mirrors "
                                   "(SPH_MIRROR_MAX_PER_PARTICLE)",
                                   bad, SPH_MIRROR_MAX_PER_PARTICLE);
    sm->off[n_fluid] = (int)(total < INT_MAX ? total : INT_MAX);
    if (total > INT_MAX || (int64_t)n_fluid + total > (int64_t)cap) {
        sph__mirror_figs(sm, (int)(total < INT_MAX ? total : INT_MAX), -1, 0.0);
        return sph_error_set(err, SPH_ERR_CAPACITY, -1,
                             "mirror generate: %lld mirrors needed, room for %d (cap %d rows)",
                             (long long)total, cap - n_fluid, cap);
    }
    if ((int)total > sm->cap_m) {
        size_t nn = (size_t)total + (size_t)total / 4 + 16; /* headroom */
        if (sph__mirror_grow((void **)&sm->src, nn, sizeof *sm->src) ||
            sph__mirror_grow((void **)&sm->wall, nn, sizeof *sm->wall) ||
            sph__mirror_grow((void **)&sm->wall2, nn, sizeof *sm->wall2))
            return sph_error_set(err, SPH_ERR_NOMEM, -1, "mirror generate: out of memory");
        sm->cap_m = (int)(nn < INT_MAX ? nn : INT_MAX);
    }
    SPH_OMP(omp parallel for schedule(SPH_OMP_SCHED) if(n_fluid >= SPH_OMP_MIN))
    for (i = 0; i < n_fluid; i++) {
        int wl[SPH_MIRROR_MAX_PER_PARTICLE], w2[SPH_MIRROR_MAX_PER_PARTICLE][2], c, j;
        int o = sm->off[i];
        double dl[SPH_MIRROR_MAX_PER_PARTICLE];
        if (sm->off[i + 1] == o) continue;
        c = sph__mirror_find(sm, x[i], wl, dl, w2);
        for (j = 0; j < c; j++) {
            const double *nr = sm->w[wl[j]].n;
            double *y = x[n_fluid + o + j];
            int a, b;
            for (a = 0; a < 3; a++) y[a] = x[i][a] - 2.0 * dl[j] * nr[a];
            if (w2[j][0] == -2) { /* a ridge mirror: x reflected in its nearest point q */
                double q[3], wt;
                sph__mirror_closest(sm, &sm->w[wl[j]], x[i], &wt, q);
                for (a = 0; a < 3; a++) y[a] = 2.0 * q[a] - x[i][a];
                w2[j][0] = -1;
            }
            for (b = 0; b < 2; b++) /* a corner image: reflected in each wall */
                if (w2[j][b] >= 0) {
                    const double *n2 = sm->w[w2[j][b]].n;
                    double d2 = sph__mirror_dot(n2, x[i]) + n2[3];
                    for (a = 0; a < 3; a++) y[a] -= 2.0 * d2 * n2[a];
                }
            sm->src[o + j] = i;
            sm->wall[o + j] = wl[j];
            sm->wall2[o + j][0] = w2[j][0];
            sm->wall2[o + j][1] = w2[j][1];
        }
    }
    sm->n = (int)total;
    return SPH_OK;
}

/* ------------------------------------------------------------------ */
/* Fields on the mirrors                                                */

/* u[n_fluid + k] from u[src[k]] [m/s] by the wall's condition (doc block).
 * u has n_fluid + sm.n rows. In 2D the z component is written as 0. */
static inline void sph_mirror_fill_velocity(const sph_mirror *sm, int n_fluid,
                                            double (*u)[3])
{
    int k;
    SPH_OMP(omp parallel for schedule(static) if(sm->n >= SPH_OMP_MIN))
    for (k = 0; k < sm->n; k++) {
        const sph_mirror_wall *w = &sm->w[sm->wall[k]];
        const double *us = u[sm->src[k]];
        double *um = u[n_fluid + k], un;
        int a;
        if (sm->wall2[k][0] >= 0) { /* corner image (doc block) */
            const int w3 = sm->wall2[k][1];
            for (a = 0; a < 3; a++)
                um[a] = w3 < 0 ? us[a]
                               : 2.0 * (w->uw[a] + sm->w[sm->wall2[k][0]].uw[a] +
                                        sm->w[w3].uw[a]) / 3.0 - us[a];
            if (sm->dim == 2) um[2] = 0.0;
            continue;
        }
        switch (w->cond) {
        case SPH_MESH_ADHERENCE:
        case SPH_MESH_VELOCITY:
            for (a = 0; a < 3; a++) um[a] = 2.0 * w->uw[a] - us[a];
            break;
        case SPH_MESH_SLIP:
            un = 0.0;
            for (a = 0; a < 3; a++) un += (us[a] - w->uw[a]) * w->n[a];
            for (a = 0; a < 3; a++) um[a] = us[a] - 2.0 * un * w->n[a];
            break;
        case SPH_MESH_INLET:
            for (a = 0; a < 3; a++)
                um[a] = sm->inlet_dirichlet ? 2.0 * w->uw[a] - us[a] : w->uw[a];
            break;
        default: /* pressure outlet, unknown: copied */
            for (a = 0; a < 3; a++) um[a] = us[a];
            break;
        }
        if (sm->dim == 2) um[2] = 0.0;
    }
}

/* c[n_fluid + k] from c[src[k]]: copied (zero flux), except on walls whose
 * region tag equals dirichlet_region, where c' = 2 cw - c (the wall value
 * cw, in c's unit, is reached at the wall point). dirichlet_region < 0:
 * copy everywhere. */
static inline void sph_mirror_fill_scalar(const sph_mirror *sm, int n_fluid,
                                          int dirichlet_region, double cw,
                                          double *c)
{
    int k;
    SPH_OMP(omp parallel for schedule(static) if(sm->n >= SPH_OMP_MIN))
    for (k = 0; k < sm->n; k++) {
        double cs = c[sm->src[k]];
        int b, dir = dirichlet_region >= 0 && sm->w[sm->wall[k]].region == dirichlet_region;
        for (b = 0; b < 2; b++) /* a corner image: odd count of Dirichlet walls */
            if (sm->wall2[k][b] >= 0 && dirichlet_region >= 0 &&
                sm->w[sm->wall2[k][b]].region == dirichlet_region)
                dir = !dir;
        c[n_fluid + k] = dir ? 2.0 * cw - cs : cs;
    }
}

/* Copies any per-particle record of elem bytes (a double, a double[3], a
 * struct) from each mirror's source: arr[n_fluid + k] = arr[src[k]]. */
static inline void sph_mirror_copy(const sph_mirror *sm, int n_fluid, size_t elem,
                                   void *arr)
{
    unsigned char *b = (unsigned char *)arr;
    int k;
    SPH_OMP(omp parallel for schedule(static) if(sm->n >= SPH_OMP_MIN))
    for (k = 0; k < sm->n; k++)
        memcpy(b + (size_t)(n_fluid + k) * elem, b + (size_t)sm->src[k] * elem, elem);
}

/* PPE coefficients of the mirrors for sph_ppe_setup (psi' = a psi_src + b,
 * psi = p / rho [m^2/s^2]): a[k] = -1, b[k] = 2 p_w / rho0 on pressure
 * outlets (p_w = val[0] of the wall [Pa]), a = 1, b = 0 elsewhere. rho0
 * [kg/m^3] > 0 converts p_w. a and b have sm.n entries. */
static inline int sph_mirror_ppe_coef(const sph_mirror *sm, double rho0, double *a,
                                      double *b)
{
    int k;
    if (!(rho0 > 0) || !isfinite(rho0)) return SPH_ERR_ARG;
    SPH_OMP(omp parallel for schedule(static) if(sm->n >= SPH_OMP_MIN))
    for (k = 0; k < sm->n; k++) {
        const sph_mirror_wall *w = &sm->w[sm->wall[k]];
        int dir = w->cond == SPH_MESH_PRESSURE;
        a[k] = dir ? -1.0 : 1.0;
        b[k] = dir ? 2.0 * w->pw / rho0 : 0.0;
    }
    return SPH_OK;
}

/* ------------------------------------------------------------------ */
/* Escaped particles                                                    */

/* Closest point on wall w to p; returns the distance^2 [m^2] and the
 * pseudo-normal weight of w at that point: 2 pi on the face, pi on an
 * edge, the interior angle at a vertex (3D; Baerentzen & Aanaes 2005);
 * in 2D 1 everywhere (the bisector at a vertex). */
static inline double sph__mirror_closest(const sph_mirror *sm, const sph_mirror_wall *w,
                                         const double *p, double *wt, double *qo)
{
    const double pi = 3.14159265358979323846;
    double r[3], q[3];
    int k;
    if (sm->dim == 2) {
        double s = sph__mirror_dot(w->e[0], p) + w->e[0][3];
        if (s < 0) s = 0;
        if (s > 1) s = 1;
        for (k = 0; k < 3; k++) q[k] = w->v[0][k] + s * (w->v[1][k] - w->v[0][k]);
        q[2] = 0;
        *wt = 1.0;
        r[0] = p[0] - q[0]; r[1] = p[1] - q[1]; r[2] = 0;
        if (qo) for (k = 0; k < 3; k++) qo[k] = q[k];
        return sph__mirror_dot(r, r);
    } else {
        /* Ericson 5.1.5: Voronoi regions of the vertices, edges, face */
        const double *a = w->v[0], *b = w->v[1], *c = w->v[2];
        double ab[3], ac[3], ap[3], bp[3], cp[3], d1, d2, d3, d4, d5, d6, va, vb,
            vc, v, t, den;
        for (k = 0; k < 3; k++) {
            ab[k] = b[k] - a[k]; ac[k] = c[k] - a[k]; ap[k] = p[k] - a[k];
        }
        d1 = sph__mirror_dot(ab, ap); d2 = sph__mirror_dot(ac, ap);
        if (d1 <= 0 && d2 <= 0) {
            *wt = w->ang[0]; for (k = 0; k < 3; k++) q[k] = a[k];
            goto done;
        }
        for (k = 0; k < 3; k++) bp[k] = p[k] - b[k];
        d3 = sph__mirror_dot(ab, bp); d4 = sph__mirror_dot(ac, bp);
        if (d3 >= 0 && d4 <= d3) {
            *wt = w->ang[1]; for (k = 0; k < 3; k++) q[k] = b[k];
            goto done;
        }
        vc = d1 * d4 - d3 * d2;
        if (vc <= 0 && d1 >= 0 && d3 <= 0) {
            v = d1 / (d1 - d3); *wt = pi;
            for (k = 0; k < 3; k++) q[k] = a[k] + v * ab[k];
            goto done;
        }
        for (k = 0; k < 3; k++) cp[k] = p[k] - c[k];
        d5 = sph__mirror_dot(ab, cp); d6 = sph__mirror_dot(ac, cp);
        if (d6 >= 0 && d5 <= d6) {
            *wt = w->ang[2]; for (k = 0; k < 3; k++) q[k] = c[k];
            goto done;
        }
        vb = d5 * d2 - d1 * d6;
        if (vb <= 0 && d2 >= 0 && d6 <= 0) {
            t = d2 / (d2 - d6); *wt = pi;
            for (k = 0; k < 3; k++) q[k] = a[k] + t * ac[k];
            goto done;
        }
        va = d3 * d6 - d5 * d4;
        if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
            t = (d4 - d3) / ((d4 - d3) + (d5 - d6)); *wt = pi;
            for (k = 0; k < 3; k++) q[k] = b[k] + t * (c[k] - b[k]);
            goto done;
        }
        den = 1.0 / (va + vb + vc);
        v = vb * den; t = vc * den; *wt = 2.0 * pi;
        for (k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * t;
    done:
        for (k = 0; k < 3; k++) r[k] = p[k] - q[k];
        if (qo) for (k = 0; k < 3; k++) qo[k] = q[k];
        return sph__mirror_dot(r, r);
    }
}

/* Signed distance class of p: 0 fine, 1 escaped; *wall, *dist the wall
 * and signed distance that decided (-1, 0 when a cell type decided);
 * *clear [m] a lower bound on the distance from a fine p to every wall
 * (0 when escaped): range where no wall of p's cell is nearer (a wall
 * farther than range from every point of a cell is not registered in
 * it, sph__mirror_grid), else the distance to the nearest wall. */
static inline int sph__mirror_escape1(const sph_mirror *sm, const double *p,
                                      int closed, int *wall, double *dist, double *clear)
{
    int c = sph__mirror_cell(sm, p), k, best = -1;
    double dmin = HUGE_VAL, sn = 0.0, tie;
    *wall = -1; *dist = 0.0; *clear = closed ? 0.0 : sm->range;
    if (c < 0) return closed;              /* outside the grid: outside */
    if (sm->cell_type[c] == 2) return closed; /* empty cell outside */
    *clear = sm->range;
    if (sm->cell_type[c] == 1) return 0;   /* empty cell inside */
    for (k = sm->cell_start[c]; k < sm->cell_start[c + 1]; k++) {
        const sph_mirror_wall *w = &sm->w[sm->cell_wall[k]];
        double wt, d2 = sph__mirror_closest(sm, w, p, &wt, NULL);
        if (d2 < dmin) { dmin = d2; best = sm->cell_wall[k]; }
    }
    if (best < 0 || !(dmin < sm->range * sm->range)) return 0; /* not judged */
    dmin = sqrt(dmin);
    *clear = dmin;
    tie = 1e-9 * sm->range + 1e-12 * dmin;
    /* every wall at the minimal distance (a shared edge or vertex) votes
     * with its normal, weighted as the angle-weighted pseudo-normal */
    for (k = sm->cell_start[c]; k < sm->cell_start[c + 1]; k++) {
        const sph_mirror_wall *w = &sm->w[sm->cell_wall[k]];
        double wt, d = sqrt(sph__mirror_closest(sm, w, p, &wt, NULL));
        if (d <= dmin + tie)
            sn += wt * (sph__mirror_dot(w->n, p) + w->n[3]);
    }
    *wall = best;
    *dist = sn < 0 ? -dmin : dmin;
    if (sn < 0) *clear = 0.0;
    return sn < 0;
}

/* Checks that the particles x[0 .. n-1] lie on the fluid side of the walls
 * (closed walls needed). A particle is escaped when it is outside the grid
 * (farther than range beyond the walls' bounding box), in an empty cell
 * outside the walls, or within range of a wall on its wrong side (the
 * nearest wall; at a shared edge or vertex the angle-weighted pseudo-normal
 * decides). Not judged: a particle farther than range from every wall of a
 * cell that walls cross (it is more than 2h past a wall: possible only
 * when it moved more than 2h in one step). Returns SPH_OK, SPH_ERR_NAN
 * (err->index = the first non-finite particle) or SPH_ERR_ESCAPE with
 * err->index the first escaped particle, sm.err_count all of them,
 * sm.err_wall and sm.err_dist [m] the nearest wall and signed distance
 * when a wall decided (-1, 0 otherwise). With balls (xb, rb not NULL; see
 * sph_mirror_escaped_ball) a particle inside its ball is passed untested. */
static inline int sph__mirror_escaped(sph_mirror *sm, int n, const double (*x)[3],
                                      int closed, double (*xb)[3], double *rb,
                                      sph_error *err)
{
    int i, first = INT_MAX, nanfirst = INT_MAX, count = 0, tested = 0;
    const double hair = 1e-9 * sm->range; /* rounding of the distances */
    sph_error_clear(err);
    sph__mirror_figs(sm, 0, -1, 0.0);
    if (!sm->cell_type || n < 0 || (n > 0 && !x) || (!xb) != (!rb))
        return sph_error_set(err, SPH_ERR_ARG, -1, "mirror escape check: no setup, n %d, no x "
                             "or one of xb, rb", n);
    SPH_OMP(omp parallel for schedule(SPH_OMP_SCHED) reduction(+:count, tested) \
            reduction(min:first, nanfirst) if(n >= SPH_OMP_MIN))
    for (i = 0; i < n; i++) {
        int wl, a;
        double dd, cl;
        if (rb && rb[i] > 0) { /* still inside the wall-free ball of a fine point */
            double e0 = x[i][0] - xb[i][0], e1 = x[i][1] - xb[i][1], e2 = x[i][2] - xb[i][2];
            if (e0 * e0 + e1 * e1 + e2 * e2 < rb[i] * rb[i]) continue;
        }
        tested++;
        if (!isfinite(x[i][0]) || !isfinite(x[i][1]) ||
            (sm->dim == 3 && !isfinite(x[i][2]))) {
            if (rb) rb[i] = 0.0;
            if (i < nanfirst) nanfirst = i;
            continue;
        }
        if (sph__mirror_escape1(sm, x[i], closed, &wl, &dd, &cl)) {
            count++;
            if (i < first) first = i;
        }
        if (!rb) continue;
        rb[i] = cl - hair > 0 ? cl - hair : 0.0;
        for (a = 0; a < 3; a++) xb[i][a] = x[i][a];
    }
    sm->tested = tested;
    if (nanfirst < INT_MAX)
        return sph_error_set(err, SPH_ERR_NAN, nanfirst,
                             "mirror escape check: particle %d has a non-finite coordinate",
                             nanfirst);
    if (count == 0) return SPH_OK;
    {
        int wl;
        double dd, cl;
        sph__mirror_escape1(sm, x[first], closed, &wl, &dd, &cl);
        sph__mirror_figs(sm, count, wl, dd);
        return sph_error_set(err, SPH_ERR_ESCAPE, first,
                             "mirror escape check: %d particle(s) escaped, first particle %d "
                             "(%.3g m behind wall %d)", count, first, -dd, wl);
    }
}

static inline int sph_mirror_escaped(sph_mirror *sm, int n, const double (*x)[3],
                                     sph_error *err)
{
    return sph__mirror_escaped(sm, n, x, 1, NULL, NULL, err);
}

/* The same for walls that are not closed (a channel that stops at a
 * periodic axis): the inside/outside class of empty cells means nothing
 * there, so only the near-wall test is made (a particle within range of
 * its nearest wall, on the wrong side). */
static inline int sph_mirror_escaped_open(sph_mirror *sm, int n, const double (*x)[3],
                                          sph_error *err)
{
    return sph__mirror_escaped(sm, n, x, 0, NULL, NULL, err);
}

/* The check of sph_mirror_escaped (closed = 1) or sph_mirror_escaped_open
 * (closed = 0) that tests only the particles that may have crossed a wall
 * since they were last tested, as a Verlet list is rebuilt only when a
 * particle has moved past its skin; the skin here is measured per
 * particle. A particle found fine gets a ball: centre xb[i] = x[i], radius
 * rb[i] [m] = its distance to the nearest wall (range where none is
 * nearer: a wall farther than range from every point of a cell is not
 * registered in it), less a hair of 1e-9 range for rounding. The ball
 * holds no wall and its centre is on the fluid side, so while x[i] stays
 * inside it (|x[i] - xb[i]| < rb[i]) the particle is on the fluid side
 * too and is passed untested: the full check's answer at the cost of one
 * distance for most particles. (One difference: a particle already
 * farther than range behind a wall, which the full check does not judge,
 * is not judged again until it leaves its ball.) Caller-owned xb[n][3],
 * rb[n]; rb[i] = 0 (calloc) forces a test. A row need not stay the same
 * particle (any point of a ball is on the fluid side), but the balls hold
 * only for the walls they were measured on: zero rb after every
 * sph_mirror_setup. With walls cut by a periodic axis the positions must
 * be wrapped into the period before each call (a wrapped particle is far
 * from its centre, so tested). sm.tested = the particles tested in full.
 * Returns as sph_mirror_escaped; an escaped or non-finite particle gets
 * rb = 0. */
static inline int sph_mirror_escaped_ball(sph_mirror *sm, int n, const double (*x)[3],
                                          int closed, double (*xb)[3], double *rb,
                                          sph_error *err)
{
    if (!xb || !rb) {
        sph_error_clear(err);
        return sph_error_set(err, SPH_ERR_ARG, -1, "mirror escape check: no xb or rb");
    }
    return sph__mirror_escaped(sm, n, x, closed != 0, xb, rb, err);
}

/* ------------------------------------------------------------------ */
/* A bounded move toward the walls                                      */

/* Factor f in [0, 1] [-] by which a move dr [m] of the fluid particle at
 * p must be scaled so that p + f dr keeps at least gap [m] from every
 * no-slip or slip wall (ADHERENCE, VELOCITY, SLIP; degenerate walls
 * skipped) and, from one already nearer than gap, no less than its
 * distance now. 1 when no such wall lies within gap + |dr| of p (every
 * wall within range of p is registered in p's cell, so gap + |dr| must be
 * below range; a larger move is scaled to range first). Why it holds at
 * any shape: the distance D_w(y) to one triangle (segment) is a convex
 * function of y, so along the move D_w(p + t dr) >= d_w - t g.dr with d_w
 * = D_w(p) and g = (p - q) / d_w its gradient (q the nearest point of the
 * wall: on a face g is the normal, on an edge or vertex it points from
 * it). Keeping the linear bound above min(gap, d_w) for t <= f therefore
 * keeps the whole path off every wall; no mirror is needed, so a ridge
 * that makes none (a convex edge, sph_mirror_desc ridges) is bounded the
 * same way as a plane, and so is a curved wall's facet. A wall whose plane
 * the particle lies behind (the far face of a convex edge) bounds it too:
 * a move can only be shortened. A particle at distance 0 from a wall gets
 * f = 0. (sph_isph.h's shift, desc.shift_gap; tests/test_shift_wall.c.) */
static inline double sph_mirror_move_scale(const sph_mirror *sm, const double p[3],
                                           const double dr[3], double gap)
{
    double len = sqrt(dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]), f = 1.0, reach;
    int c, k;
    if (!sm->w || !sm->cell_start || !(len > 0) || !(gap >= 0)) return 1.0;
    c = sph__mirror_cell(sm, p);
    if (c < 0 || sm->cell_type[c] != 0) return 1.0; /* no wall within range */
    if (gap + len >= sm->range) f = 0.999 * (sm->range - gap) / len;
    if (!(f > 0)) return 0.0;
    reach = gap + f * len;
    for (k = sm->cell_start[c]; k < sm->cell_start[c + 1]; k++) {
        const sph_mirror_wall *w = &sm->w[sm->cell_wall[k]];
        double pd, wt, q[3], d, dn = 0.0, room;
        int a;
        if (!w->ok || (w->cond != SPH_MESH_ADHERENCE && w->cond != SPH_MESH_VELOCITY &&
                       w->cond != SPH_MESH_SLIP))
            continue;
        pd = sph__mirror_dot(w->n, p) + w->n[3];
        if (fabs(pd) >= reach) continue;        /* D_w >= |plane distance| */
        d = sqrt(sph__mirror_closest(sm, w, p, &wt, q));
        if (d >= reach) continue;
        if (!(d > 0)) return 0.0;
        for (a = 0; a < sm->dim; a++) dn -= dr[a] * (p[a] - q[a]) / d; /* approach */
        room = d > gap ? d - gap : 0.0;
        if (dn * f > room) f = room / dn;
    }
    return f;
}

#endif /* SPH_MIRROR_H */
