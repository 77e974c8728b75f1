/* sph_mesh2d.h - segment walls (2D): the outline struct, construction,
 * geometry (lines, normals, lengths, area, foot points, distances, winding
 * number), checks, and the 2D cases' outlines (polyline, rectangular
 * channel, periodic channel, backward-facing step, lid-driven box).
 *
 * Needs sph_mesh.h (conditions, region tags, check bits, error helpers) and
 * sph_status.h (same directory); otherwise libc and libm only. Every
 * function is static inline. The 2D lattice fill is in sph_mesh_fill.h.
 *
 * Use:
 *     #include "sph/sph_mesh2d.h"
 *     sph_mesh2d m; sph_error err; double p[3] = {1e-3, 0.2e-3, 0};
 *     if (sph_mesh2d_build_rect(0, 0, 2e-3, 0.5e-3, 0.1e-3, &m) == SPH_OK) {
 *         // segment s: m.seg[s][0..1] nodes, m.line[s] = (n, c) with n the
 *         // unit inward (left) normal, signed distance n.p + c (> 0 inside)
 *         if (sph_mesh2d_check(&m, 0, &err) != SPH_OK)
 *             fprintf(stderr, "%s\n", err.msg);    // "<mesh2d>: ..."
 *         if (sph_mesh2d_winding(&m, p) > 0) { }   // p inside
 *         sph_mesh2d_free(&m);
 *     }
 *
 * Conventions: those of sph_mesh.h (SI units, conditions, regions, errors
 * with index = the segment). Segments (a, b), nodes as double[3] with
 * z = 0; the inward normal is the left normal (-(b-a)_y, (b-a)_x)/|b-a|: an
 * outer boundary runs counter-clockwise; sph_mesh2d_area() > 0. A
 * sph_mesh2d owns its arrays (x, seg, cond, val, region, src, line, vel,
 * len); sph_mesh2d_free() releases them.
 *
 * References: thesis section 3.4 (walls; in 2D lines instead of planes);
 * MODEL.md section 4.
 *
 * History: 2026-12 first version (in sph_mesh.h); 2026-12 own header,
 * errors in the common sph_error; 2026-12 sph_mesh2d_build_lid_box.
 */
#ifndef SPH_MESH2D_H
#define SPH_MESH2D_H

#ifndef SPH_MESH_H
#include "sph_mesh.h"
#endif
#ifndef SPH_MESH_H
#error "sph_mesh2d.h needs sph_mesh.h (copy it beside this header)"
#endif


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
static inline int sph_mesh2d_check(const sph_mesh2d *m, int skip, sph_error *e)
{
    int *nin = NULL, *nout = NULL, s, i, st = SPH_OK;
    char why[256];
    sph_error_clear(e);
    if (m->ns == 0) return sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, -1, "no segments");
    for (i = 0; i < m->nn; i++)
        if (!isfinite(m->x[i][0]) || !isfinite(m->x[i][1])) {
            snprintf(why, sizeof why, "node %d has a non-finite coordinate", i + 1);
            return sph__mesh_err(e, "<mesh2d>", SPH_ERR_NAN, 0, -1, -1, why);
        }
    for (s = 0; s < m->ns; s++) {
        int a = m->seg[s][0], b = m->seg[s][1];
        if (a < 0 || b < 0 || a >= m->nn || b >= m->nn) {
            snprintf(why, sizeof why, "segment %d: node index out of range 1..%d",
                     s + 1, m->nn);
            return sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, s, why);
        }
        if (!(skip & SPH_MESH_CHECK_DEGENERATE) && (a == b || !(m->len[s] > 0))) {
            snprintf(why, sizeof why, "segment %d: degenerate (zero length)", s + 1);
            return sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, s, why);
        }
    }
    nin = (int *)calloc((size_t)m->nn + 1, sizeof *nin);
    nout = (int *)calloc((size_t)m->nn + 1, sizeof *nout);
    if (!nin || !nout) { free(nin); free(nout); return sph__mesh_err(e, "<mesh2d>", SPH_ERR_NOMEM, 0, -1, -1, "out of memory"); }
    if (!(skip & SPH_MESH_CHECK_DUPLICATE)) {
        sph__mesh_edge *ed = (sph__mesh_edge *)malloc((size_t)m->ns * sizeof *ed);
        if (!ed) { st = sph__mesh_err(e, "<mesh2d>", SPH_ERR_NOMEM, 0, -1, -1, "out of memory"); goto done; }
        for (s = 0; s < m->ns; s++) {
            int a = m->seg[s][0], b = m->seg[s][1];
            ed[s].a = a < b ? a : b; ed[s].b = a < b ? b : a; ed[s].t = s; ed[s].fwd = a < b;
        }
        qsort(ed, (size_t)m->ns, sizeof *ed, sph__mesh_cmp_edge);
        for (s = 1; s < m->ns; s++)
            if (ed[s].a == ed[s - 1].a && ed[s].b == ed[s - 1].b) {
                snprintf(why, sizeof why, "segment %d: duplicate of segment %d",
                         ed[s].t + 1, ed[s - 1].t + 1);
                st = sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, ed[s].t, why);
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
                st = sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, s, why);
                goto done;
            }
            if (!(skip & SPH_MESH_CHECK_CLOSED) && used > 2) {
                snprintf(why, sizeof why, "node %d joins %d segments (branching "
                         "outline)", v + 1, used);
                st = sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, s, why);
                goto done;
            }
            if (!(skip & SPH_MESH_CHECK_ORIENT) && used == 2 && nin[v] != 1) {
                snprintf(why, sizeof why, "inconsistent orientation at node %d "
                         "(segment %d runs against its neighbour)", v + 1, s + 1);
                st = sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, s, why);
                goto done;
            }
        }
    }
    if (!(skip & SPH_MESH_CHECK_ORIENT) && !(skip & SPH_MESH_CHECK_CLOSED) &&
        !(sph_mesh2d_area(m) > 0)) {
        snprintf(why, sizeof why, "normals point out of the fluid (area %.6g "
                 "m^2 <= 0): run the outline counter-clockwise", sph_mesh2d_area(m));
        st = sph__mesh_err(e, "<mesh2d>", SPH_ERR_MESH, 0, -1, -1, why);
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


/* Region tag of a driven box's moving lid (the other walls: WALL). */
#ifndef SPH_MESH_REGION_LID
#define SPH_MESH_REGION_LID 5
#endif

/* Closed box [x0, x1] x [y0, y1] [m] driven by its lid (the lid-driven
 * cavity), segments <= h [m]: the top y = y1 slides along itself at ulid
 * [m/s] (+x), as a prescribed wall velocity (SPH_MESH_VELOCITY, val =
 * (ulid, 0, 0), region SPH_MESH_REGION_LID); the bottom and the sides are
 * fixed no-slip walls (ADHERENCE, region WALL). The lid's nodes do not
 * move: only its tangential velocity enters, through the no-slip mirror
 * rule u' = 2 u_w - u (sph_mirror.h). Corners: nodes shared by the lid and
 * the sides (the velocity jumps there, as in every lid-driven cavity). No
 * inlet or outlet: the pressure is fixed up to a constant (sph_ppe.h
 * projects the null space). m must be empty; on failure it is freed. */
static inline int sph_mesh2d_build_lid_box(double x0, double y0, double x1, double y1,
                                           double h, double ulid, sph_mesh2d *m)
{
    double p[4][2];
    int cond[4] = {SPH_MESH_ADHERENCE, SPH_MESH_ADHERENCE, SPH_MESH_VELOCITY,
                   SPH_MESH_ADHERENCE};
    int reg[4] = {SPH_MESH_REGION_WALL, SPH_MESH_REGION_WALL, SPH_MESH_REGION_LID,
                  SPH_MESH_REGION_WALL};
    int st, s;
    sph_mesh2d_init(m);
    if (!(x1 > x0) || !(y1 > y0) || !(h > 0) || !isfinite(ulid)) return SPH_ERR_ARG;
    p[0][0] = x0; p[0][1] = y0; p[1][0] = x1; p[1][1] = y0;
    p[2][0] = x1; p[2][1] = y1; p[3][0] = x0; p[3][1] = y1;
    st = sph_mesh2d_add_polyline(m, 4, (const double (*)[2])p, 1, h, cond, reg);
    for (s = 0; !st && s < m->ns; s++)
        if (m->region[s] == SPH_MESH_REGION_LID) m->val[s][0] = ulid;
    if (!st) st = sph_mesh2d_check(m, 0, NULL);
    if (st) sph_mesh2d_free(m);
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


#endif /* SPH_MESH2D_H */
