/* sph_mesh.h - triangle (3D) and segment (2D) walls: the thesis's boundary
 * files and STL, mesh checks, builders for the cases, lattice particle fill.
 *
 * Needs sph_status.h (same directory); otherwise libc and libm only. Every
 * function is static inline: include it where you need it, no
 * IMPLEMENTATION macro.
 *
 * Use:
 *     #include "sph/sph_mesh.h"
 *     sph_mesh m; sph_mesh_error err; int n; double (*x)[3];
 *     sph_mesh_fill_desc fd = {0};
 *     sph_mesh_init(&m);
 *     if (sph_mesh_read_boundary("boundary.inp", NULL, &m, &err) != SPH_OK)
 *         fprintf(stderr, "%s\n", err.msg);   // "boundary.inp:12: ..."
 *     // or: sph_mesh_build_pipe(0.02, 0.004, 0.0002, &m);
 *     fd.dx = 1e-4;                                   // [m]
 *     sph_mesh_fill(&m, &fd, &n, &x);                 // x: malloc'd, yours
 *     // triangle t: m.tri[t][0..2] nodes, m.plane[t] = (n, d) with n the
 *     // unit inward normal, signed distance of p = n.p + d (> 0 in fluid),
 *     // m.cond[t], m.val[t][0..2], m.region[t], m.vel[t] [m/s]
 *     free(x); sph_mesh_free(&m);
 *
 * Conventions:
 *   - Units SI: positions [m], velocities [m/s], areas [m^2], volumes [m^3].
 *   - Orientation: for triangle (a, b, c) the right-hand normal
 *     (b - a) x (c - a) points INTO the fluid. This is the thesis's order:
 *     Appendix A writes ANSYS's (outward) triangles as n1 = i1, n2 = i3,
 *     n3 = i2, reversing them. STL is the other way (right-hand normal out
 *     of the solid, by the STL spec), so the STL reader swaps vertices 2 and
 *     3 and the writer swaps them back. With inward normals the enclosed
 *     volume sph_mesh_volume() = -(1/6) sum a.(b x c) is positive.
 *   - 2D (sph_mesh2d): segments (a, b), nodes as double[3] with z = 0; the
 *     inward normal is the left normal (-(b-a)_y, (b-a)_x)/|b-a|: an outer
 *     boundary runs counter-clockwise; sph_mesh2d_area() > 0.
 *   - Indices are 0-based in memory, 1-based in files and in messages.
 *   - Memory: a sph_mesh owns every array it points to (x, tri, cond, val,
 *     region, src, plane, vel, area), allocated with malloc/realloc by the
 *     functions below; sph_mesh_free() releases them and leaves an empty
 *     mesh. The same for sph_mesh2d (x, seg, cond, val, region, src, line,
 *     vel, len). sph_mesh_fill() returns a malloc'd array the caller frees.
 *     Nothing else allocates; nothing is global; nothing prints.
 *   - Errors: int status (SPH_OK, SPH_ERR_*), details in a caller-owned
 *     sph_mesh_error (may be NULL): file, line (text) or byte offset
 *     (binary STL), triangle, and msg = "file:line: reason".
 *
 * Conditions (sph_mesh_cond) and their three values, for sph_mirror.h:
 *   SPH_MESH_ADHERENCE  no slip. Wall velocity u_w = vel[t] (node motion,
 *                       zero for fixed walls) + val[t] (the file's numbers,
 *                       0 0 0 in the thesis).
 *   SPH_MESH_SLIP       free slip relative to u_w as above.
 *   SPH_MESH_VELOCITY   prescribed wall velocity u_w = val[t] [m/s].
 *   SPH_MESH_PRESSURE   pressure outlet, val[t][0] = p_w [Pa] (the thesis
 *                       writes 0 0 0).
 *   SPH_MESH_INLET      velocity inlet, val[t] = inflow velocity [m/s].
 *   File names: "adherence", "slip" (also "free-slip", "free_slip",
 *   "freeslip"), "velocity", "pressure", "inlet"; case-insensitive. The
 *   thesis shows only "adherence" and "pressure"; the others are this
 *   header's choice.
 *   Region tags (int >= 0) are the caller's; the builders use the thesis's
 *   flags: SPH_MESH_REGION_INLET 0 (the thesis writes flag 0 on the inlet),
 *   _WALL 1 (flag 1 on the wall), _OUTLET 2, _SAC 3, _STEP 4.
 *
 * Boundary file (thesis Appendix A; MODEL.md section 4), read as is:
 *     x y z                     one line per node, %e numbers
 *     ...
 *                               one empty line
 *     n1 n2 n3 flag             per triangle: 1-based nodes, int flag
 *     adherence                 condition name
 *     0.000000e+00 0 0          three values
 *                               empty line
 *   flag is stored as region[t]. Accepted beyond the letter: the condition
 *   name on the index line ("n1 n2 n3 flag name"), which is what the
 *   Appendix's MATLAB actually writes (its format has five %i for four
 *   values, so fprintf stops before the newline); CR-LF line ends; runs of
 *   empty lines between triangle blocks; a missing empty line at the end of
 *   the file. Rejected with a line number: anything else.
 *   The writer writes the four-line form with %.16e (exact round trip).
 *
 * Checks (sph_mesh_check): node coordinates finite; node indices in range;
 * degenerate triangles (area <= 1e-12 x longest edge^2, or a repeated node);
 * duplicate triangles (same three nodes); open edges (used once) and
 * non-manifold edges (used more than twice); inconsistent orientation (an
 * edge walked the same way by both its triangles); normals pointing out of
 * the fluid (enclosed volume <= 0). The readers run them (skip bits in
 * sph_mesh_read_desc); every builder's output passes them.
 *
 * Fill (sph_mesh_fill): lattice points offset + (i + 1/2) dx in each axis,
 * kept when inside and at distance >= dx/2 (less a relative 1e-9, for round-off)
 * from every triangle. Inside = winding number > 0, computed per lattice
 * row along x by signed ray crossings with consistent edge rules (each
 * shared edge is evaluated once, canonically, with a symbolic perturbation
 * for exact ties), so a ray through an edge or vertex is counted once.
 * Cost: O(rows x triangles per yz bin + points x triangles per 3D cell),
 * not O(points x triangles). sph_mesh_winding() (generalised winding
 * number, O(T) per point) is the independent check the tests use.
 *
 * References: thesis section 3.4 (triangle walls, plane coefficients,
 * mirror particles), Appendix A (boundary file and wall_K.txt node files),
 * section on wall deformation (triangle velocity = mean of its nodes');
 * MODEL.md section 4. Van Oosterom & Strackee (1983) for the solid angle;
 * Ericson, Real-Time Collision Detection (2005) 5.1.5 for point-triangle.
 *
 * History: 2026-12 first version.
 */
#ifndef SPH_MESH_H
#define SPH_MESH_H

#include "sph_status.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define SPH_MESH_PI 3.14159265358979323846

enum sph_mesh_cond {
    SPH_MESH_ADHERENCE = 0, /* no slip */
    SPH_MESH_SLIP = 1,      /* free slip */
    SPH_MESH_VELOCITY = 2,  /* prescribed wall velocity */
    SPH_MESH_PRESSURE = 3,  /* pressure outlet */
    SPH_MESH_INLET = 4      /* velocity inlet */
};
#define SPH_MESH_NCOND 5

enum {
    SPH_MESH_REGION_INLET = 0,
    SPH_MESH_REGION_WALL = 1,
    SPH_MESH_REGION_OUTLET = 2,
    SPH_MESH_REGION_SAC = 3,
    SPH_MESH_REGION_STEP = 4
};

/* Check bits (sph_mesh_check's skip argument, sph_mesh_read_desc.skip). */
#define SPH_MESH_CHECK_DEGENERATE 1
#define SPH_MESH_CHECK_DUPLICATE 2
#define SPH_MESH_CHECK_CLOSED 4
#define SPH_MESH_CHECK_ORIENT 8
#define SPH_MESH_CHECK_ALL 15

typedef struct sph_mesh {
    int nn, nt;           /* number of nodes, triangles */
    double (*x)[3];       /* [nn] node positions [m] */
    int (*tri)[3];        /* [nt] 0-based nodes; (b-a)x(c-a) into fluid */
    int *cond;            /* [nt] enum sph_mesh_cond */
    double (*val)[3];     /* [nt] the condition's three values */
    int *region;          /* [nt] region tag (file flag) */
    long *src;            /* [nt] source line, or byte offset for binary
                             STL, of the triangle; -1 if built */
    double (*plane)[4];   /* [nt] n[0..2] unit inward normal, d: signed
                             distance n.p + d [m] (> 0 on the fluid side);
                             all zero for a degenerate triangle */
    double (*vel)[3];     /* [nt] triangle velocity [m/s], 0 unless moved */
    double *area;         /* [nt] [m^2] */
    int cap_n, cap_t;     /* allocated lengths */
} sph_mesh;

typedef struct sph_mesh_error {
    char file[128]; /* the name the reader was given, or "<memory>" */
    int line;       /* 1-based line of a text file, 0 if none */
    long offset;    /* byte offset in a binary STL, -1 if none */
    int tri;        /* 0-based triangle concerned by a check, -1 if none */
    char msg[400];  /* "file:line: reason" (or "file:offset N: reason") */
} sph_mesh_error;

typedef struct sph_mesh_read_desc {
    double weld_tol; /* [m] STL: merge nodes closer than this; 0 = 1e-9 x
                        bounding-box diagonal; < 0 = bit-identical only */
    int skip;        /* SPH_MESH_CHECK_* bits to skip; 0 = run all */
} sph_mesh_read_desc;

typedef struct sph_mesh_fill_desc {
    double dx;        /* [m] lattice spacing (> 0) */
    double offset[3]; /* [m] points at offset + (i + 1/2) dx; 0 = origin */
    double min_dist;  /* [m] smallest wall distance kept; 0 = dx/2 */
} sph_mesh_fill_desc;

/* ------------------------------------------------------------------ */
/* Errors                                                               */

static inline void sph__mesh_err_clear(sph_mesh_error *e, const char *file)
{
    if (!e) return;
    memset(e, 0, sizeof *e);
    e->offset = -1;
    e->tri = -1;
    if (!file) file = "<memory>";
    strncpy(e->file, file, sizeof e->file - 1);
}

/* Fills e (if given) and returns status. line > 0 names a line, off >= 0 a
 * byte offset; the reason is already formatted in why. */
static inline int sph__mesh_err(sph_mesh_error *e, int status, int line, long off,
                           int tri, const char *why)
{
    if (!e) return status;
    e->line = line;
    e->offset = off;
    e->tri = tri;
    if (line > 0)
        snprintf(e->msg, sizeof e->msg, "%.127s:%d: %.250s", e->file, line, why);
    else if (off >= 0)
        snprintf(e->msg, sizeof e->msg, "%.127s:offset %ld: %.240s", e->file,
                 off, why);
    else
        snprintf(e->msg, sizeof e->msg, "%.127s: %.250s", e->file, why);
    return status;
}

/* ------------------------------------------------------------------ */
/* Construction, memory, geometry                                       */

static inline void sph_mesh_init(sph_mesh *m) { memset(m, 0, sizeof *m); }

/* Frees every array the mesh owns; leaves it empty (init state). */
static inline void sph_mesh_free(sph_mesh *m)
{
    free(m->x); free(m->tri); free(m->cond); free(m->val); free(m->region);
    free(m->src); free(m->plane); free(m->vel); free(m->area);
    sph_mesh_init(m);
}

static inline int sph__mesh_realloc(void **p, size_t n, size_t size)
{
    void *q;
    if (n == 0) n = 1;
    if (n > SIZE_MAX / size) return SPH_ERR_NOMEM;
    q = realloc(*p, n * size);
    if (!q) return SPH_ERR_NOMEM;
    *p = q;
    return SPH_OK;
}

/* Makes room for nn nodes and nt triangles in total (never shrinks). */
static inline int sph_mesh_reserve(sph_mesh *m, int nn, int nt)
{
    if (nn < 0 || nt < 0) return SPH_ERR_ARG;
    if (nn > m->cap_n) {
        if (sph__mesh_realloc((void **)&m->x, (size_t)nn, sizeof *m->x))
            return SPH_ERR_NOMEM;
        m->cap_n = nn;
    }
    if (nt > m->cap_t) {
        size_t n = (size_t)nt;
        if (sph__mesh_realloc((void **)&m->tri, n, sizeof *m->tri) ||
            sph__mesh_realloc((void **)&m->cond, n, sizeof *m->cond) ||
            sph__mesh_realloc((void **)&m->val, n, sizeof *m->val) ||
            sph__mesh_realloc((void **)&m->region, n, sizeof *m->region) ||
            sph__mesh_realloc((void **)&m->src, n, sizeof *m->src) ||
            sph__mesh_realloc((void **)&m->plane, n, sizeof *m->plane) ||
            sph__mesh_realloc((void **)&m->vel, n, sizeof *m->vel) ||
            sph__mesh_realloc((void **)&m->area, n, sizeof *m->area))
            return SPH_ERR_NOMEM;
        m->cap_t = nt;
    }
    return SPH_OK;
}

static inline int sph__mesh_grow_cap(int cap, int need)
{
    long c = cap < 16 ? 16 : cap;
    while (c < need) c *= 2;
    return c > INT_MAX ? INT_MAX : (int)c;
}

/* Appends a node; returns its 0-based index, or a negative status. */
static inline int sph_mesh_add_node(sph_mesh *m, double x, double y, double z)
{
    if (m->nn == INT_MAX) return SPH_ERR_NOMEM;
    if (m->nn >= m->cap_n &&
        sph_mesh_reserve(m, sph__mesh_grow_cap(m->cap_n, m->nn + 1), m->cap_t))
        return SPH_ERR_NOMEM;
    m->x[m->nn][0] = x; m->x[m->nn][1] = y; m->x[m->nn][2] = z;
    return m->nn++;
}

/* Appends triangle (a, b, c) (0-based, right-hand normal into the fluid)
 * with its condition, values (NULL = 0 0 0) and region. Geometry (plane,
 * area) is left zero until sph_mesh_update(). Returns its index or a
 * negative status; indices are not checked here (sph_mesh_check does). */
static inline int sph_mesh_add_tri(sph_mesh *m, int a, int b, int c, int cond,
                                   const double val[3], int region)
{
    int t = m->nt;
    if (t == INT_MAX) return SPH_ERR_NOMEM;
    if (t >= m->cap_t &&
        sph_mesh_reserve(m, m->cap_n, sph__mesh_grow_cap(m->cap_t, t + 1)))
        return SPH_ERR_NOMEM;
    m->tri[t][0] = a; m->tri[t][1] = b; m->tri[t][2] = c;
    m->cond[t] = cond;
    m->val[t][0] = val ? val[0] : 0.0;
    m->val[t][1] = val ? val[1] : 0.0;
    m->val[t][2] = val ? val[2] : 0.0;
    m->region[t] = region;
    m->src[t] = -1;
    memset(m->plane[t], 0, sizeof m->plane[t]);
    memset(m->vel[t], 0, sizeof m->vel[t]);
    m->area[t] = 0.0;
    m->nt++;
    return t;
}

static inline void sph__mesh_cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static inline double sph__mesh_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Recomputes plane coefficients, unit inward normals and areas of every
 * triangle from the node positions (thesis 3.4: "for each triangle the
 * plane coefficients are computed" once after reading). Triangles with an
 * out-of-range node get zero geometry (sph_mesh_check reports them). */
static inline void sph_mesh_update(sph_mesh *m)
{
    int t;
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (t = 0; t < m->nt; t++) {
        const int *v = m->tri[t];
        double e1[3], e2[3], n[3], len;
        int k;
        memset(m->plane[t], 0, sizeof m->plane[t]);
        m->area[t] = 0.0;
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= m->nn ||
            v[1] >= m->nn || v[2] >= m->nn)
            continue;
        for (k = 0; k < 3; k++) {
            e1[k] = m->x[v[1]][k] - m->x[v[0]][k];
            e2[k] = m->x[v[2]][k] - m->x[v[0]][k];
        }
        sph__mesh_cross(e1, e2, n);
        len = sqrt(sph__mesh_dot(n, n));
        m->area[t] = 0.5 * len;
        if (!(len > 0.0)) continue;
        for (k = 0; k < 3; k++) m->plane[t][k] = n[k] / len;
        m->plane[t][3] = -sph__mesh_dot(m->plane[t], m->x[v[0]]);
    }
}

/* Moves the nodes to xnew[nn] [m] over dt [s]: each triangle's velocity
 * becomes the mean of its three nodes' (xnew - x)/dt (thesis, wall
 * deformation: "at each triangle, the velocities are calculated as the
 * average of the velocities of the three nodes"), then planes, normals and
 * areas are recomputed for the new positions. */
static inline int sph_mesh_move(sph_mesh *m, const double (*xnew)[3], double dt)
{
    int t, i, k;
    if (!(dt > 0.0) || !xnew) return SPH_ERR_ARG;
    for (i = 0; i < m->nn; i++)
        for (k = 0; k < 3; k++)
            if (!isfinite(xnew[i][k])) return SPH_ERR_NAN;
    for (t = 0; t < m->nt; t++) {
        const int *v = m->tri[t];
        for (k = 0; k < 3; k++) m->vel[t][k] = 0.0;
        for (i = 0; i < 3; i++) {
            if (v[i] < 0 || v[i] >= m->nn) continue;
            for (k = 0; k < 3; k++)
                m->vel[t][k] += (xnew[v[i]][k] - m->x[v[i]][k]) / (3.0 * dt);
        }
    }
    if (xnew != (const double (*)[3])m->x)
        memmove(m->x, xnew, (size_t)m->nn * sizeof *m->x);
    sph_mesh_update(m);
    return SPH_OK;
}

/* Enclosed volume [m^3] by the divergence theorem, positive when the
 * normals point into the enclosed fluid: V = -(1/6) sum a.(b x c). */
static inline double sph_mesh_volume(const sph_mesh *m)
{
    double v = 0.0, bc[3];
    int t;
    for (t = 0; t < m->nt; t++) {
        const int *q = m->tri[t];
        if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= m->nn ||
            q[1] >= m->nn || q[2] >= m->nn)
            continue;
        sph__mesh_cross(m->x[q[1]], m->x[q[2]], bc);
        v -= sph__mesh_dot(m->x[q[0]], bc);
    }
    return v / 6.0;
}

/* Total area [m^2] (after sph_mesh_update). */
static inline double sph_mesh_total_area(const sph_mesh *m)
{
    double a = 0.0;
    int t;
    for (t = 0; t < m->nt; t++) a += m->area[t];
    return a;
}

static inline void sph_mesh_centroid(const sph_mesh *m, int t, double c[3])
{
    int k;
    for (k = 0; k < 3; k++)
        c[k] = (m->x[m->tri[t][0]][k] + m->x[m->tri[t][1]][k] +
                m->x[m->tri[t][2]][k]) / 3.0;
}

/* Foot point of p [m] on triangle t's plane: xi = p - dist n. Returns the
 * signed distance [m] (> 0 on the fluid side); *inside = 1 when xi lies in
 * the closed triangle (barycentric coordinates >= -1e-12), the test of
 * thesis 3.4 step 5 for a mirror particle. */
static inline double sph_mesh_foot(const sph_mesh *m, int t, const double p[3],
                                   double xi[3], int *inside)
{
    const double *n = m->plane[t];
    const double *a = m->x[m->tri[t][0]], *b = m->x[m->tri[t][1]],
                 *c = m->x[m->tri[t][2]];
    double d = sph__mesh_dot(n, p) + n[3], e[3], f[3], g[3], w, tot;
    int k, ok = 1;
    for (k = 0; k < 3; k++) xi[k] = p[k] - d * n[k];
    tot = 2.0 * m->area[t];
    if (!(tot > 0.0)) ok = 0;
    /* sub-triangle areas against the normal: barycentric coordinates */
    for (k = 0; k < 3 && ok; k++) {
        const double *u = k == 0 ? b : k == 1 ? c : a;
        const double *v = k == 0 ? c : k == 1 ? a : b;
        int j;
        for (j = 0; j < 3; j++) { e[j] = u[j] - xi[j]; f[j] = v[j] - xi[j]; }
        sph__mesh_cross(e, f, g);
        w = sph__mesh_dot(g, n) / tot;
        if (w < -1e-12) ok = 0;
    }
    if (inside) *inside = ok;
    return d;
}

/* Closest point q on triangle (a, b, c) to p; returns |p - q|^2 [m^2].
 * Ericson (2005) 5.1.5: Voronoi regions of vertices, edges, face. */
static inline double sph__mesh_pt_tri_d2(const double p[3], const double a[3],
                                    const double b[3], const double c[3],
                                    double q[3])
{
    double ab[3], ac[3], ap[3], bp[3], cp[3], d1, d2, d3, d4, d5, d6, va, vb,
        vc, v, w, den, r[3];
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k]; ac[k] = c[k] - a[k]; ap[k] = p[k] - a[k];
    }
    d1 = sph__mesh_dot(ab, ap); d2 = sph__mesh_dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) { for (k = 0; k < 3; k++) r[k] = a[k]; goto done; }
    for (k = 0; k < 3; k++) bp[k] = p[k] - b[k];
    d3 = sph__mesh_dot(ab, bp); d4 = sph__mesh_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) { for (k = 0; k < 3; k++) r[k] = b[k]; goto done; }
    vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        v = d1 / (d1 - d3);
        for (k = 0; k < 3; k++) r[k] = a[k] + v * ab[k];
        goto done;
    }
    for (k = 0; k < 3; k++) cp[k] = p[k] - c[k];
    d5 = sph__mesh_dot(ab, cp); d6 = sph__mesh_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) { for (k = 0; k < 3; k++) r[k] = c[k]; goto done; }
    vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        w = d2 / (d2 - d6);
        for (k = 0; k < 3; k++) r[k] = a[k] + w * ac[k];
        goto done;
    }
    va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (k = 0; k < 3; k++) r[k] = b[k] + w * (c[k] - b[k]);
        goto done;
    }
    den = va + vb + vc;
    if (!(den != 0.0)) { for (k = 0; k < 3; k++) r[k] = a[k]; goto done; }
    v = vb / den; w = vc / den;
    for (k = 0; k < 3; k++) r[k] = a[k] + ab[k] * v + ac[k] * w;
done:
    if (q) for (k = 0; k < 3; k++) q[k] = r[k];
    for (k = 0; k < 3; k++) r[k] = p[k] - r[k];
    return sph__mesh_dot(r, r);
}

/* Distance [m] from p to triangle t and the closest point q (may be NULL). */
static inline double sph_mesh_tri_dist(const sph_mesh *m, int t,
                                       const double p[3], double q[3])
{
    return sqrt(sph__mesh_pt_tri_d2(p, m->x[m->tri[t][0]], m->x[m->tri[t][1]],
                               m->x[m->tri[t][2]], q));
}

/* Generalised winding number of the mesh at p: 1 inside a closed mesh with
 * inward normals, 0 outside, fractional near holes. O(nt) per call (Van
 * Oosterom & Strackee solid angle of each triangle). */
static inline double sph_mesh_winding(const sph_mesh *m, const double p[3])
{
    double s = 0.0;
    int t, k;
    for (t = 0; t < m->nt; t++) {
        double a[3], b[3], c[3], la, lb, lc, bc[3], num, den;
        for (k = 0; k < 3; k++) {
            a[k] = m->x[m->tri[t][0]][k] - p[k];
            b[k] = m->x[m->tri[t][1]][k] - p[k];
            c[k] = m->x[m->tri[t][2]][k] - p[k];
        }
        la = sqrt(sph__mesh_dot(a, a)); lb = sqrt(sph__mesh_dot(b, b));
        lc = sqrt(sph__mesh_dot(c, c));
        sph__mesh_cross(b, c, bc);
        num = sph__mesh_dot(a, bc);
        den = la * lb * lc + sph__mesh_dot(a, b) * lc + sph__mesh_dot(a, c) * lb +
              sph__mesh_dot(b, c) * la;
        s += 2.0 * atan2(num, den);
    }
    return -s / (4.0 * SPH_MESH_PI); /* minus: our normals point inward */
}

/* Sets condition cond (< 0: keep), values val (NULL: keep) and region
 * (< 0: keep) of every triangle for which pred(centroid, inward normal,
 * user) is non-zero: the way to tag STL meshes (e.g. "normal = +x and
 * centroid x < 1e-6: inlet"). Needs sph_mesh_update() geometry. Returns
 * the number of triangles changed. */
static inline int sph_mesh_assign(sph_mesh *m,
                                  int (*pred)(const double c[3],
                                              const double n[3], void *user),
                                  void *user, int cond, const double val[3],
                                  int region)
{
    int t, n = 0, k;
    double c[3];
    if (!pred) return SPH_ERR_ARG;
    for (t = 0; t < m->nt; t++) {
        sph_mesh_centroid(m, t, c);
        if (!pred(c, m->plane[t], user)) continue;
        if (cond >= 0) m->cond[t] = cond;
        if (val) for (k = 0; k < 3; k++) m->val[t][k] = val[k];
        if (region >= 0) m->region[t] = region;
        n++;
    }
    return n;
}

/* Appends src's nodes and triangles (conditions, regions kept) to dst, e.g.
 * a wall STL and an inlet STL read separately and tagged; follow with
 * sph_mesh_weld() to join them. */
static inline int sph_mesh_append(sph_mesh *dst, const sph_mesh *src)
{
    int i, t, base = dst->nn;
    if (src->nn > INT_MAX - dst->nn || src->nt > INT_MAX - dst->nt)
        return SPH_ERR_NOMEM;
    if (sph_mesh_reserve(dst, dst->nn + src->nn, dst->nt + src->nt))
        return SPH_ERR_NOMEM;
    for (i = 0; i < src->nn; i++)
        sph_mesh_add_node(dst, src->x[i][0], src->x[i][1], src->x[i][2]);
    for (t = 0; t < src->nt; t++) {
        int u = sph_mesh_add_tri(dst, src->tri[t][0] + base,
                                 src->tri[t][1] + base, src->tri[t][2] + base,
                                 src->cond[t], src->val[t], src->region[t]);
        dst->src[u] = src->src[t];
        memcpy(dst->vel[u], src->vel[t], sizeof dst->vel[u]);
    }
    sph_mesh_update(dst);
    return SPH_OK;
}

/* ------------------------------------------------------------------ */
/* Welding                                                              */

typedef struct { double key; int idx; } sph__mesh_keyidx;

static inline int sph__mesh_cmp_keyidx(const void *pa, const void *pb)
{
    const sph__mesh_keyidx *a = (const sph__mesh_keyidx *)pa, *b = (const sph__mesh_keyidx *)pb;
    if (a->key < b->key) return -1;
    if (a->key > b->key) return 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

static inline int sph__mesh_uf_find(int *par, int i)
{
    while (par[i] != i) { par[i] = par[par[i]]; i = par[i]; }
    return i;
}

/* Merges nodes closer than tol [m] (tol < 0: only bit-identical ones; 0:
 * 1e-9 x bounding-box diagonal), renumbers triangles and drops unused
 * nodes. A merged node keeps the position of its lowest-numbered member,
 * so positions are never averaged. Triangles that become degenerate are
 * kept (sph_mesh_check reports them). Node order: by first member. Cost
 * O(n log n) for well-spread nodes (sort along an oblique axis, sweep
 * within tol). */
static inline int sph_mesh_weld(sph_mesh *m, double tol)
{
    sph__mesh_keyidx *ki;
    int *par, *newi, i, j, n = m->nn, nn = 0, t, k;
    double tol2;
    if (n == 0) return SPH_OK;
    if (tol == 0.0) {
        double lo[3], hi[3], d2 = 0.0;
        for (k = 0; k < 3; k++) lo[k] = hi[k] = m->x[0][k];
        for (i = 1; i < n; i++)
            for (k = 0; k < 3; k++) {
                if (m->x[i][k] < lo[k]) lo[k] = m->x[i][k];
                if (m->x[i][k] > hi[k]) hi[k] = m->x[i][k];
            }
        for (k = 0; k < 3; k++) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        tol = 1e-9 * sqrt(d2);
    }
    if (tol < 0.0) tol = 0.0;
    tol2 = tol * tol;
    ki = (sph__mesh_keyidx *)malloc((size_t)n * sizeof *ki);
    par = (int *)malloc((size_t)n * sizeof *par);
    newi = (int *)malloc((size_t)n * sizeof *newi);
    if (!ki || !par || !newi) {
        free(ki); free(par); free(newi);
        return SPH_ERR_NOMEM;
    }
    /* sweep along an oblique key, not x: a flat cap at constant x would make
     * a sweep along x quadratic. |key_i - key_j| <= 2.04 |x_i - x_j|. */
    for (i = 0; i < n; i++) {
        ki[i].key = m->x[i][0] + 0.6180339887 * m->x[i][1] + 0.4142135624 * m->x[i][2];
        ki[i].idx = i;
        par[i] = i;
    }
    qsort(ki, (size_t)n, sizeof *ki, sph__mesh_cmp_keyidx);
    for (i = 0; i < n; i++) {
        const double *p = m->x[ki[i].idx];
        for (j = i + 1; j < n && ki[j].key - ki[i].key <= 2.04 * tol; j++) {
            const double *q = m->x[ki[j].idx];
            double d2 = 0.0;
            for (k = 0; k < 3; k++) d2 += (p[k] - q[k]) * (p[k] - q[k]);
            if (d2 <= tol2) {
                int ra = sph__mesh_uf_find(par, ki[i].idx),
                    rb = sph__mesh_uf_find(par, ki[j].idx);
                if (ra < rb) par[rb] = ra; else if (rb < ra) par[ra] = rb;
            }
        }
    }
    /* mark used roots, then number them in order */
    for (i = 0; i < n; i++) newi[i] = -1;
    for (t = 0; t < m->nt; t++)
        for (k = 0; k < 3; k++) {
            int v = m->tri[t][k];
            if (v >= 0 && v < n) newi[sph__mesh_uf_find(par, v)] = 0;
        }
    for (i = 0; i < n; i++)
        if (newi[i] == 0) {
            newi[i] = nn;
            memmove(m->x[nn], m->x[i], sizeof m->x[0]);
            nn++;
        }
    for (t = 0; t < m->nt; t++)
        for (k = 0; k < 3; k++) {
            int v = m->tri[t][k];
            if (v >= 0 && v < n) m->tri[t][k] = newi[sph__mesh_uf_find(par, v)];
        }
    m->nn = nn;
    free(ki); free(par); free(newi);
    sph_mesh_update(m);
    return SPH_OK;
}

/* ------------------------------------------------------------------ */
/* Checks                                                               */

typedef struct { int a, b, t, fwd; } sph__mesh_edge;

static inline int sph__mesh_cmp_edge(const void *pa, const void *pb)
{
    const sph__mesh_edge *x = (const sph__mesh_edge *)pa, *y = (const sph__mesh_edge *)pb;
    if (x->a != y->a) return x->a < y->a ? -1 : 1;
    if (x->b != y->b) return x->b < y->b ? -1 : 1;
    return (x->t > y->t) - (x->t < y->t);
}

typedef struct { int v[3], t; } sph__mesh_trikey;

static inline int sph__mesh_cmp_trikey(const void *pa, const void *pb)
{
    const sph__mesh_trikey *x = (const sph__mesh_trikey *)pa, *y = (const sph__mesh_trikey *)pb;
    int k;
    for (k = 0; k < 3; k++)
        if (x->v[k] != y->v[k]) return x->v[k] < y->v[k] ? -1 : 1;
    return (x->t > y->t) - (x->t < y->t);
}

static inline void sph__mesh_sort3(int v[3])
{
    int s;
    if (v[0] > v[1]) { s = v[0]; v[0] = v[1]; v[1] = s; }
    if (v[1] > v[2]) { s = v[1]; v[1] = v[2]; v[2] = s; }
    if (v[0] > v[1]) { s = v[0]; v[0] = v[1]; v[1] = s; }
}

/* "triangle 5 (line 23)" into buf; src lines are the file's */
static inline void sph__mesh_tri_name(const sph_mesh *m, int t, int binary,
                                 char *buf, size_t n)
{
    if (m->src[t] < 0) snprintf(buf, n, "triangle %d", t + 1);
    else if (binary) snprintf(buf, n, "triangle %d (offset %ld)", t + 1, m->src[t]);
    else snprintf(buf, n, "triangle %d (line %ld)", t + 1, m->src[t]);
}

static inline int sph__mesh_check_err(const sph_mesh *m, sph_mesh_error *e,
                                 int binary, int t, const char *why)
{
    char tn[64], msg[330];
    sph__mesh_tri_name(m, t, binary, tn, sizeof tn);
    snprintf(msg, sizeof msg, "%.63s: %.255s", tn, why);
    if (m->src[t] < 0) return sph__mesh_err(e, SPH_ERR_MESH, 0, -1, t, msg);
    if (binary) return sph__mesh_err(e, SPH_ERR_MESH, 0, m->src[t], t, msg);
    return sph__mesh_err(e, SPH_ERR_MESH, (int)m->src[t], -1, t, msg);
}

/* Runs the checks listed at the top (skip: SPH_MESH_CHECK_* bits to leave
 * out; node indices and finite coordinates are always checked) and stops at
 * the first failure: SPH_ERR_MESH (SPH_ERR_NAN for a non-finite node) with
 * the triangle, its source line (or offset, when binary != 0) and a reason
 * in e. Open meshes report the number of open edges and one of them.
 * Calls nothing that changes m except sph_mesh_update() beforehand is
 * assumed (areas and planes current). O(nt log nt). */
static inline int sph_mesh_check_ex(const sph_mesh *m, int skip, int binary,
                                    sph_mesh_error *e)
{
    int t, k, i, nopen = 0, open_ex = -1, nm_ex = -1, st = SPH_OK;
    sph__mesh_edge *ed;
    char why[256];
    if (m->nt <= 0 || m->nn <= 0)
        return sph__mesh_err(e, SPH_ERR_MESH, 0, -1, -1, "no triangles");
    for (i = 0; i < m->nn; i++)
        for (k = 0; k < 3; k++)
            if (!isfinite(m->x[i][k])) {
                snprintf(why, sizeof why, "node %d has a non-finite coordinate", i + 1);
                return sph__mesh_err(e, SPH_ERR_NAN, 0, -1, -1, why);
            }
    for (t = 0; t < m->nt; t++)
        for (k = 0; k < 3; k++)
            if (m->tri[t][k] < 0 || m->tri[t][k] >= m->nn) {
                snprintf(why, sizeof why, "node index %d out of range 1..%d",
                         m->tri[t][k] + 1, m->nn);
                return sph__mesh_check_err(m, e, binary, t, why);
            }
    if (!(skip & SPH_MESH_CHECK_DEGENERATE))
        for (t = 0; t < m->nt; t++) {
            const int *v = m->tri[t];
            double lmax = 0.0;
            for (k = 0; k < 3; k++) {
                const double *p = m->x[v[k]], *q = m->x[v[(k + 1) % 3]];
                double l2 = (p[0] - q[0]) * (p[0] - q[0]) +
                            (p[1] - q[1]) * (p[1] - q[1]) +
                            (p[2] - q[2]) * (p[2] - q[2]);
                if (l2 > lmax) lmax = l2;
            }
            if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] ||
                !(m->area[t] > 1e-12 * lmax)) {
                snprintf(why, sizeof why,
                         "degenerate (area %.3g m^2, nodes %d %d %d)",
                         m->area[t], v[0] + 1, v[1] + 1, v[2] + 1);
                return sph__mesh_check_err(m, e, binary, t, why);
            }
        }
    if (!(skip & SPH_MESH_CHECK_DUPLICATE)) {
        sph__mesh_trikey *tk = (sph__mesh_trikey *)malloc((size_t)m->nt * sizeof *tk);
        if (!tk) return SPH_ERR_NOMEM;
        for (t = 0; t < m->nt; t++) {
            memcpy(tk[t].v, m->tri[t], sizeof tk[t].v);
            sph__mesh_sort3(tk[t].v);
            tk[t].t = t;
        }
        qsort(tk, (size_t)m->nt, sizeof *tk, sph__mesh_cmp_trikey);
        for (t = 1; t < m->nt; t++)
            if (!memcmp(tk[t].v, tk[t - 1].v, sizeof tk[t].v)) {
                int a = tk[t - 1].t, b = tk[t].t;
                char tn[64];
                sph__mesh_tri_name(m, a, binary, tn, sizeof tn);
                snprintf(why, sizeof why, "duplicate of %s (nodes %d %d %d)",
                         tn, tk[t].v[0] + 1, tk[t].v[1] + 1, tk[t].v[2] + 1);
                free(tk);
                return sph__mesh_check_err(m, e, binary, b, why);
            }
        free(tk);
    }
    if ((skip & (SPH_MESH_CHECK_CLOSED | SPH_MESH_CHECK_ORIENT)) ==
        (SPH_MESH_CHECK_CLOSED | SPH_MESH_CHECK_ORIENT))
        return SPH_OK;
    if ((size_t)m->nt > SIZE_MAX / (3 * sizeof *ed)) return SPH_ERR_NOMEM;
    ed = (sph__mesh_edge *)malloc((size_t)m->nt * 3 * sizeof *ed);
    if (!ed) return SPH_ERR_NOMEM;
    for (t = 0; t < m->nt; t++)
        for (k = 0; k < 3; k++) {
            int a = m->tri[t][k], b = m->tri[t][(k + 1) % 3];
            sph__mesh_edge *p = &ed[3 * t + k];
            p->a = a < b ? a : b; p->b = a < b ? b : a;
            p->t = t; p->fwd = a < b;
        }
    qsort(ed, (size_t)m->nt * 3, sizeof *ed, sph__mesh_cmp_edge);
    for (i = 0; i < 3 * m->nt;) {
        int j = i;
        while (j < 3 * m->nt && ed[j].a == ed[i].a && ed[j].b == ed[i].b) j++;
        if (j - i == 1) {
            if (nopen++ == 0) open_ex = i;
        } else if (j - i > 2) {
            if (nm_ex < 0) nm_ex = i;
        } else if (ed[i].fwd == ed[i + 1].fwd &&
                   !(skip & SPH_MESH_CHECK_ORIENT) && st == SPH_OK) {
            snprintf(why, sizeof why,
                     "inconsistent orientation: edge %d-%d is walked the "
                     "same way by triangle %d, flip one of them",
                     ed[i].a + 1, ed[i].b + 1, ed[i].t + 1);
            st = sph__mesh_check_err(m, e, binary, ed[i + 1].t, why);
        }
        i = j;
    }
    if (!(skip & SPH_MESH_CHECK_CLOSED)) {
        if (nopen > 0) {
            snprintf(why, sizeof why,
                     "mesh not closed: %d open edge%s, e.g. edge %d-%d "
                     "used by this triangle only",
                     nopen, nopen > 1 ? "s" : "", ed[open_ex].a + 1,
                     ed[open_ex].b + 1);
            st = sph__mesh_check_err(m, e, binary, ed[open_ex].t, why);
            free(ed);
            return st;
        }
        if (nm_ex >= 0) {
            snprintf(why, sizeof why,
                     "non-manifold edge %d-%d: used by more than two triangles",
                     ed[nm_ex].a + 1, ed[nm_ex].b + 1);
            st = sph__mesh_check_err(m, e, binary, ed[nm_ex].t, why);
            free(ed);
            return st;
        }
    }
    free(ed);
    if (st != SPH_OK) return st;
    if (!(skip & SPH_MESH_CHECK_ORIENT) && !(skip & SPH_MESH_CHECK_CLOSED)) {
        double v = sph_mesh_volume(m);
        if (!(v > 0.0)) {
            snprintf(why, sizeof why,
                     "normals point out of the fluid (enclosed volume %.6g "
                     "m^3 <= 0): reverse every triangle", v);
            return sph__mesh_err(e, SPH_ERR_MESH, 0, -1, -1, why);
        }
    }
    return SPH_OK;
}

static inline int sph_mesh_check(const sph_mesh *m, int skip, sph_mesh_error *e)
{
    if (e && !e->file[0]) sph__mesh_err_clear(e, "<mesh>");
    return sph_mesh_check_ex(m, skip, 0, e);
}

/* ------------------------------------------------------------------ */
/* Text parsing helpers (memory buffers, explicit length, NUL-safe)     */

#define SPH__LINE_MAX 1024

typedef struct { const char *buf; size_t len, pos; int line; } sph__mesh_lines;

/* Next line into out (NUL-terminated, CR stripped). Returns 1, 0 at end of
 * input, or -1 (line too long) / -2 (NUL byte) with L->line at that line. */
static inline int sph__mesh_next_line(sph__mesh_lines *L, char *out)
{
    const char *s, *nl;
    size_t n;
    if (L->pos >= L->len) return 0;
    s = L->buf + L->pos;
    nl = (const char *)memchr(s, '\n', L->len - L->pos);
    n = nl ? (size_t)(nl - s) : L->len - L->pos;
    L->pos += n + (nl ? 1 : 0);
    if (L->line < INT_MAX) L->line++;
    if (n > 0 && s[n - 1] == '\r') n--;
    if (n >= SPH__LINE_MAX) return -1;
    if (memchr(s, '\0', n)) return -2;
    memcpy(out, s, n);
    out[n] = '\0';
    return 1;
}

static inline int sph__mesh_isspace(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* Splits line in place into at most maxt tokens; returns the token count
 * (maxt + 1 when there are more). */
static inline int sph__mesh_split(char *s, char **tok, int maxt)
{
    int n = 0;
    for (;;) {
        while (*s && sph__mesh_isspace(*s)) s++;
        if (!*s) return n;
        if (n == maxt) return maxt + 1;
        tok[n++] = s;
        while (*s && !sph__mesh_isspace(*s)) s++;
        if (*s) *s++ = '\0';
    }
}

/* 0: a finite number; SPH_ERR_PARSE: not a number; SPH_ERR_NAN: NaN/inf
 * (including overflow to inf). */
static inline int sph__mesh_num(const char *tok, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(tok, &end);
    if (end == tok || *end) return SPH_ERR_PARSE;
    if (!isfinite(*v)) return SPH_ERR_NAN;
    return SPH_OK;
}

static inline int sph__mesh_int(const char *tok, long *v)
{
    char *end;
    errno = 0;
    *v = strtol(tok, &end, 10);
    if (end == tok || *end || errno == ERANGE) return SPH_ERR_PARSE;
    return SPH_OK;
}

static inline int sph__mesh_streqi(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a, y = *b;
        if (x >= 'A' && x <= 'Z') x = (char)(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z') y = (char)(y - 'A' + 'a');
        if (x != y) return 0;
    }
    return *a == *b;
}

/* Condition from its file name; -1 if unknown. */
static inline int sph_mesh_cond_from_name(const char *s)
{
    if (sph__mesh_streqi(s, "adherence")) return SPH_MESH_ADHERENCE;
    if (sph__mesh_streqi(s, "slip") || sph__mesh_streqi(s, "free-slip") ||
        sph__mesh_streqi(s, "free_slip") || sph__mesh_streqi(s, "freeslip"))
        return SPH_MESH_SLIP;
    if (sph__mesh_streqi(s, "velocity")) return SPH_MESH_VELOCITY;
    if (sph__mesh_streqi(s, "pressure")) return SPH_MESH_PRESSURE;
    if (sph__mesh_streqi(s, "inlet")) return SPH_MESH_INLET;
    return -1;
}

static inline const char *sph_mesh_cond_name(int c)
{
    switch (c) {
    case SPH_MESH_ADHERENCE: return "adherence";
    case SPH_MESH_SLIP: return "slip";
    case SPH_MESH_VELOCITY: return "velocity";
    case SPH_MESH_PRESSURE: return "pressure";
    case SPH_MESH_INLET: return "inlet";
    default: return "unknown";
    }
}

static inline int sph__mesh_is_blank(const char *s)
{
    while (*s && sph__mesh_isspace(*s)) s++;
    return *s == '\0';
}

static inline int sph__mesh_line_err(sph_mesh_error *e, int r, int line)
{
    return sph__mesh_err(e, SPH_ERR_PARSE, line, -1, -1,
                    r == -1 ? "line longer than 1023 characters"
                            : "NUL byte in a text file");
}

/* Reads n numbers from the tokens into v; returns status with a message. */
static inline int sph__mesh_nums(char **tok, int ntok, int n, double *v,
                            const char *what, int line, sph_mesh_error *e)
{
    char why[256];
    int k, r;
    if (ntok != n) {
        snprintf(why, sizeof why, "%s: expected %d numbers, found %s%d field%s",
                 what, n, ntok > n ? "more than " : "", ntok > n ? n : ntok,
                 (ntok > n ? n : ntok) == 1 ? "" : "s");
        return sph__mesh_err(e, SPH_ERR_PARSE, line, -1, -1, why);
    }
    for (k = 0; k < n; k++) {
        r = sph__mesh_num(tok[k], &v[k]);
        if (r == SPH_ERR_PARSE) {
            snprintf(why, sizeof why, "%s: field %d '%.40s' is not a number",
                     what, k + 1, tok[k]);
            return sph__mesh_err(e, r, line, -1, -1, why);
        }
        if (r == SPH_ERR_NAN) {
            snprintf(why, sizeof why, "%s: field %d '%.40s' is NaN or infinite",
                     what, k + 1, tok[k]);
            return sph__mesh_err(e, r, line, -1, -1, why);
        }
    }
    return SPH_OK;
}

static inline void sph__mesh_default_desc(const sph_mesh_read_desc *d,
                                     sph_mesh_read_desc *o)
{
    if (d) *o = *d; else memset(o, 0, sizeof *o);
}

/* ------------------------------------------------------------------ */
/* Boundary file (thesis Appendix A)                                    */

/* Parses a boundary file held in buf[len] (need not be NUL-terminated);
 * name is used in messages (NULL: "<memory>"). m must be empty (init or
 * freed) and receives the mesh (geometry computed) on success; on failure
 * m is freed and e says where and why. Then runs sph_mesh_check (d->skip). */
static inline int sph_mesh_read_boundary_mem(const void *buf, size_t len,
                                             const char *name,
                                             const sph_mesh_read_desc *d,
                                             sph_mesh *m, sph_mesh_error *e)
{
    sph__mesh_lines L;
    char line[SPH__LINE_MAX], why[300], *tok[8];
    int r, n, st;
    double v[3];
    sph_mesh_read_desc dd;
    sph__mesh_default_desc(d, &dd);
    sph__mesh_err_clear(e, name);
    sph_mesh_init(m);
    if (!buf && len) return sph__mesh_err(e, SPH_ERR_ARG, 0, -1, -1, "NULL buffer");
    L.buf = (const char *)buf; L.len = len; L.pos = 0; L.line = 0;
    /* nodes up to the first empty line */
    for (;;) {
        r = sph__mesh_next_line(&L, line);
        if (r < 0) { st = sph__mesh_line_err(e, r, L.line); goto fail; }
        if (r == 0) {
            st = sph__mesh_err(e, SPH_ERR_PARSE, L.line + 1, -1, -1,
                          m->nn ? "truncated: end of file in the node list "
                                  "(expected an empty line, then triangles)"
                                : "empty file: expected node lines 'x y z'");
            goto fail;
        }
        if (sph__mesh_is_blank(line)) {
            if (m->nn == 0) {
                st = sph__mesh_err(e, SPH_ERR_PARSE, L.line, -1, -1,
                              "empty line before any node: expected 'x y z'");
                goto fail;
            }
            break;
        }
        n = sph__mesh_split(line, tok, 7);
        st = sph__mesh_nums(tok, n, 3, v, "node line 'x y z'", L.line, e);
        if (st) goto fail;
        if (sph_mesh_add_node(m, v[0], v[1], v[2]) < 0) {
            st = sph__mesh_err(e, SPH_ERR_NOMEM, L.line, -1, -1, "out of memory");
            goto fail;
        }
    }
    /* triangle blocks */
    for (;;) {
        long idx[4];
        int k, cond, tline, t;
        char *cname;
        r = sph__mesh_next_line(&L, line);
        if (r < 0) { st = sph__mesh_line_err(e, r, L.line); goto fail; }
        if (r == 0) break;
        if (sph__mesh_is_blank(line)) continue;
        tline = L.line;
        n = sph__mesh_split(line, tok, 7);
        if (n != 4 && n != 5) {
            snprintf(why, sizeof why,
                     "triangle line: expected 'n1 n2 n3 flag' (optionally "
                     "followed by the condition), found %s%d field%s",
                     n > 7 ? "more than " : "", n > 7 ? 7 : n, n == 1 ? "" : "s");
            st = sph__mesh_err(e, SPH_ERR_PARSE, tline, -1, -1, why);
            goto fail;
        }
        for (k = 0; k < 4; k++)
            if (sph__mesh_int(tok[k], &idx[k])) {
                snprintf(why, sizeof why,
                         "triangle line 'n1 n2 n3 flag': field %d '%.40s' is "
                         "not an integer", k + 1, tok[k]);
                st = sph__mesh_err(e, SPH_ERR_PARSE, tline, -1, -1, why);
                goto fail;
            }
        for (k = 0; k < 3; k++)
            if (idx[k] < 1 || idx[k] > m->nn) {
                snprintf(why, sizeof why, "node index %ld out of range 1..%d",
                         idx[k], m->nn);
                st = sph__mesh_err(e, SPH_ERR_PARSE, tline, -1, -1, why);
                goto fail;
            }
        if (idx[3] < INT_MIN || idx[3] > INT_MAX) {
            st = sph__mesh_err(e, SPH_ERR_PARSE, tline, -1, -1, "flag out of int range");
            goto fail;
        }
        if (n == 5) cname = tok[4];
        else {
            r = sph__mesh_next_line(&L, line);
            if (r < 0) { st = sph__mesh_line_err(e, r, L.line); goto fail; }
            if (r == 0) {
                st = sph__mesh_err(e, SPH_ERR_PARSE, L.line + 1, -1, -1,
                              "truncated: end of file after a triangle line, "
                              "expected the condition name");
                goto fail;
            }
            n = sph__mesh_split(line, tok, 3);
            if (n != 1) {
                snprintf(why, sizeof why,
                         "expected one condition name (adherence, slip, "
                         "velocity, pressure, inlet), found %d fields", n);
                st = sph__mesh_err(e, SPH_ERR_PARSE, L.line, -1, -1, why);
                goto fail;
            }
            cname = tok[0];
        }
        cond = sph_mesh_cond_from_name(cname);
        if (cond < 0) {
            snprintf(why, sizeof why,
                     "unknown condition '%.40s' (expected adherence, slip, "
                     "velocity, pressure or inlet)", cname);
            st = sph__mesh_err(e, SPH_ERR_PARSE, L.line, -1, -1, why);
            goto fail;
        }
        r = sph__mesh_next_line(&L, line);
        if (r < 0) { st = sph__mesh_line_err(e, r, L.line); goto fail; }
        if (r == 0) {
            st = sph__mesh_err(e, SPH_ERR_PARSE, L.line + 1, -1, -1,
                          "truncated: end of file after the condition name, "
                          "expected its three values");
            goto fail;
        }
        n = sph__mesh_split(line, tok, 7);
        st = sph__mesh_nums(tok, n, 3, v, "condition values", L.line, e);
        if (st) goto fail;
        t = sph_mesh_add_tri(m, (int)idx[0] - 1, (int)idx[1] - 1,
                             (int)idx[2] - 1, cond, v, (int)idx[3]);
        if (t < 0) {
            st = sph__mesh_err(e, SPH_ERR_NOMEM, tline, -1, -1, "out of memory");
            goto fail;
        }
        m->src[t] = tline;
        r = sph__mesh_next_line(&L, line);
        if (r < 0) { st = sph__mesh_line_err(e, r, L.line); goto fail; }
        if (r == 0) break;
        if (!sph__mesh_is_blank(line)) {
            st = sph__mesh_err(e, SPH_ERR_PARSE, L.line, -1, -1,
                          "expected an empty line after the triangle's three "
                          "values (wrong number of value lines?)");
            goto fail;
        }
    }
    if (m->nt == 0) {
        st = sph__mesh_err(e, SPH_ERR_PARSE, L.line + 1, -1, -1,
                      "truncated: no triangles after the node list");
        goto fail;
    }
    sph_mesh_update(m);
    st = sph_mesh_check_ex(m, dd.skip, 0, e);
    if (st) goto fail;
    return SPH_OK;
fail:
    sph_mesh_free(m);
    return st;
}

/* Whole file into a malloc'd buffer. */
static inline int sph__mesh_slurp(const char *path, char **buf, size_t *len,
                             sph_mesh_error *e)
{
    FILE *f;
    size_t cap = 1 << 16, n = 0, got;
    char *b, *nb;
    *buf = NULL; *len = 0;
    sph__mesh_err_clear(e, path);
    if (!path) return sph__mesh_err(e, SPH_ERR_ARG, 0, -1, -1, "NULL path");
    f = fopen(path, "rb");
    if (!f) return sph__mesh_err(e, SPH_ERR_IO, 0, -1, -1, "cannot open file");
    b = (char *)malloc(cap);
    if (!b) { fclose(f); return SPH_ERR_NOMEM; }
    while ((got = fread(b + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            if (cap > SIZE_MAX / 2) { free(b); fclose(f); return SPH_ERR_NOMEM; }
            nb = (char *)realloc(b, cap * 2);
            if (!nb) { free(b); fclose(f); return SPH_ERR_NOMEM; }
            b = nb; cap *= 2;
        }
    }
    if (ferror(f)) {
        free(b); fclose(f);
        return sph__mesh_err(e, SPH_ERR_IO, 0, -1, -1, "read error");
    }
    fclose(f);
    *buf = b; *len = n;
    return SPH_OK;
}

/* Reads a boundary file from path (see sph_mesh_read_boundary_mem). */
static inline int sph_mesh_read_boundary(const char *path,
                                         const sph_mesh_read_desc *d,
                                         sph_mesh *m, sph_mesh_error *e)
{
    char *b; size_t n; int st;
    sph_mesh_init(m);
    st = sph__mesh_slurp(path, &b, &n, e);
    if (st) return st;
    st = sph_mesh_read_boundary_mem(b, n, path, d, m, e);
    free(b);
    return st;
}

/* Writes m as a boundary file (four-line triangle blocks, %.16e numbers,
 * region as the flag). */
static inline int sph_mesh_write_boundary_file(const sph_mesh *m, FILE *f)
{
    int i, t;
    for (i = 0; i < m->nn; i++)
        fprintf(f, "%.16e %.16e %.16e\n", m->x[i][0], m->x[i][1], m->x[i][2]);
    fprintf(f, "\n");
    for (t = 0; t < m->nt; t++)
        fprintf(f, "%d %d %d %d\n%s\n%.16e %.16e %.16e\n\n", m->tri[t][0] + 1,
                m->tri[t][1] + 1, m->tri[t][2] + 1, m->region[t],
                sph_mesh_cond_name(m->cond[t]), m->val[t][0], m->val[t][1],
                m->val[t][2]);
    return ferror(f) ? SPH_ERR_IO : SPH_OK;
}

static inline int sph_mesh_write_boundary(const char *path, const sph_mesh *m,
                                          sph_mesh_error *e)
{
    FILE *f;
    int st;
    sph__mesh_err_clear(e, path);
    f = fopen(path, "w");
    if (!f) return sph__mesh_err(e, SPH_ERR_IO, 0, -1, -1, "cannot create file");
    st = sph_mesh_write_boundary_file(m, f);
    if (fclose(f) != 0) st = SPH_ERR_IO;
    return st ? sph__mesh_err(e, st, 0, -1, -1, "write failed") : SPH_OK;
}

/* ------------------------------------------------------------------ */
/* STL                                                                  */

/* Token reader for ASCII STL: whitespace-separated, tracks lines. Returns
 * 1 with tok, 0 at end, -1 token too long, -2 NUL/non-text byte. */
typedef struct { const char *buf; size_t len, pos; int line; } sph__mesh_toks;

static inline int sph__mesh_next_tok(sph__mesh_toks *T, char *tok, size_t cap, int *line)
{
    size_t n = 0;
    for (;;) {
        char c;
        if (T->pos >= T->len) return 0;
        c = T->buf[T->pos];
        if (c == '\n') { if (T->line < INT_MAX) T->line++; T->pos++; continue; }
        if (sph__mesh_isspace(c)) { T->pos++; continue; }
        break;
    }
    *line = T->line;
    while (T->pos < T->len) {
        char c = T->buf[T->pos];
        if (c == '\n' || sph__mesh_isspace(c)) break;
        if (c == '\0') return -2;
        if (n + 1 >= cap) return -1;
        tok[n++] = c;
        T->pos++;
    }
    tok[n] = '\0';
    return 1;
}

/* Skips the rest of a line (a solid's name); -2 at a NUL byte. */
static inline int sph__mesh_skip_line(sph__mesh_toks *T)
{
    while (T->pos < T->len && T->buf[T->pos] != '\n')
        if (T->buf[T->pos++] == '\0') return -2;
    return 0;
}

static inline int sph__mesh_stl_ascii(const char *buf, size_t len, sph_mesh *m,
                                 sph_mesh_error *e)
{
    sph__mesh_toks T;
    char tok[128], why[300];
    int r, line = 1, nsolid = 0;
    T.buf = buf; T.len = len; T.pos = 0; T.line = 1;
#define SPH__TOK(what) do { \
        r = sph__mesh_next_tok(&T, tok, sizeof tok, &line); \
        if (r == 0) { snprintf(why, sizeof why, \
            "truncated: end of file, expected %s", what); \
            return sph__mesh_err(e, SPH_ERR_PARSE, T.line, -1, -1, why); } \
        if (r < 0) return sph__mesh_err(e, SPH_ERR_PARSE, T.line, -1, -1, r == -1 ? \
            "token longer than 127 characters" : \
            "NUL byte: not ASCII STL (a binary STL whose header starts with " \
            "'solid' but whose size does not match its triangle count?)"); \
    } while (0)
#define SPH__KEY(word) do { SPH__TOK("'" word "'"); \
        if (!sph__mesh_streqi(tok, word)) { snprintf(why, sizeof why, \
            "expected '%s', found '%.40s'", word, tok); \
            return sph__mesh_err(e, SPH_ERR_PARSE, line, -1, -1, why); } } while (0)
    for (;;) {
        r = sph__mesh_next_tok(&T, tok, sizeof tok, &line);
        if (r == 0 && nsolid > 0) break;
        if (r == 0) return sph__mesh_err(e, SPH_ERR_PARSE, T.line, -1, -1,
                                    "empty file: expected 'solid'");
        if (r < 0) return sph__mesh_err(e, SPH_ERR_PARSE, T.line, -1, -1,
                                   "not an ASCII STL (NUL byte or long token)");
        if (!sph__mesh_streqi(tok, "solid")) {
            snprintf(why, sizeof why, "expected 'solid', found '%.40s'", tok);
            return sph__mesh_err(e, SPH_ERR_PARSE, line, -1, -1, why);
        }
        nsolid++;
        if (sph__mesh_skip_line(&T)) /* the solid's name, any text */
            return sph__mesh_err(e, SPH_ERR_PARSE, T.line, -1, -1,
                            "NUL byte: not ASCII STL (a binary STL whose header "
                            "starts with 'solid' but whose size does not match "
                            "its triangle count?)");
        for (;;) {
            double nv[3], v[3][3];
            int k, vi[3], t, fline;
            SPH__TOK("'facet' or 'endsolid'");
            if (sph__mesh_streqi(tok, "endsolid")) {
                if (sph__mesh_skip_line(&T))
                    return sph__mesh_err(e, SPH_ERR_PARSE, T.line, -1, -1,
                                    "NUL byte in an ASCII STL");
                break;
            }
            if (!sph__mesh_streqi(tok, "facet")) {
                snprintf(why, sizeof why,
                         "expected 'facet' or 'endsolid', found '%.40s'", tok);
                return sph__mesh_err(e, SPH_ERR_PARSE, line, -1, -1, why);
            }
            fline = line;
            SPH__KEY("normal");
            for (k = 0; k < 3; k++) {
                SPH__TOK("a normal component");
                r = sph__mesh_num(tok, &nv[k]);
                if (r) {
                    snprintf(why, sizeof why, "facet normal component '%.40s' "
                             "is %s", tok, r == SPH_ERR_NAN ? "NaN or infinite"
                             : "not a number");
                    return sph__mesh_err(e, r, line, -1, -1, why);
                }
            }
            SPH__KEY("outer");
            SPH__KEY("loop");
            for (k = 0; k < 9; k++) {
                if (k % 3 == 0) SPH__KEY("vertex");
                SPH__TOK("a vertex coordinate");
                r = sph__mesh_num(tok, &v[k / 3][k % 3]);
                if (r) {
                    snprintf(why, sizeof why, "vertex coordinate '%.40s' is %s",
                             tok, r == SPH_ERR_NAN ? "NaN or infinite"
                                                   : "not a number");
                    return sph__mesh_err(e, r, line, -1, -1, why);
                }
            }
            SPH__KEY("endloop");
            SPH__KEY("endfacet");
            for (k = 0; k < 3; k++) {
                vi[k] = sph_mesh_add_node(m, v[k][0], v[k][1], v[k][2]);
                if (vi[k] < 0) return sph__mesh_err(e, SPH_ERR_NOMEM, line, -1, -1,
                                               "out of memory");
            }
            /* STL: right-hand normal outward; ours inward: swap 2 and 3 */
            t = sph_mesh_add_tri(m, vi[0], vi[2], vi[1], SPH_MESH_ADHERENCE,
                                 NULL, SPH_MESH_REGION_WALL);
            if (t < 0) return sph__mesh_err(e, SPH_ERR_NOMEM, line, -1, -1,
                                       "out of memory");
            m->src[t] = fline;
        }
    }
#undef SPH__TOK
#undef SPH__KEY
    return SPH_OK;
}

static inline uint32_t sph__mesh_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
           (uint32_t)p[3] << 24;
}
static inline float sph__mesh_lef(const unsigned char *p)
{
    uint32_t u = sph__mesh_le32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static inline int sph__mesh_stl_binary(const unsigned char *b, size_t len,
                                  sph_mesh *m, sph_mesh_error *e)
{
    uint32_t n, i;
    char why[300];
    if (len < 84) {
        snprintf(why, sizeof why, "truncated binary STL: %lu bytes, the header "
                 "and triangle count need 84", (unsigned long)len);
        return sph__mesh_err(e, SPH_ERR_PARSE, 0, (long)len, -1, why);
    }
    n = sph__mesh_le32(b + 80);
    if ((len - 84) / 50 != n || (len - 84) % 50 != 0) {
        snprintf(why, sizeof why, "binary STL: the header's count of %lu "
                 "triangles needs %.0f bytes, the file has %lu (truncated, or "
                 "text in a binary STL)", (unsigned long)n, 84.0 + 50.0 * n,
                 (unsigned long)len);
        return sph__mesh_err(e, SPH_ERR_PARSE, 0, 80, -1, why);
    }
    if (n == 0) return sph__mesh_err(e, SPH_ERR_PARSE, 0, 80, -1,
                                "binary STL with zero triangles");
    if (n > (uint32_t)(INT_MAX / 3))
        return sph__mesh_err(e, SPH_ERR_NOMEM, 0, 80, -1, "too many triangles");
    if (sph_mesh_reserve(m, (int)(3 * n), (int)n))
        return sph__mesh_err(e, SPH_ERR_NOMEM, 0, 80, -1, "out of memory");
    for (i = 0; i < n; i++) {
        const unsigned char *p = b + 84 + 50 * (size_t)i;
        int k, vi[3], t;
        for (k = 0; k < 12; k++) {
            float f = sph__mesh_lef(p + 4 * k);
            if (!isfinite(f)) {
                snprintf(why, sizeof why, "triangle %lu: %s %d is NaN or "
                         "infinite", (unsigned long)i + 1,
                         k < 3 ? "normal component" : "vertex coordinate",
                         k < 3 ? k + 1 : k - 2);
                return sph__mesh_err(e, SPH_ERR_NAN, 0,
                                (long)(84 + 50 * (size_t)i + 4 * (size_t)k), -1, why);
            }
        }
        for (k = 0; k < 3; k++)
            vi[k] = sph_mesh_add_node(m, sph__mesh_lef(p + 12 + 12 * k),
                                      sph__mesh_lef(p + 16 + 12 * k),
                                      sph__mesh_lef(p + 20 + 12 * k));
        t = sph_mesh_add_tri(m, vi[0], vi[2], vi[1], SPH_MESH_ADHERENCE, NULL,
                             SPH_MESH_REGION_WALL);
        m->src[t] = (long)(84 + 50 * (size_t)i);
    }
    return SPH_OK;
}

/* 1 if buf looks like a binary STL: its size matches the header count
 * (checked first, because binary headers may start with "solid"), or it
 * does not start with "solid". */
static inline int sph__mesh_stl_is_binary(const unsigned char *b, size_t len)
{
    size_t i = 0;
    if (len >= 84) {
        uint32_t n = sph__mesh_le32(b + 80);
        if ((len - 84) % 50 == 0 && (len - 84) / 50 == n) return 1;
    }
    while (i < len && (sph__mesh_isspace((char)b[i]) || b[i] == '\n')) i++;
    if (len - i >= 5 && !memcmp(b + i, "solid", 5)) return 0;
    if (len - i >= 5) {
        char s[6];
        int k;
        for (k = 0; k < 5; k++) s[k] = (char)b[i + k];
        s[5] = '\0';
        if (sph__mesh_streqi(s, "solid")) return 0;
    }
    return 1;
}

/* Parses an STL (ASCII or binary, detected) held in buf[len]. Every
 * triangle gets SPH_MESH_ADHERENCE, values 0 and region SPH_MESH_REGION_WALL
 * (retag with sph_mesh_assign); vertices are welded (d->weld_tol), then the
 * checks run (d->skip). src[t] is the line of the 'facet' keyword, or the
 * byte offset of the facet in a binary file. On failure m is freed. */
static inline int sph_mesh_read_stl_mem(const void *buf, size_t len,
                                        const char *name,
                                        const sph_mesh_read_desc *d,
                                        sph_mesh *m, sph_mesh_error *e)
{
    const unsigned char *b = (const unsigned char *)buf;
    int st, bin;
    sph_mesh_read_desc dd;
    sph__mesh_default_desc(d, &dd);
    sph__mesh_err_clear(e, name);
    sph_mesh_init(m);
    if (!buf && len) return sph__mesh_err(e, SPH_ERR_ARG, 0, -1, -1, "NULL buffer");
    bin = sph__mesh_stl_is_binary(b, len);
    st = bin ? sph__mesh_stl_binary(b, len, m, e)
             : sph__mesh_stl_ascii((const char *)b, len, m, e);
    if (st) goto fail;
    if (m->nt == 0) {
        st = sph__mesh_err(e, SPH_ERR_PARSE, 0, -1, -1, "STL without facets");
        goto fail;
    }
    st = sph_mesh_weld(m, dd.weld_tol);
    if (st) { sph__mesh_err(e, st, 0, -1, -1, "out of memory"); goto fail; }
    st = sph_mesh_check_ex(m, dd.skip, bin, e);
    if (st) goto fail;
    return SPH_OK;
fail:
    sph_mesh_free(m);
    return st;
}

static inline int sph_mesh_read_stl(const char *path, const sph_mesh_read_desc *d,
                                    sph_mesh *m, sph_mesh_error *e)
{
    char *b; size_t n; int st;
    sph_mesh_init(m);
    st = sph__mesh_slurp(path, &b, &n, e);
    if (st) return st;
    st = sph_mesh_read_stl_mem(b, n, path, d, m, e);
    free(b);
    return st;
}

static inline void sph__mesh_put_le32(unsigned char *p, uint32_t u)
{
    p[0] = (unsigned char)(u & 255); p[1] = (unsigned char)(u >> 8 & 255);
    p[2] = (unsigned char)(u >> 16 & 255); p[3] = (unsigned char)(u >> 24);
}
static inline void sph__mesh_put_lef(unsigned char *p, double d)
{
    float f = (float)d;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    sph__mesh_put_le32(p, u);
}

/* Writes m as STL (binary != 0: binary, float coordinates; else ASCII with
 * %.17g, exact). Vertex order and facet normals follow the STL convention
 * (outward), i.e. each triangle is written as (a, c, b). */
static inline int sph_mesh_write_stl_file(const sph_mesh *m, int binary, FILE *f)
{
    int t, k, order[3] = {0, 2, 1};
    if (binary) {
        unsigned char h[84], r[50];
        memset(h, 0, sizeof h);
        memcpy(h, "sphclot sph_mesh.h binary STL", 29);
        sph__mesh_put_le32(h + 80, (uint32_t)m->nt);
        fwrite(h, 1, 84, f);
        for (t = 0; t < m->nt; t++) {
            memset(r, 0, sizeof r);
            for (k = 0; k < 3; k++) sph__mesh_put_lef(r + 4 * k, -m->plane[t][k]);
            for (k = 0; k < 9; k++)
                sph__mesh_put_lef(r + 12 + 4 * k, m->x[m->tri[t][order[k / 3]]][k % 3]);
            fwrite(r, 1, 50, f);
        }
    } else {
        fprintf(f, "solid sphclot\n");
        for (t = 0; t < m->nt; t++) {
            fprintf(f, "  facet normal %.9e %.9e %.9e\n    outer loop\n",
                    -m->plane[t][0], -m->plane[t][1], -m->plane[t][2]);
            for (k = 0; k < 3; k++) {
                const double *p = m->x[m->tri[t][order[k]]];
                fprintf(f, "      vertex %.17g %.17g %.17g\n", p[0], p[1], p[2]);
            }
            fprintf(f, "    endloop\n  endfacet\n");
        }
        fprintf(f, "endsolid sphclot\n");
    }
    return ferror(f) ? SPH_ERR_IO : SPH_OK;
}

static inline int sph_mesh_write_stl(const char *path, const sph_mesh *m,
                                     int binary, sph_mesh_error *e)
{
    FILE *f;
    int st;
    sph__mesh_err_clear(e, path);
    f = fopen(path, binary ? "wb" : "w");
    if (!f) return sph__mesh_err(e, SPH_ERR_IO, 0, -1, -1, "cannot create file");
    st = sph_mesh_write_stl_file(m, binary, f);
    if (fclose(f) != 0) st = SPH_ERR_IO;
    return st ? sph__mesh_err(e, st, 0, -1, -1, "write failed") : SPH_OK;
}

/* ------------------------------------------------------------------ */
/* Builders                                                             */

/* Adds (a, b, c) oriented so that its right-hand normal has a positive
 * component along in[] (the inward direction at its centroid). */
static inline int sph__mesh_emit(sph_mesh *m, int a, int b, int c, const double in[3],
                            int cond, int region)
{
    double e1[3], e2[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        e1[k] = m->x[b][k] - m->x[a][k];
        e2[k] = m->x[c][k] - m->x[a][k];
    }
    sph__mesh_cross(e1, e2, n);
    if (sph__mesh_dot(n, in) < 0) { k = b; b = c; c = k; }
    return sph_mesh_add_tri(m, a, b, c, cond, NULL, region) < 0 ? SPH_ERR_NOMEM
                                                                : SPH_OK;
}

/* inward direction for a triangle of a pipe wall (towards the x axis) */
static inline int sph__mesh_emit_pipe(sph_mesh *m, int a, int b, int c, int cond,
                                 int region)
{
    double in[3];
    in[0] = 0.0;
    in[1] = -(m->x[a][1] + m->x[b][1] + m->x[c][1]);
    in[2] = -(m->x[a][2] + m->x[b][2] + m->x[c][2]);
    return sph__mesh_emit(m, a, b, c, in, cond, region);
}

/* A ring of n nodes at x, radius r, angles -pi + 2 pi j / n; first index
 * returned (consecutive). */
static inline int sph__mesh_ring(sph_mesh *m, double x, double r, int n)
{
    int j, first = m->nn;
    for (j = 0; j < n; j++) {
        double th = -SPH_MESH_PI + 2.0 * SPH_MESH_PI * j / n;
        if (sph_mesh_add_node(m, x, r * cos(th), r * sin(th)) < 0)
            return SPH_ERR_NOMEM;
    }
    return first;
}

/* Triangulates the band between rings A (na nodes from a0) and B (nb from
 * b0) that share their start angle, advancing whichever ring's next node
 * comes first in angle: na + nb triangles. */
static inline int sph__mesh_zip(sph_mesh *m, int a0, int na, int b0, int nb,
                           const double in[3], int cond, int region)
{
    int i = 0, j = 0, st = SPH_OK;
    while ((i < na || j < nb) && st == SPH_OK) {
        if (j == nb || (i < na && (long)(i + 1) * nb <= (long)(j + 1) * na)) {
            st = sph__mesh_emit(m, a0 + i, a0 + (i + 1) % na, b0 + j % nb, in, cond,
                           region);
            i++;
        } else {
            st = sph__mesh_emit(m, a0 + i % na, b0 + j, b0 + (j + 1) % nb, in, cond,
                           region);
            j++;
        }
    }
    return st;
}

/* Flat annulus (rin > 0) or disc (rin = 0) at x between radius rin (nin
 * nodes) and rout (nout nodes), concentric rings about h apart; the outer
 * (and inner) ring nodes coincide with sph__mesh_ring's, so welding joins them
 * to the pipe walls. inx = +1 or -1: the side of the fluid. */
static inline int sph__mesh_annulus(sph_mesh *m, double x, double rin, int nin,
                               double rout, int nout, double h, double inx,
                               int cond, int region)
{
    double in[3] = {0, 0, 0};
    int nr, k, prev, pn, st = SPH_OK;
    in[0] = inx;
    nr = (int)ceil((rout - rin) / h - 1e-9);
    if (nr < 1) nr = 1;
    if (rin > 0) {
        prev = sph__mesh_ring(m, x, rin, nin);
        pn = nin;
        k = 1;
    } else {
        /* centre fan to the first ring */
        int c = sph_mesh_add_node(m, x, 0, 0), n1, r1, j;
        if (c < 0) return SPH_ERR_NOMEM;
        n1 = nr == 1 ? nout : (int)ceil(nout * 1.0 / nr);
        if (n1 < 6) n1 = 6;
        if (nr == 1) n1 = nout;
        r1 = sph__mesh_ring(m, x, rout / nr, n1);
        if (r1 < 0) return SPH_ERR_NOMEM;
        for (j = 0; j < n1 && st == SPH_OK; j++)
            st = sph__mesh_emit(m, c, r1 + j, r1 + (j + 1) % n1, in, cond, region);
        prev = r1; pn = n1;
        k = 2;
        if (nr == 1) return st;
    }
    for (; k <= nr && st == SPH_OK; k++) {
        double r = rin + (rout - rin) * k / nr;
        int n = k == nr ? nout : (int)ceil(nin + (double)(nout - nin) * k / nr);
        int cur;
        if (rin <= 0) n = k == nr ? nout : (int)ceil(nout * (double)k / nr);
        if (n < 6) n = 6;
        cur = sph__mesh_ring(m, x, r, n);
        if (cur < 0) return SPH_ERR_NOMEM;
        st = sph__mesh_zip(m, prev, pn, cur, n, in, cond, region);
        prev = cur; pn = n;
    }
    return st;
}

/* Side wall of a pipe section x0..x1, radius r, nth nodes around, nx
 * segments along; structured quads, two triangles each. */
static inline int sph__mesh_pipe_side(sph_mesh *m, double x0, double x1, double r,
                                 int nth, int nx, int cond, int region)
{
    int i, j, base = m->nn, st = SPH_OK;
    for (i = 0; i <= nx; i++)
        if (sph__mesh_ring(m, x0 + (x1 - x0) * i / nx, r, nth) < 0) return SPH_ERR_NOMEM;
    for (i = 0; i < nx && st == SPH_OK; i++)
        for (j = 0; j < nth && st == SPH_OK; j++) {
            int a = base + i * nth + j, b = base + i * nth + (j + 1) % nth,
                c = a + nth, d = b + nth;
            st = sph__mesh_emit_pipe(m, a, b, d, cond, region);
            if (st == SPH_OK) st = sph__mesh_emit_pipe(m, a, d, c, cond, region);
        }
    return st;
}

static inline int sph__mesh_finish_build(sph_mesh *m, double size)
{
    int st = sph_mesh_weld(m, 1e-9 * size);
    if (st) return st;
    return sph_mesh_check(m, 0, NULL);
}

static inline int sph__mesh_nseg(double len, double h, int nmin)
{
    double n = ceil(len / h - 1e-9);
    if (n < nmin) n = nmin;
    if (n > 1e6) n = 1e6;
    return (int)n;
}

/* Box [lo, hi] [m], faces split into squares about h [m] on a side, two
 * triangles each. x = lo[0]: velocity inlet (region INLET); x = hi[0]:
 * pressure outlet (OUTLET); other faces adherence (WALL). m must be empty;
 * on failure it is freed. */
static inline int sph_mesh_build_box(const double lo[3], const double hi[3],
                                     double h, sph_mesh *m)
{
    int ax, side, n[3], k, st = SPH_OK;
    double size = 0;
    sph_mesh_init(m);
    for (k = 0; k < 3; k++) {
        if (!(hi[k] > lo[k]) || !(h > 0)) return SPH_ERR_ARG;
        n[k] = sph__mesh_nseg(hi[k] - lo[k], h, 1);
        size += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    }
    for (ax = 0; ax < 3 && st == SPH_OK; ax++)
        for (side = 0; side < 2 && st == SPH_OK; side++) {
            int u = (ax + 1) % 3, v = (ax + 2) % 3, i, j, base = m->nn;
            int cond = SPH_MESH_ADHERENCE, reg = SPH_MESH_REGION_WALL;
            double in[3] = {0, 0, 0}, p[3];
            in[ax] = side ? -1.0 : 1.0;
            if (ax == 0) {
                cond = side ? SPH_MESH_PRESSURE : SPH_MESH_INLET;
                reg = side ? SPH_MESH_REGION_OUTLET : SPH_MESH_REGION_INLET;
            }
            for (i = 0; i <= n[u]; i++)
                for (j = 0; j <= n[v]; j++) {
                    p[ax] = side ? hi[ax] : lo[ax];
                    p[u] = i == n[u] ? hi[u] : lo[u] + (hi[u] - lo[u]) * i / n[u];
                    p[v] = j == n[v] ? hi[v] : lo[v] + (hi[v] - lo[v]) * j / n[v];
                    if (sph_mesh_add_node(m, p[0], p[1], p[2]) < 0) st = SPH_ERR_NOMEM;
                }
            for (i = 0; i < n[u] && st == SPH_OK; i++)
                for (j = 0; j < n[v] && st == SPH_OK; j++) {
                    int a = base + i * (n[v] + 1) + j, b = a + n[v] + 1;
                    st = sph__mesh_emit(m, a, b, b + 1, in, cond, reg);
                    if (st == SPH_OK) st = sph__mesh_emit(m, a, b + 1, a + 1, in, cond, reg);
                }
        }
    if (st == SPH_OK) st = sph__mesh_finish_build(m, sqrt(size));
    if (st) sph_mesh_free(m);
    return st;
}

static inline int sph__mesh_nth(double r, double h)
{
    int n = (int)ceil(2.0 * SPH_MESH_PI * r / h - 1e-9);
    if (n < 12) n = 12;
    if (n % 2) n++;
    return n;
}

/* Sudden expansion (or contraction): a pipe along x of diameter d1 [m] for
 * 0 <= x <= l1, then d2 for l1 <= x <= l1 + l2, joined by the flat annular
 * step face at x = l1 (adherence, region STEP). l2 = 0 gives a straight
 * pipe. Inlet disc at x = 0 (velocity inlet, INLET), outlet disc at the
 * far end (pressure outlet, OUTLET), side walls adherence (WALL). Target
 * edge length h [m]; the circles are regular polygons with an even number
 * of sides >= 12 (nodes at angles -pi + 2 pi j / n from +y towards +z).
 * m must be empty; on failure it is freed. */
static inline int sph_mesh_build_expansion(double l1, double d1, double l2,
                                           double d2, double h, sph_mesh *m)
{
    double r1 = 0.5 * d1, r2 = 0.5 * d2;
    int n1, n2, st;
    sph_mesh_init(m);
    if (!(l1 > 0) || !(d1 > 0) || !(h > 0) || l2 < 0 ||
        (l2 > 0 && (!(d2 > 0) || d2 == d1)))
        return SPH_ERR_ARG;
    n1 = sph__mesh_nth(r1, h);
    st = sph__mesh_pipe_side(m, 0, l1, r1, n1, sph__mesh_nseg(l1, h, 1),
                        SPH_MESH_ADHERENCE, SPH_MESH_REGION_WALL);
    if (!st) st = sph__mesh_annulus(m, 0, 0, 0, r1, n1, h, 1.0, SPH_MESH_INLET,
                               SPH_MESH_REGION_INLET);
    if (l2 > 0) {
        n2 = sph__mesh_nth(r2, h);
        if (!st) st = sph__mesh_pipe_side(m, l1, l1 + l2, r2, n2, sph__mesh_nseg(l2, h, 1),
                                     SPH_MESH_ADHERENCE, SPH_MESH_REGION_WALL);
        if (!st) {
            if (r2 > r1)
                st = sph__mesh_annulus(m, l1, r1, n1, r2, n2, h, 1.0,
                                  SPH_MESH_ADHERENCE, SPH_MESH_REGION_STEP);
            else
                st = sph__mesh_annulus(m, l1, r2, n2, r1, n1, h, -1.0,
                                  SPH_MESH_ADHERENCE, SPH_MESH_REGION_STEP);
        }
        if (!st) st = sph__mesh_annulus(m, l1 + l2, 0, 0, r2, n2, h, -1.0,
                                   SPH_MESH_PRESSURE, SPH_MESH_REGION_OUTLET);
    } else if (!st)
        st = sph__mesh_annulus(m, l1, 0, 0, r1, n1, h, -1.0, SPH_MESH_PRESSURE,
                          SPH_MESH_REGION_OUTLET);
    if (!st) st = sph__mesh_finish_build(m, l1 + l2 + d1 + d2);
    if (st) sph_mesh_free(m);
    return st;
}

/* Straight circular pipe along x, 0 <= x <= l [m], diameter d [m], axis
 * y = z = 0; caps and tags as sph_mesh_build_expansion. */
static inline int sph_mesh_build_pipe(double l, double d, double h, sph_mesh *m)
{
    return sph_mesh_build_expansion(l, d, 0.0, 0.0, h, m);
}

/* Open tube: the side wall of sph_mesh_build_pipe alone (no caps), along x,
 * 0 <= x <= l [m], diameter d [m], axis y = z = 0, adherence, region WALL,
 * normals towards the axis; the same nodes and triangles as that pipe's
 * side for the same l, d, h [m]: a regular polygon of an even number >= 12
 * of sides about h long, nodes at angles -pi + 2 pi j / n (so
 * sph_mesh_build_pipe's closed mesh can be filled with sph_mesh_fill for
 * this tube's particles; a Cartesian lattice leaves gaps up to 3dx/2 next
 * to a curved wall, tests/test_isph_pipe.c fills rings instead). For a pipe
 * periodic in x over [0, l]: the ends are open edges, so the checks run
 * without SPH_MESH_CHECK_CLOSED (orientation is still checked), and the
 * escape check must be sph_mirror_escaped_open. m must be empty; on
 * failure it is freed. */
static inline int sph_mesh_build_tube(double l, double d, double h, sph_mesh *m)
{
    double r = 0.5 * d;
    int st;
    sph_mesh_init(m);
    if (!(l > 0) || !(d > 0) || !(h > 0)) return SPH_ERR_ARG;
    st = sph__mesh_pipe_side(m, 0, l, r, sph__mesh_nth(r, h), sph__mesh_nseg(l, h, 1),
                             SPH_MESH_ADHERENCE, SPH_MESH_REGION_WALL);
    if (!st) st = sph_mesh_weld(m, 1e-9 * (l + d));
    if (!st) st = sph_mesh_check(m, SPH_MESH_CHECK_CLOSED, NULL);
    if (st) sph_mesh_free(m);
    return st;
}

/* Particles of a tube along x, 0 <= x <= l [m], diameter d [m], axis
 * y = z = 0, conforming to its wall: layers at x = (i + 1/2) dx, in each
 * rings of radius r_k = d/2 - (k + 1/2) dx with round(2 pi r_k / dx)
 * particles (at least 1), every other ring rotated by half a step. Each
 * stands for about dx^3; the outer ring lies dx/2 from the wall as a
 * lattice's first layer does at a flat wall (a Cartesian lattice cut by a
 * cylinder leaves gaps up to 3dx/2 there). l is rounded to whole layers.
 * *x is malloc'd (n rows), the caller frees it. */
static inline int sph_mesh_fill_tube(double l, double d, double dx, int *n, double (**x)[3])
{
    int nl, nr, i, k, j, cnt = 0, pass;
    *n = 0; *x = NULL;
    if (!(l > 0) || !(d > 0) || !(dx > 0) || l / dx > 1e7 || d / dx > 1e5) return SPH_ERR_ARG;
    nl = (int)floor(l / dx + 0.5);
    nr = (int)floor(0.5 * d / dx + 0.5 + 1e-9); /* odd ny * dx rounded below ny */
    if (nl < 1 || nr < 1) return SPH_ERR_ARG;
    for (pass = 0; pass < 2; pass++) {
        cnt = 0;
        for (i = 0; i < nl; i++)
            for (k = 0; k < nr; k++) {
                double rk = fmax(0.5 * d - (k + 0.5) * dx, 0.0);
                int nk = (int)fmax(1.0, floor(2 * SPH_MESH_PI * rk / dx + 0.5));
                for (j = 0; j < nk; j++, cnt++) {
                    double th = 2 * SPH_MESH_PI * (j + 0.5 * (k % 2)) / nk;
                    if (!pass) continue;
                    (*x)[cnt][0] = (i + 0.5) * dx;
                    (*x)[cnt][1] = rk * cos(th);
                    (*x)[cnt][2] = rk * sin(th);
                }
            }
        if (!pass && !(*x = malloc((size_t)cnt * sizeof **x))) return SPH_ERR_NOMEM;
    }
    *n = cnt;
    return SPH_OK;
}

/* Sphere of radius r [m] about c [m]: the icosahedron, each face split into
 * k^2 triangles (k from the target edge h), projected onto the sphere.
 * Adherence, region WALL. m must be empty; on failure it is freed. */
static inline int sph_mesh_build_sphere(const double c[3], double r, double h,
                                        sph_mesh *m)
{
    static const int F[20][3] = {
        {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
        {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
        {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
        {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    double V[12][3], g = (1.0 + sqrt(5.0)) / 2.0;
    int f, i, j, k, q, st = SPH_OK;
    sph_mesh_init(m);
    if (!(r > 0) || !(h > 0)) return SPH_ERR_ARG;
    {
        const double P[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                 {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                 {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
        memcpy(V, P, sizeof V);
    }
    /* icosahedron edge = 1.0515 r */
    k = sph__mesh_nseg(1.0515 * r, h, 1);
    for (f = 0; f < 20 && st == SPH_OK; f++) {
        const double *A = V[F[f][0]], *B = V[F[f][1]], *C = V[F[f][2]];
        int base = m->nn;
        for (i = 0; i <= k; i++)
            for (j = 0; i + j <= k; j++) {
                double p[3], l;
                for (q = 0; q < 3; q++)
                    p[q] = A[q] + (B[q] - A[q]) * i / k + (C[q] - A[q]) * j / k;
                l = sqrt(sph__mesh_dot(p, p));
                if (sph_mesh_add_node(m, c[0] + r * p[0] / l, c[1] + r * p[1] / l,
                                      c[2] + r * p[2] / l) < 0)
                    st = SPH_ERR_NOMEM;
            }
#define SPH__IJ(i, j) (base + (i) * (k + 1) - (i) * ((i) - 1) / 2 + (j))
        for (i = 0; i < k && st == SPH_OK; i++)
            for (j = 0; i + j < k && st == SPH_OK; j++) {
                int t3[2][3], nt = 1, s;
                t3[0][0] = SPH__IJ(i, j); t3[0][1] = SPH__IJ(i + 1, j);
                t3[0][2] = SPH__IJ(i, j + 1);
                if (i + j + 1 < k) {
                    t3[1][0] = SPH__IJ(i + 1, j); t3[1][1] = SPH__IJ(i + 1, j + 1);
                    t3[1][2] = SPH__IJ(i, j + 1);
                    nt = 2;
                }
                for (s = 0; s < nt && st == SPH_OK; s++) {
                    double in[3];
                    for (q = 0; q < 3; q++)
                        in[q] = 3 * c[q] - m->x[t3[s][0]][q] - m->x[t3[s][1]][q] -
                                m->x[t3[s][2]][q];
                    st = sph__mesh_emit(m, t3[s][0], t3[s][1], t3[s][2], in,
                                   SPH_MESH_ADHERENCE, SPH_MESH_REGION_WALL);
                }
            }
#undef SPH__IJ
    }
    if (st == SPH_OK) st = sph__mesh_finish_build(m, 2 * r);
    if (st) sph_mesh_free(m);
    return st;
}

/* Aneurysm helpers. Sphere centre (xc, c, 0), radius rs; pipe radius rp.
 * Meridian psi of the sphere, polar angle phi from the +y pole:
 * P = C + rs (sin phi cos psi, cos phi, sin phi sin psi). The cylinder
 * y^2 + z^2 = rp^2 meets each meridian exactly once when the sphere's
 * bottom lies inside the pipe and its top outside (a convex quadratic in
 * u = cos phi, negative at u = -1 and positive at u = 1). */
typedef struct { double xc, c, rs, rp; } sph__mesh_sac;

static inline double sph__mesh_sac_phi(const sph__mesh_sac *s, double psi)
{
    double sp = sin(psi), cp = cos(psi);
    double a = s->rs * s->rs * cp * cp, b = 2 * s->c * s->rs,
           c0 = s->c * s->c + s->rs * s->rs * sp * sp - s->rp * s->rp;
    double disc = b * b - 4 * a * c0, u;
    if (disc < 0) disc = 0;
    u = -2 * c0 / (b + sqrt(disc)); /* the larger root, stable for a -> 0 */
    if (u > 1) u = 1;
    if (u < -1) u = -1;
    return acos(u);
}

static inline void sph__mesh_sac_point(const sph__mesh_sac *s, double phi, double psi,
                                  double p[3])
{
    p[0] = s->xc + s->rs * sin(phi) * cos(psi);
    p[1] = s->c + s->rs * cos(phi);
    p[2] = s->rs * sin(phi) * sin(psi);
}

/* angle in [0, 2 pi) of the rim point of meridian psi around the hole
 * centre (xc, s = 0) in the unrolled pipe wall (x, s = rp theta) */
static inline double sph__mesh_sac_beta(const sph__mesh_sac *s, double psi, double xs[2])
{
    double p[3], b;
    sph__mesh_sac_point(s, sph__mesh_sac_phi(s, psi), psi, p);
    xs[0] = p[0];
    xs[1] = s->rp * atan2(p[2], p[1]);
    b = atan2(xs[1], xs[0] - s->xc);
    if (b < 0) b += 2 * SPH_MESH_PI;
    return b;
}

/* Straight pipe (length l, diameter d [m], along x, axis y = z = 0) with a
 * spherical sac of diameter ds [m] centred at (l/2, c, 0): the union of the
 * two solids. The sac's surface outside the pipe (region SAC, adherence)
 * is meshed in polar rings from its pole down to the exact cylinder-sphere
 * intersection curve; the pipe wall outside the sphere (WALL) is a
 * structured grid with a rectangular patch cut around the hole, filled by
 * rings blended from the patch border to the same curve along rays from
 * the hole centre. Caps and tags as sph_mesh_build_pipe. Needs
 * c - ds/2 < d/2 < c + ds/2 (the sphere crosses the wall once per
 * meridian), c - ds/2 > -d/2, the sac clear of the caps, and the hole
 * covering less than about half the circumference; else SPH_ERR_ARG. */
static inline int sph_mesh_build_aneurysm(double l, double d, double ds,
                                          double c, double h, sph_mesh *m)
{
    sph__mesh_sac S;
    double ds_, dxg, ax = 0, as = 0, xs[2], psi_prev = -1;
    int nth, nx, i0, i1, j0, j1, jc, K, M, M2, k, i, j, st = SPH_OK;
    int *per = NULL, *rim = NULL, *ring = NULL, pole, base = 0;
    double *psi = NULL, *rimxs = NULL, phimax = 0;
    sph_mesh_init(m);
    S.xc = 0.5 * l; S.c = c; S.rs = 0.5 * ds; S.rp = 0.5 * d;
    if (!(l > 0) || !(d > 0) || !(ds > 0) || !(h > 0) ||
        !(c - S.rs < S.rp && S.rp < c + S.rs && c - S.rs > -S.rp) ||
        !(S.rs < 0.5 * l - 2 * h))
        return SPH_ERR_ARG;
    nth = sph__mesh_nth(S.rp, h);
    nx = sph__mesh_nseg(l, h, 4);
    ds_ = 2 * SPH_MESH_PI * S.rp / nth;
    dxg = l / nx;
    for (k = 0; k < 720; k++) {
        sph__mesh_sac_beta(&S, 2 * SPH_MESH_PI * k / 720, xs);
        if (fabs(xs[0] - S.xc) > ax) ax = fabs(xs[0] - S.xc);
        if (fabs(xs[1]) > as) as = fabs(xs[1]);
    }
    jc = nth / 2;
    i0 = (int)floor((S.xc - ax) / dxg) - 1;
    i1 = (int)ceil((S.xc + ax) / dxg) + 1;
    j0 = jc - (int)ceil(as / ds_) - 1;
    j1 = jc + (int)ceil(as / ds_) + 1;
    if (i0 < 1 || i1 > nx - 1 || j0 < 1 || j1 > nth - 1 || as > 0.5 * SPH_MESH_PI * S.rp)
        return SPH_ERR_ARG;
    K = 2 * (i1 - i0) + 2 * (j1 - j0);
    per = (int *)malloc((size_t)K * sizeof *per);
    rim = (int *)malloc((size_t)K * sizeof *rim);
    ring = (int *)malloc((size_t)K * sizeof *ring);
    psi = (double *)malloc((size_t)K * sizeof *psi);
    rimxs = (double *)malloc((size_t)K * 2 * sizeof *rimxs);
    if (!per || !rim || !ring || !psi || !rimxs) { st = SPH_ERR_NOMEM; goto done; }
    /* pipe wall grid nodes: (i, j) -> i * nth + j */
    for (i = 0; i <= nx && st == SPH_OK; i++)
        if (sph__mesh_ring(m, l * i / nx, S.rp, nth) < 0) st = SPH_ERR_NOMEM;
    for (i = 0; i < nx && st == SPH_OK; i++)
        for (j = 0; j < nth && st == SPH_OK; j++) {
            int a = i * nth + j, b = i * nth + (j + 1) % nth;
            if (i >= i0 && i < i1 && j >= j0 && j < j1) continue;
            st = sph__mesh_emit_pipe(m, a, b, b + nth, SPH_MESH_ADHERENCE,
                                SPH_MESH_REGION_WALL);
            if (!st) st = sph__mesh_emit_pipe(m, a, b + nth, a + nth,
                                         SPH_MESH_ADHERENCE, SPH_MESH_REGION_WALL);
        }
    if (st) goto done;
    /* patch border, counter-clockwise in (x, s) from (i1, jc) */
    k = 0;
    for (j = jc; j < j1; j++) per[k++] = i1 * nth + j;
    for (i = i1; i > i0; i--) per[k++] = i * nth + j1;
    for (j = j1; j > j0; j--) per[k++] = i0 * nth + j;
    for (i = i0; i < i1; i++) per[k++] = i * nth + j0;
    for (j = j0; j < jc; j++) per[k++] = i1 * nth + j;
    /* meridian of each border node: the rim point on the same ray from the
     * hole centre (bisection; the rim angle grows with psi) */
    for (k = 0; k < K; k++) {
        const double *p = m->x[per[k]];
        double sk = S.rp * atan2(p[2], p[1]);
        double alpha = atan2(sk, p[0] - S.xc), lo, hi;
        int it;
        if (alpha < 0) alpha += 2 * SPH_MESH_PI;
        if (k == 0) alpha = 0;
        lo = 0; hi = 2 * SPH_MESH_PI;
        for (it = 0; it < 100 && k > 0; it++) {
            double mid = 0.5 * (lo + hi);
            if (sph__mesh_sac_beta(&S, mid, xs) < alpha) lo = mid; else hi = mid;
        }
        psi[k] = k == 0 ? 0 : 0.5 * (lo + hi);
        if (!(psi[k] > psi_prev)) { st = SPH_ERR_ARG; goto done; }
        psi_prev = psi[k];
        {
            double phi = sph__mesh_sac_phi(&S, psi[k]), q[3];
            if (phi > phimax) phimax = phi;
            sph__mesh_sac_point(&S, phi, psi[k], q);
            /* on the cylinder exactly: project radially (round-off only) */
            {
                double rr = sqrt(q[1] * q[1] + q[2] * q[2]);
                q[1] *= S.rp / rr; q[2] *= S.rp / rr;
            }
            rim[k] = sph_mesh_add_node(m, q[0], q[1], q[2]);
            if (rim[k] < 0) { st = SPH_ERR_NOMEM; goto done; }
            rimxs[2 * k] = q[0];
            rimxs[2 * k + 1] = S.rp * atan2(q[2], q[1]);
        }
    }
    /* blend rings from the rim (l = 0) to the border (l = M2) */
    {
        double gap = 0;
        for (k = 0; k < K; k++) {
            const double *p = m->x[per[k]];
            double dxx = p[0] - rimxs[2 * k],
                   dss = S.rp * atan2(p[2], p[1]) - rimxs[2 * k + 1];
            double g = sqrt(dxx * dxx + dss * dss);
            if (g > gap) gap = g;
        }
        M2 = sph__mesh_nseg(gap, h, 1);
    }
    memcpy(ring, rim, (size_t)K * sizeof *ring);
    for (i = 1; i <= M2 && st == SPH_OK; i++) {
        int *nxt = per;
        if (i < M2) {
            base = m->nn;
            for (k = 0; k < K; k++) {
                const double *p = m->x[per[k]];
                double t = (double)i / M2, sb = S.rp * atan2(p[2], p[1]);
                double xx = rimxs[2 * k] + t * (p[0] - rimxs[2 * k]);
                double ss = rimxs[2 * k + 1] + t * (sb - rimxs[2 * k + 1]);
                if (sph_mesh_add_node(m, xx, S.rp * cos(ss / S.rp),
                                      S.rp * sin(ss / S.rp)) < 0) {
                    st = SPH_ERR_NOMEM; goto done;
                }
            }
        }
        for (k = 0; k < K && st == SPH_OK; k++) {
            int k2 = (k + 1) % K;
            int a = ring[k], b = ring[k2];
            int cc = i < M2 ? base + k : nxt[k], dd = i < M2 ? base + k2 : nxt[k2];
            st = sph__mesh_emit_pipe(m, a, b, dd, SPH_MESH_ADHERENCE, SPH_MESH_REGION_WALL);
            if (!st) st = sph__mesh_emit_pipe(m, a, dd, cc, SPH_MESH_ADHERENCE,
                                         SPH_MESH_REGION_WALL);
        }
        for (k = 0; k < K; k++) ring[k] = i < M2 ? base + k : per[k];
    }
    if (st) goto done;
    /* the sac: rings phi = phi*(psi) q / M from the pole, ring M = rim.
     * Inner ring q carries about 2 pi rs sin(phimax q / M) / h nodes at
     * uniform psi (so the pole is not crowded), and neighbouring rings are
     * zipped by psi: advance whichever ring's next node comes first. */
    M = sph__mesh_nseg(S.rs * phimax, h, 2);
    pole = sph_mesh_add_node(m, S.xc, S.c + S.rs, 0);
    if (pole < 0) { st = SPH_ERR_NOMEM; goto done; }
    {
        int q, pn = 1, *pidx = NULL, *cidx = NULL;
        double *pang = NULL, *cang = NULL, Cs[3];
        Cs[0] = S.xc; Cs[1] = S.c; Cs[2] = 0;
        pidx = (int *)malloc((size_t)K * sizeof *pidx);
        cidx = (int *)malloc((size_t)K * sizeof *cidx);
        pang = (double *)malloc((size_t)K * sizeof *pang);
        cang = (double *)malloc((size_t)K * sizeof *cang);
        if (!pidx || !cidx || !pang || !cang) st = SPH_ERR_NOMEM;
        if (!st) { pidx[0] = pole; pang[0] = 0; }
        for (q = 1; q <= M && st == SPH_OK; q++) {
            int cn, ii = 0, jj = 0, *ti;
            double *ta;
            if (q < M) {
                cn = (int)ceil(2 * SPH_MESH_PI * S.rs * sin(phimax * q / M) / h);
                if (cn < 8) cn = 8;
                if (cn > K) cn = K;
                for (k = 0; k < cn && st == SPH_OK; k++) {
                    double p[3], ps = 2 * SPH_MESH_PI * k / cn;
                    sph__mesh_sac_point(&S, sph__mesh_sac_phi(&S, ps) * q / M, ps, p);
                    cidx[k] = sph_mesh_add_node(m, p[0], p[1], p[2]);
                    cang[k] = ps;
                    if (cidx[k] < 0) st = SPH_ERR_NOMEM;
                }
            } else {
                cn = K;
                for (k = 0; k < K; k++) { cidx[k] = rim[k]; cang[k] = psi[k]; }
            }
            while ((ii < pn || jj < cn) && st == SPH_OK) {
                int t3[3], w;
                double in[3], na, nb2;
                na = ii + 1 < pn ? pang[ii + 1] : 2 * SPH_MESH_PI;
                nb2 = jj + 1 < cn ? cang[jj + 1] : 2 * SPH_MESH_PI;
                if (pn > 1 && (jj == cn || (ii < pn && na <= nb2))) {
                    t3[0] = pidx[ii]; t3[1] = pidx[(ii + 1) % pn]; t3[2] = cidx[jj % cn];
                    ii++;
                } else {
                    t3[0] = pidx[ii % pn]; t3[1] = cidx[jj]; t3[2] = cidx[(jj + 1) % cn];
                    jj++;
                    if (pn == 1 && jj == cn) ii = pn;
                }
                for (w = 0; w < 3; w++)
                    in[w] = 3 * Cs[w] - m->x[t3[0]][w] - m->x[t3[1]][w] - m->x[t3[2]][w];
                st = sph__mesh_emit(m, t3[0], t3[1], t3[2], in, SPH_MESH_ADHERENCE,
                               SPH_MESH_REGION_SAC);
            }
            ti = pidx; pidx = cidx; cidx = ti;
            ta = pang; pang = cang; cang = ta;
            pn = cn;
        }
        free(pidx); free(cidx); free(pang); free(cang);
    }
    if (st) goto done;
    /* caps on the grid's end rings (nodes 0..nth-1 and nx*nth..) */
    st = sph__mesh_annulus(m, 0, 0, 0, S.rp, nth, h, 1.0, SPH_MESH_INLET,
                      SPH_MESH_REGION_INLET);
    if (!st) st = sph__mesh_annulus(m, l, 0, 0, S.rp, nth, h, -1.0, SPH_MESH_PRESSURE,
                               SPH_MESH_REGION_OUTLET);
    if (!st) st = sph__mesh_finish_build(m, l + d + ds);
done:
    free(per); free(rim); free(ring); free(psi); free(rimxs);
    if (st) sph_mesh_free(m);
    return st;
}

/* ------------------------------------------------------------------ */
/* Fill                                                                 */

typedef struct { double x; int s; } sph__mesh_cross_t;

static inline int sph__mesh_cmp_cross(const void *pa, const void *pb)
{
    const sph__mesh_cross_t *a = (const sph__mesh_cross_t *)pa, *b = (const sph__mesh_cross_t *)pb;
    if (a->x < b->x) return -1;
    if (a->x > b->x) return 1;
    return (a->s > b->s) - (a->s < b->s);
}

/* Orientation of p against edge u -> v in the (y, z) plane, evaluated
 * canonically (lower node index first) so the two triangles sharing the
 * edge get exactly opposite values; exact zeros are broken by perturbing p
 * to p + (eps, eps^2), the same for every edge, so a ray through an edge
 * or a vertex is counted in exactly one triangle of a closed mesh. */
static inline double sph__mesh_orient_yz(const double (*x)[3], int u, int v,
                                    double py, double pz)
{
    int flip = 0;
    double o;
    const double *a, *b;
    if (u > v) { int s = u; u = v; v = s; flip = 1; }
    a = x[u]; b = x[v];
    o = (b[1] - a[1]) * (pz - a[2]) - (b[2] - a[2]) * (py - a[1]);
    if (o == 0.0) {
        o = -(b[2] - a[2]);
        if (o == 0.0) o = b[1] - a[1];
        o = o > 0 ? 1e-300 : o < 0 ? -1e-300 : 0.0;
    }
    return flip ? -o : o;
}

typedef struct {
    const sph_mesh *m;
    double dx, off[3], r2;
    long ilo[3], n[3];
    /* yz bins of triangles (CSR) */
    double blo[2], bs;
    int nb[2], *bstart, *btri;
    /* 3D cells of triangles within r (CSR) */
    double clo[3], cs;
    int nc[3], *cstart, *ctri;
} sph__mesh_fill;

static inline long sph__mesh_fill_row(const sph__mesh_fill *F, long row, sph__mesh_cross_t *cr,
                                 double (*out)[3])
{
    const sph_mesh *m = F->m;
    long jj = row % F->n[1], kk = row / F->n[1], cnt = 0, i;
    double y = F->off[1] + (F->ilo[1] + jj + 0.5) * F->dx;
    double z = F->off[2] + (F->ilo[2] + kk + 0.5) * F->dx;
    int by = (int)floor((y - F->blo[0]) / F->bs), bz = (int)floor((z - F->blo[1]) / F->bs);
    int nc = 0, q, w = 0, b;
    if (by < 0 || bz < 0 || by >= F->nb[0] || bz >= F->nb[1]) return 0;
    b = bz * F->nb[0] + by;
    for (q = F->bstart[b]; q < F->bstart[b + 1]; q++) {
        int t = F->btri[q];
        const int *v = m->tri[t];
        double o0 = sph__mesh_orient_yz((const double (*)[3])m->x, v[1], v[2], y, z);
        double o1 = sph__mesh_orient_yz((const double (*)[3])m->x, v[2], v[0], y, z);
        double o2 = sph__mesh_orient_yz((const double (*)[3])m->x, v[0], v[1], y, z);
        double sum;
        if (!((o0 > 0 && o1 > 0 && o2 > 0) || (o0 < 0 && o1 < 0 && o2 < 0)))
            continue;
        sum = o0 + o1 + o2;
        /* x of the hit: barycentric weights; the sign of the yz area is the
         * sign of the inward normal's x: +1 = entering the fluid along +x */
        cr[nc].x = (o0 * m->x[v[0]][0] + o1 * m->x[v[1]][0] + o2 * m->x[v[2]][0]) / sum;
        cr[nc].s = o0 > 0 ? 1 : -1;
        nc++;
    }
    if (nc == 0) return 0;
    if (nc > 1) qsort(cr, (size_t)nc, sizeof *cr, sph__mesh_cmp_cross);
    q = 0;
    for (i = 0; i < F->n[0]; i++) {
        double x = F->off[0] + (F->ilo[0] + i + 0.5) * F->dx, p[3];
        int cx, cy, cz, ok = 1, c, e;
        while (q < nc && cr[q].x < x) w += cr[q++].s;
        if (q == nc && w <= 0) break;
        if (w <= 0) continue;
        p[0] = x; p[1] = y; p[2] = z;
        cx = (int)floor((x - F->clo[0]) / F->cs);
        cy = (int)floor((y - F->clo[1]) / F->cs);
        cz = (int)floor((z - F->clo[2]) / F->cs);
        if (cx >= 0 && cy >= 0 && cz >= 0 && cx < F->nc[0] && cy < F->nc[1] &&
            cz < F->nc[2]) {
            c = (cz * F->nc[1] + cy) * F->nc[0] + cx;
            for (e = F->cstart[c]; e < F->cstart[c + 1] && ok; e++) {
                int t = F->ctri[e];
                if (sph__mesh_pt_tri_d2(p, m->x[m->tri[t][0]], m->x[m->tri[t][1]],
                                   m->x[m->tri[t][2]], NULL) < F->r2)
                    ok = 0;
            }
        }
        if (!ok) continue;
        if (out) { out[cnt][0] = x; out[cnt][1] = y; out[cnt][2] = z; }
        cnt++;
    }
    return cnt;
}

/* CSR of items over cells: count[c] then start; lists each item's cells
 * through the callback-free box ranges in lo/hi (inclusive cell indices). */
static inline int sph__mesh_csr(int ncell, int nitem, const int (*box)[6], int dim,
                           const int *ncells, int **start, int **items)
{
    int *s = (int *)calloc((size_t)ncell + 1, sizeof *s), *it;
    long tot = 0;
    int t, a, b, c;
    if (!s) return SPH_ERR_NOMEM;
    for (t = 0; t < nitem; t++) {
        long n = 1;
        for (a = 0; a < dim; a++) n *= box[t][2 * a + 1] - box[t][2 * a] + 1;
        tot += n;
        if (tot > INT_MAX) { free(s); return SPH_ERR_NOMEM; }
    }
    it = (int *)malloc((size_t)(tot ? tot : 1) * sizeof *it);
    if (!it) { free(s); return SPH_ERR_NOMEM; }
    for (t = 0; t < nitem; t++)
        for (c = dim > 2 ? box[t][4] : 0; c <= (dim > 2 ? box[t][5] : 0); c++)
            for (b = box[t][2]; b <= box[t][3]; b++)
                for (a = box[t][0]; a <= box[t][1]; a++)
                    s[(c * ncells[1] + b) * ncells[0] + a + 1]++;
    for (a = 0; a < ncell; a++) s[a + 1] += s[a];
    {
        int *fill = (int *)malloc((size_t)ncell * sizeof *fill);
        if (!fill) { free(s); free(it); return SPH_ERR_NOMEM; }
        memcpy(fill, s, (size_t)ncell * sizeof *fill);
        for (t = 0; t < nitem; t++)
            for (c = dim > 2 ? box[t][4] : 0; c <= (dim > 2 ? box[t][5] : 0); c++)
                for (b = box[t][2]; b <= box[t][3]; b++)
                    for (a = box[t][0]; a <= box[t][1]; a++)
                        it[fill[(c * ncells[1] + b) * ncells[0] + a]++] = t;
        free(fill);
    }
    *start = s; *items = it;
    return SPH_OK;
}

static inline int sph__mesh_clampi(double v, int n)
{
    if (v < 0) return 0;
    if (v > n - 1) return n - 1;
    return (int)v;
}

/* Lattice particles inside the closed mesh m (geometry current, checks
 * passed: an open mesh gives no defined inside): points offset + (i + 1/2)
 * dx, kept when the winding number is > 0 and the distance to every
 * triangle is >= min_dist (default dx/2, less a relative 1e-9 so that points
 * exactly dx/2 from a lattice-aligned wall stay). On success *x is a
 * malloc'd array of *n points [m] in row order (x fastest, then y, z),
 * independent of the thread count; the caller frees it. */
static inline int sph_mesh_fill(const sph_mesh *m, const sph_mesh_fill_desc *d,
                                int *n, double (**x)[3])
{
    sph__mesh_fill F;
    double lo[3], hi[3], r, ext = 0;
    int k, t, st = SPH_OK, maxbin = 0, nthr = 1;
    int (*box)[6] = NULL;
    long rows, row, *cnt = NULL, tot = 0;
    sph__mesh_cross_t *cr = NULL;
    double (*out)[3] = NULL;
    *n = 0; *x = NULL;
    if (!d || !(d->dx > 0) || m->nt == 0 || m->nn == 0) return SPH_ERR_ARG;
    memset(&F, 0, sizeof F);
    F.m = m; F.dx = d->dx;
    for (k = 0; k < 3; k++) F.off[k] = d->offset[k];
    r = d->min_dist > 0 ? d->min_dist : 0.5 * d->dx;
    r *= 1.0 - 1e-9; /* keep points exactly dx/2 from lattice-aligned walls */
    F.r2 = r > 0 ? r * r : 0;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = m->x[0][k];
    for (t = 1; t < m->nn; t++)
        for (k = 0; k < 3; k++) {
            if (m->x[t][k] < lo[k]) lo[k] = m->x[t][k];
            if (m->x[t][k] > hi[k]) hi[k] = m->x[t][k];
        }
    for (k = 0; k < 3; k++) {
        double a = ceil((lo[k] - F.off[k]) / F.dx - 0.5),
               b = floor((hi[k] - F.off[k]) / F.dx - 0.5);
        if (b < a) return SPH_OK;
        if (b - a + 1 > 1e7) return SPH_ERR_CAPACITY;
        F.ilo[k] = (long)a; F.n[k] = (long)(b - a + 1);
    }
    if ((double)F.n[1] * F.n[2] > 1e9) return SPH_ERR_CAPACITY;
    rows = F.n[1] * F.n[2];
    box = (int (*)[6])malloc((size_t)m->nt * sizeof *box);
    if (!box) return SPH_ERR_NOMEM;
    /* yz bins: about one triangle row per bin; at least dx wide */
    {
        double ey = hi[1] - lo[1], ez = hi[2] - lo[2];
        F.bs = (ey > ez ? ey : ez) / (sqrt((double)m->nt) + 1.0);
        if (F.bs < F.dx) F.bs = F.dx;
        F.blo[0] = lo[1]; F.blo[1] = lo[2];
        F.nb[0] = (int)(ey / F.bs) + 1; F.nb[1] = (int)(ez / F.bs) + 1;
    }
    for (t = 0; t < m->nt; t++) {
        double a[3], b[3];
        int v;
        for (k = 0; k < 3; k++) a[k] = b[k] = m->x[m->tri[t][0]][k];
        for (v = 1; v < 3; v++)
            for (k = 0; k < 3; k++) {
                double c = m->x[m->tri[t][v]][k];
                if (c < a[k]) a[k] = c;
                if (c > b[k]) b[k] = c;
            }
        box[t][0] = sph__mesh_clampi(floor((a[1] - F.blo[0]) / F.bs), F.nb[0]);
        box[t][1] = sph__mesh_clampi(floor((b[1] - F.blo[0]) / F.bs), F.nb[0]);
        box[t][2] = sph__mesh_clampi(floor((a[2] - F.blo[1]) / F.bs), F.nb[1]);
        box[t][3] = sph__mesh_clampi(floor((b[2] - F.blo[1]) / F.bs), F.nb[1]);
        box[t][4] = box[t][5] = 0;
        for (k = 0; k < 3; k++) ext += b[k] - a[k];
    }
    /* CSR layout: a = y bin (box[0..1]), b = z bin (box[2..3]) */
    st = sph__mesh_csr(F.nb[0] * F.nb[1], m->nt, (const int (*)[6])box, 2, F.nb,
                  &F.bstart, &F.btri);
    if (st) goto done;
    for (k = 0; k < F.nb[0] * F.nb[1]; k++)
        if (F.bstart[k + 1] - F.bstart[k] > maxbin) maxbin = F.bstart[k + 1] - F.bstart[k];
    /* 3D cells for the distance test: at least 2r, about a triangle's size */
    F.cs = ext / (3.0 * m->nt);
    if (F.cs < 2 * r) F.cs = 2 * r;
    if (F.cs <= 0) F.cs = F.dx;
    for (;;) {
        double ncell = 1;
        for (k = 0; k < 3; k++) {
            F.clo[k] = lo[k] - r;
            F.nc[k] = (int)((hi[k] - lo[k] + 2 * r) / F.cs) + 1;
            ncell *= F.nc[k];
        }
        if (ncell <= 4e6) break;
        F.cs *= 1.5;
    }
    for (t = 0; t < m->nt; t++) {
        double a[3], b[3];
        int v;
        for (k = 0; k < 3; k++) a[k] = b[k] = m->x[m->tri[t][0]][k];
        for (v = 1; v < 3; v++)
            for (k = 0; k < 3; k++) {
                double c = m->x[m->tri[t][v]][k];
                if (c < a[k]) a[k] = c;
                if (c > b[k]) b[k] = c;
            }
        for (k = 0; k < 3; k++) {
            box[t][2 * k] = sph__mesh_clampi(floor((a[k] - r - F.clo[k]) / F.cs), F.nc[k]);
            box[t][2 * k + 1] = sph__mesh_clampi(floor((b[k] + r - F.clo[k]) / F.cs), F.nc[k]);
        }
    }
    st = sph__mesh_csr(F.nc[0] * F.nc[1] * F.nc[2], m->nt, (const int (*)[6])box, 3,
                  F.nc, &F.cstart, &F.ctri);
    if (st) goto done;
#ifdef _OPENMP
    nthr = omp_get_max_threads();
#endif
    cnt = (long *)malloc((size_t)(rows + 1) * sizeof *cnt);
    cr = (sph__mesh_cross_t *)malloc((size_t)nthr * (size_t)(maxbin + 1) * sizeof *cr);
    if (!cnt || !cr) { st = SPH_ERR_NOMEM; goto done; }
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 16)
#endif
    for (row = 0; row < rows; row++) {
        int me = 0;
#ifdef _OPENMP
        me = omp_get_thread_num();
#endif
        cnt[row] = sph__mesh_fill_row(&F, row, cr + (size_t)me * (maxbin + 1), NULL);
    }
    for (row = 0; row < rows; row++) { long c = cnt[row]; cnt[row] = tot; tot += c; }
    cnt[rows] = tot;
    if (tot > INT_MAX) { st = SPH_ERR_CAPACITY; goto done; }
    out = (double (*)[3])malloc((size_t)(tot ? tot : 1) * sizeof *out);
    if (!out) { st = SPH_ERR_NOMEM; goto done; }
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 16)
#endif
    for (row = 0; row < rows; row++) {
        int me = 0;
#ifdef _OPENMP
        me = omp_get_thread_num();
#endif
        if (cnt[row + 1] > cnt[row])
            sph__mesh_fill_row(&F, row, cr + (size_t)me * (maxbin + 1), out + cnt[row]);
    }
    *n = (int)tot; *x = out; out = NULL;
done:
    free(box); free(cnt); free(cr); free(out);
    free(F.bstart); free(F.btri); free(F.cstart); free(F.ctri);
    return st;
}

/* Distance [m] from p to the nearest triangle, brute force O(nt). */
static inline double sph_mesh_dist(const sph_mesh *m, const double p[3])
{
    double best = HUGE_VAL;
    int t;
    for (t = 0; t < m->nt; t++) {
        double d2 = sph__mesh_pt_tri_d2(p, m->x[m->tri[t][0]], m->x[m->tri[t][1]],
                                   m->x[m->tri[t][2]], NULL);
        if (d2 < best) best = d2;
    }
    return sqrt(best);
}

/* ================================================================== */
/* 2D: line-segment walls                                               */

typedef struct sph_mesh2d {
    int nn, ns;           /* nodes, segments */
    double (*x)[3];       /* [nn] node positions [m], z = 0 */
    int (*seg)[2];        /* [ns] 0-based nodes a -> b; fluid on the left */
    int *cond;            /* [ns] enum sph_mesh_cond */
    double (*val)[3];     /* [ns] the condition's values */
    int *region;          /* [ns] region tag */
    long *src;            /* [ns] source line, -1 if built */
    double (*line)[3];    /* [ns] n[0..1] unit inward normal, c: signed
                             distance n.p + c [m] (> 0 in the fluid) */
    double (*vel)[3];     /* [ns] segment velocity [m/s] (z = 0) */
    double *len;          /* [ns] [m] */
    int cap_n, cap_s;
} sph_mesh2d;

static inline void sph_mesh2d_init(sph_mesh2d *m) { memset(m, 0, sizeof *m); }

static inline void sph_mesh2d_free(sph_mesh2d *m)
{
    free(m->x); free(m->seg); free(m->cond); free(m->val); free(m->region);
    free(m->src); free(m->line); free(m->vel); free(m->len);
    sph_mesh2d_init(m);
}

static inline int sph_mesh2d_add_node(sph_mesh2d *m, double x, double y)
{
    if (m->nn == INT_MAX) return SPH_ERR_NOMEM;
    if (m->nn >= m->cap_n) {
        int c = sph__mesh_grow_cap(m->cap_n, m->nn + 1);
        if (sph__mesh_realloc((void **)&m->x, (size_t)c, sizeof *m->x)) return SPH_ERR_NOMEM;
        m->cap_n = c;
    }
    m->x[m->nn][0] = x; m->x[m->nn][1] = y; m->x[m->nn][2] = 0.0;
    return m->nn++;
}

/* Appends segment a -> b (fluid on its left); geometry after
 * sph_mesh2d_update(). Returns its index or a negative status. */
static inline int sph_mesh2d_add_seg(sph_mesh2d *m, int a, int b, int cond,
                                     const double val[3], int region)
{
    int s = m->ns;
    if (s == INT_MAX) return SPH_ERR_NOMEM;
    if (s >= m->cap_s) {
        int c = sph__mesh_grow_cap(m->cap_s, s + 1);
        size_t n = (size_t)c;
        if (sph__mesh_realloc((void **)&m->seg, n, sizeof *m->seg) ||
            sph__mesh_realloc((void **)&m->cond, n, sizeof *m->cond) ||
            sph__mesh_realloc((void **)&m->val, n, sizeof *m->val) ||
            sph__mesh_realloc((void **)&m->region, n, sizeof *m->region) ||
            sph__mesh_realloc((void **)&m->src, n, sizeof *m->src) ||
            sph__mesh_realloc((void **)&m->line, n, sizeof *m->line) ||
            sph__mesh_realloc((void **)&m->vel, n, sizeof *m->vel) ||
            sph__mesh_realloc((void **)&m->len, n, sizeof *m->len))
            return SPH_ERR_NOMEM;
        m->cap_s = c;
    }
    m->seg[s][0] = a; m->seg[s][1] = b;
    m->cond[s] = cond;
    m->val[s][0] = val ? val[0] : 0; m->val[s][1] = val ? val[1] : 0;
    m->val[s][2] = val ? val[2] : 0;
    m->region[s] = region;
    m->src[s] = -1;
    memset(m->line[s], 0, sizeof m->line[s]);
    memset(m->vel[s], 0, sizeof m->vel[s]);
    m->len[s] = 0;
    m->ns++;
    return s;
}

/* Line coefficients, unit inward (left) normals and lengths. */
static inline void sph_mesh2d_update(sph_mesh2d *m)
{
    int s;
    for (s = 0; s < m->ns; s++) {
        int a = m->seg[s][0], b = m->seg[s][1];
        double ex, ey, l;
        memset(m->line[s], 0, sizeof m->line[s]);
        m->len[s] = 0;
        if (a < 0 || b < 0 || a >= m->nn || b >= m->nn) continue;
        ex = m->x[b][0] - m->x[a][0]; ey = m->x[b][1] - m->x[a][1];
        l = sqrt(ex * ex + ey * ey);
        m->len[s] = l;
        if (!(l > 0)) continue;
        m->line[s][0] = -ey / l; m->line[s][1] = ex / l;
        m->line[s][2] = -(m->line[s][0] * m->x[a][0] + m->line[s][1] * m->x[a][1]);
    }
}

/* Moving walls, as sph_mesh_move: segment velocity = mean of its two
 * nodes' (xnew - x)/dt. */
static inline int sph_mesh2d_move(sph_mesh2d *m, const double (*xnew)[3], double dt)
{
    int s, i, k;
    if (!(dt > 0.0) || !xnew) return SPH_ERR_ARG;
    for (i = 0; i < m->nn; i++)
        for (k = 0; k < 2; k++)
            if (!isfinite(xnew[i][k])) return SPH_ERR_NAN;
    for (s = 0; s < m->ns; s++) {
        for (k = 0; k < 3; k++) m->vel[s][k] = 0;
        for (i = 0; i < 2; i++) {
            int v = m->seg[s][i];
            if (v < 0 || v >= m->nn) continue;
            for (k = 0; k < 2; k++)
                m->vel[s][k] += (xnew[v][k] - m->x[v][k]) / (2.0 * dt);
        }
    }
    for (i = 0; i < m->nn; i++) {
        m->x[i][0] = xnew[i][0]; m->x[i][1] = xnew[i][1]; m->x[i][2] = 0;
    }
    sph_mesh2d_update(m);
    return SPH_OK;
}

/* Enclosed area [m^2], positive for inward normals (counter-clockwise). */
static inline double sph_mesh2d_area(const sph_mesh2d *m)
{
    double a = 0;
    int s;
    for (s = 0; s < m->ns; s++) {
        const double *p = m->x[m->seg[s][0]], *q = m->x[m->seg[s][1]];
        a += p[0] * q[1] - q[0] * p[1];
    }
    return 0.5 * a;
}

/* Foot point of p on segment s's line; returns the signed distance [m]
 * (> 0 in the fluid), *inside = 1 when the foot lies on the segment. */
static inline double sph_mesh2d_foot(const sph_mesh2d *m, int s, const double p[3],
                                     double xi[3], int *inside)
{
    const double *n = m->line[s], *a = m->x[m->seg[s][0]], *b = m->x[m->seg[s][1]];
    double d = n[0] * p[0] + n[1] * p[1] + n[2], t, ex = b[0] - a[0], ey = b[1] - a[1];
    xi[0] = p[0] - d * n[0]; xi[1] = p[1] - d * n[1]; xi[2] = 0;
    t = m->len[s] > 0 ? ((xi[0] - a[0]) * ex + (xi[1] - a[1]) * ey) /
                            (m->len[s] * m->len[s]) : -1;
    if (inside) *inside = t >= -1e-12 && t <= 1 + 1e-12;
    return d;
}

static inline double sph__mesh_pt_seg_d2(const double p[3], const double a[3],
                                    const double b[3])
{
    double ex = b[0] - a[0], ey = b[1] - a[1], l2 = ex * ex + ey * ey, t = 0, dx, dy;
    if (l2 > 0) t = ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l2;
    if (t < 0) t = 0;
    if (t > 1) t = 1;
    dx = p[0] - a[0] - t * ex; dy = p[1] - a[1] - t * ey;
    return dx * dx + dy * dy;
}

/* Distance [m] from p to segment s. */
static inline double sph_mesh2d_seg_dist(const sph_mesh2d *m, int s, const double p[3])
{
    return sqrt(sph__mesh_pt_seg_d2(p, m->x[m->seg[s][0]], m->x[m->seg[s][1]]));
}

/* Checks: finite nodes, indices in range, degenerate (zero length or a
 * repeated node), duplicate segments, closed (every node starts exactly
 * one segment and ends exactly one: no open ends, no branching), consistent
 * orientation (a node that starts two or ends two segments), and area > 0.
 * Returns SPH_ERR_MESH (or SPH_ERR_NAN) with a message, segment numbers
 * 1-based. */
static inline int sph_mesh2d_check(const sph_mesh2d *m, int skip, sph_mesh_error *e)
{
    int *nin = NULL, *nout = NULL, s, i, st = SPH_OK;
    char why[256];
    if (e && !e->file[0]) sph__mesh_err_clear(e, "<mesh2d>");
    if (m->ns == 0) return sph__mesh_err(e, SPH_ERR_MESH, 0, -1, -1, "no segments");
    for (i = 0; i < m->nn; i++)
        if (!isfinite(m->x[i][0]) || !isfinite(m->x[i][1])) {
            snprintf(why, sizeof why, "node %d has a non-finite coordinate", i + 1);
            return sph__mesh_err(e, SPH_ERR_NAN, 0, -1, -1, why);
        }
    for (s = 0; s < m->ns; s++) {
        int a = m->seg[s][0], b = m->seg[s][1];
        if (a < 0 || b < 0 || a >= m->nn || b >= m->nn) {
            snprintf(why, sizeof why, "segment %d: node index out of range 1..%d",
                     s + 1, m->nn);
            return sph__mesh_err(e, SPH_ERR_MESH, 0, -1, s, why);
        }
        if (!(skip & SPH_MESH_CHECK_DEGENERATE) && (a == b || !(m->len[s] > 0))) {
            snprintf(why, sizeof why, "segment %d: degenerate (zero length)", s + 1);
            return sph__mesh_err(e, SPH_ERR_MESH, 0, -1, s, why);
        }
    }
    nin = (int *)calloc((size_t)m->nn + 1, sizeof *nin);
    nout = (int *)calloc((size_t)m->nn + 1, sizeof *nout);
    if (!nin || !nout) { free(nin); free(nout); return SPH_ERR_NOMEM; }
    if (!(skip & SPH_MESH_CHECK_DUPLICATE)) {
        sph__mesh_edge *ed = (sph__mesh_edge *)malloc((size_t)m->ns * sizeof *ed);
        if (!ed) { st = SPH_ERR_NOMEM; goto done; }
        for (s = 0; s < m->ns; s++) {
            int a = m->seg[s][0], b = m->seg[s][1];
            ed[s].a = a < b ? a : b; ed[s].b = a < b ? b : a; ed[s].t = s; ed[s].fwd = a < b;
        }
        qsort(ed, (size_t)m->ns, sizeof *ed, sph__mesh_cmp_edge);
        for (s = 1; s < m->ns; s++)
            if (ed[s].a == ed[s - 1].a && ed[s].b == ed[s - 1].b) {
                snprintf(why, sizeof why, "segment %d: duplicate of segment %d",
                         ed[s].t + 1, ed[s - 1].t + 1);
                st = sph__mesh_err(e, SPH_ERR_MESH, 0, -1, ed[s].t, why);
                free(ed);
                goto done;
            }
        free(ed);
    }
    for (s = 0; s < m->ns; s++) { nout[m->seg[s][0]]++; nin[m->seg[s][1]]++; }
    for (s = 0; s < m->ns; s++) {
        int k;
        for (k = 0; k < 2; k++) {
            int v = m->seg[s][k];
            int used = nin[v] + nout[v];
            if (!(skip & SPH_MESH_CHECK_CLOSED) && used == 1) {
                snprintf(why, sizeof why, "outline not closed: node %d is an "
                         "open end of segment %d", v + 1, s + 1);
                st = sph__mesh_err(e, SPH_ERR_MESH, 0, -1, s, why);
                goto done;
            }
            if (!(skip & SPH_MESH_CHECK_CLOSED) && used > 2) {
                snprintf(why, sizeof why, "node %d joins %d segments (branching "
                         "outline)", v + 1, used);
                st = sph__mesh_err(e, SPH_ERR_MESH, 0, -1, s, why);
                goto done;
            }
            if (!(skip & SPH_MESH_CHECK_ORIENT) && used == 2 && nin[v] != 1) {
                snprintf(why, sizeof why, "inconsistent orientation at node %d "
                         "(segment %d runs against its neighbour)", v + 1, s + 1);
                st = sph__mesh_err(e, SPH_ERR_MESH, 0, -1, s, why);
                goto done;
            }
        }
    }
    if (!(skip & SPH_MESH_CHECK_ORIENT) && !(skip & SPH_MESH_CHECK_CLOSED) &&
        !(sph_mesh2d_area(m) > 0)) {
        snprintf(why, sizeof why, "normals point out of the fluid (area %.6g "
                 "m^2 <= 0): run the outline counter-clockwise", sph_mesh2d_area(m));
        st = sph__mesh_err(e, SPH_ERR_MESH, 0, -1, -1, why);
    }
done:
    free(nin); free(nout);
    return st;
}

/* Appends the polyline p[0] -> p[1] -> ... -> p[np-1] (-> p[0] if closed)
 * [m] (rows of double[2]), each edge split into pieces <= h [m]; edge e
 * gets cond[e] and region[e] (arrays of np - 1, or np if closed). Nodes at
 * the corners are shared with the neighbouring edges. */
static inline int sph_mesh2d_add_polyline(sph_mesh2d *m, int np, const double (*p)[2],
                                          int closed, double h, const int *cond,
                                          const int *region)
{
    int e, ne = closed ? np : np - 1, first, prev, k;
    if (np < 2 || !(h > 0) || !cond || !region) return SPH_ERR_ARG;
    first = prev = sph_mesh2d_add_node(m, p[0][0], p[0][1]);
    if (first < 0) return SPH_ERR_NOMEM;
    for (e = 0; e < ne; e++) {
        const double *a = p[e], *b = p[(e + 1) % np];
        double l = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]));
        int ns = sph__mesh_nseg(l, h, 1);
        for (k = 1; k <= ns; k++) {
            int cur;
            if (k == ns && closed && e == ne - 1) cur = first;
            else if (k == ns) cur = sph_mesh2d_add_node(m, b[0], b[1]);
            else cur = sph_mesh2d_add_node(m, a[0] + (b[0] - a[0]) * k / ns,
                                           a[1] + (b[1] - a[1]) * k / ns);
            if (cur < 0 || sph_mesh2d_add_seg(m, prev, cur, cond[e], NULL, region[e]) < 0)
                return SPH_ERR_NOMEM;
            prev = cur;
        }
    }
    sph_mesh2d_update(m);
    return SPH_OK;
}

/* Rectangular channel [x0, x1] x [y0, y1] [m], segments <= h: bottom and
 * top adherence (WALL), x = x0 velocity inlet (INLET), x = x1 pressure
 * outlet (OUTLET). m must be empty; on failure it is freed. */
static inline int sph_mesh2d_build_rect(double x0, double y0, double x1, double y1,
                                        double h, sph_mesh2d *m)
{
    double p[4][2];
    int cond[4] = {SPH_MESH_ADHERENCE, SPH_MESH_PRESSURE, SPH_MESH_ADHERENCE,
                   SPH_MESH_INLET};
    int reg[4] = {SPH_MESH_REGION_WALL, SPH_MESH_REGION_OUTLET,
                  SPH_MESH_REGION_WALL, SPH_MESH_REGION_INLET};
    int st;
    sph_mesh2d_init(m);
    if (!(x1 > x0) || !(y1 > y0) || !(h > 0)) return SPH_ERR_ARG;
    p[0][0] = x0; p[0][1] = y0; p[1][0] = x1; p[1][1] = y0;
    p[2][0] = x1; p[2][1] = y1; p[3][0] = x0; p[3][1] = y1;
    st = sph_mesh2d_add_polyline(m, 4, (const double (*)[2])p, 1, h, cond, reg);
    if (!st) st = sph_mesh2d_check(m, 0, NULL);
    if (st) sph_mesh2d_free(m);
    return st;
}

/* Walls of a channel periodic in x: y = 0 and y = H [m], both adherence
 * (region WALL), each one segment over [0, L] [m], fluid between them.
 * Open (no end walls): use sph_mirror_escaped_open for the escape check. */
static inline int sph_mesh2d_build_channel(double L, double H, sph_mesh2d *m)
{
    int st;
    sph_mesh2d_init(m);
    if (!(L > 0) || !(H > 0)) return SPH_ERR_ARG;
    /* add_node / add_seg return the new index, or a negative status */
    st = sph_mesh2d_add_node(m, 0, 0);
    if (st >= 0) st = sph_mesh2d_add_node(m, L, 0);
    if (st >= 0) st = sph_mesh2d_add_node(m, L, H);
    if (st >= 0) st = sph_mesh2d_add_node(m, 0, H);
    /* fluid on the left of a -> b: bottom left to right, top right to left */
    if (st >= 0) st = sph_mesh2d_add_seg(m, 0, 1, SPH_MESH_ADHERENCE, NULL, SPH_MESH_REGION_WALL);
    if (st >= 0) st = sph_mesh2d_add_seg(m, 2, 3, SPH_MESH_ADHERENCE, NULL, SPH_MESH_REGION_WALL);
    if (st < 0) { sph_mesh2d_free(m); return st; }
    sph_mesh2d_update(m);
    return SPH_OK;
}

/* Backward-facing step: inlet channel of height hin [m] at the top,
 * 0 <= x <= l1, H - hin <= y <= H, then the full height H for
 * l1 <= x <= l1 + l2; the step face x = l1, 0 <= y <= H - hin is
 * adherence with region STEP, the other walls WALL, x = 0 inlet, x = l1 + l2
 * outlet. Segments <= h. m must be empty; on failure it is freed. */
static inline int sph_mesh2d_build_step(double l1, double l2, double hin, double H,
                                        double h, sph_mesh2d *m)
{
    double p[6][2];
    int cond[6] = {SPH_MESH_ADHERENCE, SPH_MESH_ADHERENCE, SPH_MESH_ADHERENCE,
                   SPH_MESH_PRESSURE, SPH_MESH_ADHERENCE, SPH_MESH_INLET};
    int reg[6] = {SPH_MESH_REGION_WALL, SPH_MESH_REGION_STEP, SPH_MESH_REGION_WALL,
                  SPH_MESH_REGION_OUTLET, SPH_MESH_REGION_WALL, SPH_MESH_REGION_INLET};
    int st;
    sph_mesh2d_init(m);
    if (!(l1 > 0) || !(l2 > 0) || !(hin > 0) || !(H > hin) || !(h > 0))
        return SPH_ERR_ARG;
    p[0][0] = 0; p[0][1] = H - hin;
    p[1][0] = l1; p[1][1] = H - hin;
    p[2][0] = l1; p[2][1] = 0;
    p[3][0] = l1 + l2; p[3][1] = 0;
    p[4][0] = l1 + l2; p[4][1] = H;
    p[5][0] = 0; p[5][1] = H;
    st = sph_mesh2d_add_polyline(m, 6, (const double (*)[2])p, 1, h, cond, reg);
    if (!st) st = sph_mesh2d_check(m, 0, NULL);
    if (st) sph_mesh2d_free(m);
    return st;
}

/* 2D lattice particles inside the closed outline m: points offset +
 * (i + 1/2) dx (z = 0), kept when the winding number is > 0 (signed
 * crossings of the row, a node on the row counted as above it, the same
 * for both its segments) and the distance to every segment >= min_dist
 * (default dx/2, less a relative 1e-9). *x is malloc'd, the caller frees it.
 * Cost: O(rows x segments per row bin + points x segments per cell). */
static inline int sph_mesh2d_fill(const sph_mesh2d *m, const sph_mesh_fill_desc *d,
                                  int *n, double (**x)[3])
{
    double lo[2], hi[2], dx, r, r2, cs, clo[2], bs;
    long ilo[2], nl[2], row, *cnt = NULL, tot = 0;
    int k, s, st = SPH_OK, nc[2], nb, *bstart = NULL, *bseg = NULL, *cstart = NULL,
        *cseg = NULL, (*box)[6] = NULL, maxbin = 0, nthr = 1, one[2] = {1, 1};
    sph__mesh_cross_t *crb = NULL;
    double (*out)[3] = NULL;
    int pass;
    *n = 0; *x = NULL;
    if (!d || !(d->dx > 0) || m->ns == 0) return SPH_ERR_ARG;
    dx = d->dx;
    r = (d->min_dist > 0 ? d->min_dist : 0.5 * dx) * (1.0 - 1e-9);
    r2 = r > 0 ? r * r : 0;
    lo[0] = hi[0] = m->x[0][0]; lo[1] = hi[1] = m->x[0][1];
    for (s = 1; s < m->nn; s++)
        for (k = 0; k < 2; k++) {
            if (m->x[s][k] < lo[k]) lo[k] = m->x[s][k];
            if (m->x[s][k] > hi[k]) hi[k] = m->x[s][k];
        }
    for (k = 0; k < 2; k++) {
        double a = ceil((lo[k] - d->offset[k]) / dx - 0.5),
               b = floor((hi[k] - d->offset[k]) / dx - 0.5);
        if (b < a) return SPH_OK;
        if (b - a + 1 > 1e8) return SPH_ERR_CAPACITY;
        ilo[k] = (long)a; nl[k] = (long)(b - a + 1);
    }
    box = (int (*)[6])malloc((size_t)m->ns * sizeof *box);
    if (!box) return SPH_ERR_NOMEM;
    /* row bins along y */
    bs = (hi[1] - lo[1]) / (sqrt((double)m->ns) + 1.0);
    if (bs < dx) bs = dx;
    nb = (int)((hi[1] - lo[1]) / bs) + 1;
    for (s = 0; s < m->ns; s++) {
        double a = m->x[m->seg[s][0]][1], b = m->x[m->seg[s][1]][1];
        if (a > b) { double t = a; a = b; b = t; }
        box[s][0] = 0; box[s][1] = 0;
        box[s][2] = sph__mesh_clampi(floor((a - lo[1]) / bs), nb);
        box[s][3] = sph__mesh_clampi(floor((b - lo[1]) / bs), nb);
    }
    one[0] = 1; one[1] = nb;
    st = sph__mesh_csr(nb, m->ns, (const int (*)[6])box, 2, one, &bstart, &bseg);
    if (st) goto done;
    for (k = 0; k < nb; k++)
        if (bstart[k + 1] - bstart[k] > maxbin) maxbin = bstart[k + 1] - bstart[k];
    cs = 2 * r > dx ? 2 * r : dx;
    for (;;) {
        for (k = 0; k < 2; k++) {
            clo[k] = lo[k] - r;
            nc[k] = (int)((hi[k] - lo[k] + 2 * r) / cs) + 1;
        }
        if ((double)nc[0] * nc[1] <= 4e6) break;
        cs *= 1.5;
    }
    for (s = 0; s < m->ns; s++)
        for (k = 0; k < 2; k++) {
            double a = m->x[m->seg[s][0]][k], b = m->x[m->seg[s][1]][k];
            if (a > b) { double t = a; a = b; b = t; }
            box[s][2 * k] = sph__mesh_clampi(floor((a - r - clo[k]) / cs), nc[k]);
            box[s][2 * k + 1] = sph__mesh_clampi(floor((b + r - clo[k]) / cs), nc[k]);
        }
    st = sph__mesh_csr(nc[0] * nc[1], m->ns, (const int (*)[6])box, 2, nc, &cstart, &cseg);
    if (st) goto done;
#ifdef _OPENMP
    nthr = omp_get_max_threads();
#endif
    cnt = (long *)malloc((size_t)(nl[1] + 1) * sizeof *cnt);
    crb = (sph__mesh_cross_t *)malloc((size_t)nthr * (size_t)(maxbin + 1) * sizeof *crb);
    if (!cnt || !crb) { st = SPH_ERR_NOMEM; goto done; }
    for (pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            for (row = 0; row < nl[1]; row++) { long c = cnt[row]; cnt[row] = tot; tot += c; }
            cnt[nl[1]] = tot;
            if (tot > INT_MAX) { st = SPH_ERR_CAPACITY; goto done; }
            out = (double (*)[3])malloc((size_t)(tot ? tot : 1) * sizeof *out);
            if (!out) { st = SPH_ERR_NOMEM; goto done; }
        }
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 16)
#endif
        for (row = 0; row < nl[1]; row++) {
            double y = d->offset[1] + (ilo[1] + row + 0.5) * dx;
            int b = (int)floor((y - lo[1]) / bs), q, ncr = 0, w = 0, me = 0;
            long i, c = 0;
            sph__mesh_cross_t *cr;
#ifdef _OPENMP
            me = omp_get_thread_num();
#endif
            cr = crb + (size_t)me * (maxbin + 1);
            if (b >= 0 && b < nb)
                for (q = bstart[b]; q < bstart[b + 1]; q++) {
                    int sg = bseg[q];
                    const double *u = m->x[m->seg[sg][0]], *v = m->x[m->seg[sg][1]];
                    int au = u[1] > y, av = v[1] > y; /* on the row = below */
                    if (au == av) continue;
                    cr[ncr].x = u[0] + (v[0] - u[0]) * (y - u[1]) / (v[1] - u[1]);
                    cr[ncr].s = av ? -1 : 1; /* upward: fluid on -x side */
                    ncr++;
                }
            if (ncr > 1) qsort(cr, (size_t)ncr, sizeof *cr, sph__mesh_cmp_cross);
            q = 0;
            for (i = 0; i < nl[0] && ncr > 0; i++) {
                double p[3], xx = d->offset[0] + (ilo[0] + i + 0.5) * dx;
                int cx, cy, ok = 1, e;
                while (q < ncr && cr[q].x < xx) w += cr[q++].s;
                if (q == ncr && w <= 0) break;
                if (w <= 0) continue;
                p[0] = xx; p[1] = y; p[2] = 0;
                cx = (int)floor((xx - clo[0]) / cs); cy = (int)floor((y - clo[1]) / cs);
                if (cx >= 0 && cy >= 0 && cx < nc[0] && cy < nc[1]) {
                    int cc = cy * nc[0] + cx;
                    for (e = cstart[cc]; e < cstart[cc + 1] && ok; e++) {
                        int sg = cseg[e];
                        if (sph__mesh_pt_seg_d2(p, m->x[m->seg[sg][0]], m->x[m->seg[sg][1]]) < r2)
                            ok = 0;
                    }
                }
                if (!ok) continue;
                if (pass == 1) {
                    out[cnt[row] + c][0] = xx; out[cnt[row] + c][1] = y;
                    out[cnt[row] + c][2] = 0;
                }
                c++;
            }
            if (pass == 0) cnt[row] = c;
        }
    }
    *n = (int)tot; *x = out; out = NULL;
done:
    free(box); free(bstart); free(bseg); free(cstart); free(cseg); free(cnt);
    free(crb); free(out);
    return st;
}

/* Winding number of the outline at p (brute force, O(ns)): 1 inside. */
static inline int sph_mesh2d_winding(const sph_mesh2d *m, const double p[3])
{
    int s, w = 0;
    for (s = 0; s < m->ns; s++) {
        const double *u = m->x[m->seg[s][0]], *v = m->x[m->seg[s][1]];
        int au = u[1] > p[1], av = v[1] > p[1];
        double xc;
        if (au == av) continue;
        xc = u[0] + (v[0] - u[0]) * (p[1] - u[1]) / (v[1] - u[1]);
        if (xc < p[0]) w += av ? -1 : 1;
    }
    return w;
}

#endif /* SPH_MESH_H */
