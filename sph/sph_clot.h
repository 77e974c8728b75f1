/* sph_clot.h - measuring a clot: the attached clot's length, height,
 * volume and exposed area, its solid, anchor and bond counts, the
 * embolised solid, from particle positions, the solid flags and the spring
 * network; and the step-face trigger region of a sudden expansion (3D
 * triangles, 2D segments). The quantities of issue 13 and of the
 * experiment it is compared with (thesis section 4.4; MODEL.md section 7).
 *
 * Needs sph_springs.h (and sph_domain.h, sph_status.h), sph_kernel.h,
 * sph_mesh2d.h (and sph_mesh.h) and sph_cells.h beside it; libc and libm
 * otherwise.
 *
 * Use: a complete program (a bonded pair on the wall y = 0, a loose particle)
 *     #include <stdio.h>
 *     #include "sph/sph_clot.h"
 *     enum { N = 3 };
 *     int main(void)
 *     {
 *         double dx = 1e-4;                                          // [m]
 *         double x[N][3] = {{0.5e-4, 0.5e-4, 0}, {0.5e-4, 1.5e-4, 0}, {9e-4, 5e-4, 0}};
 *         double foot[N][3] = {{0.5e-4, 0, 0}, {0.5e-4, 0, 0}, {9e-4, 0, 0}}; // wall points
 *         unsigned char solid[N] = {1, 1, 1};
 *         int64_t nb_start[N + 1] = {0, 1, 2, 2};                    // lists within 2h
 *         int nb[2] = {1, 0};
 *         sph_springs_desc sd = {0};
 *         sph_springs net;
 *         sph_clot_desc cd = {0};
 *         sph_clot_metrics cm;
 *         sph_error err;
 *         sd.dx = dx; sd.k_e = 7.1; sd.dom.dim = 2;                  // [m], [Pa]
 *         sd.anchor_dist = 0.6 * dx;                                 // [m] particle 0 only
 *         if (sph_springs_init(&net, &sd) != SPH_OK) return 1;
 *         sph_springs_bond_new_solids(&net, N, (const double (*)[3])x, solid, nb_start, nb);
 *         sph_springs_anchor_new(&net, N, (const double (*)[3])x, solid,
 *                                (const double (*)[3])foot);
 *         cd.dom.dim = 2; cd.dx = dx;             // h 1.3 dx and V dx^2 by default
 *         cd.x_step = 0; cd.wall = 0;             // [m] the step face x = 0, the wall y = 0
 *         if (sph_clot_measure(&cd, N, 0, (const double (*)[3])x, NULL, solid, &net,
 *                              NULL, NULL, &cm, &err) != SPH_OK) {  // lists NULL: brute force
 *             fprintf(stderr, "%s\n", err.msg);
 *             return 1;
 *         }
 *         printf("length %g m, height %g m, %d attached, %d embolised\n",
 *                cm.length, cm.height, cm.attached, cm.embolised);  // 1e-4, 2e-4, 2, 1
 *         sph_springs_free(&net);
 *         return cm.attached != 2 || cm.embolised != 1;
 *     }
 *
 * Geometry: the expansion runs along +x with its axis on y = z = 0
 * (sph_mesh_build_expansion), the step face at x = desc.x_step. 3D: the
 * downstream wall is the cylinder r = desc.wall = R2 (r^2 = y^2 + z^2).
 * 2D (the planar step, sph_mesh2d_build_step): the wall the clot sits on is
 * the line y = desc.wall.
 *
 * Measures (of the attached clot: the solid particles connected through
 * bonds to a particle with a wall anchor; union-find over the bonds):
 *   length  [m]  max (x_i - x_step) + dx / 2: to the outer face of the
 *                farthest particle, so that a block of N lattice layers
 *                against the step face measures N dx (0: no attached solid);
 *   height  [m]  3D: R2 - min r_i + dx / 2; 2D: max |y_i - wall| + dx / 2
 *                (the same half spacing: M layers on the wall measure M dx);
 *   volume  [m^dim] attached count x V (V = desc.V, 0: dx^dim; 2D: per
 *                unit depth);
 *   area    [m^(dim-1)] exposed area, the coarea estimate
 *                A = sum_i V_i |grad c|_i,
 *                grad c_i = B_i^-T sum_j V_j (c_j - c_i) grad_i W_ij,
 *                B_i = -sum_j V_j x_ij (x) grad_i W_ij (the corrected
 *                gradient, Bonet & Lok 1999: exact for a linear field),
 *                c = 1 on the attached clot, 0 on every other particle
 *                (fluid and embolised solid), the sum over the real
 *                particles i < n, j over real particles and mirrors (a
 *                mirror takes the c of its source: the wall continues the
 *                field, so the clot's faces on a wall carry no gradient and
 *                a face meeting the wall keeps its full kernel). For a flat
 *                interface the smoothed indicator c~ = c * W is monotone
 *                across it and integral |grad c~| dn = 1 (the coarea
 *                formula): A is the interface area, blurred over 2h.
 *                Measured (tests/test_clot.c): a flat face on the lattice
 *                exactly (the uncorrected sum gives the lattice's moment
 *                instead, 0.974 at h = 1.3 dx, 0.997 at 1.5 dx); a convex
 *                90 degree corner in 2D loses 0.42 h; a cubic-lattice
 *                annulus on a pipe wall reads 1.4 % low (0.16 h per unit
 *                length of its convex edge, staircase included); a lattice jittered by
 *                up to 0.1 dx reads 2.1 % high (the rough interface).
 *                Without mirrors (nm = 0) the correction B_i^-1 makes up
 *                for most of the missing support next to a wall: the 2D
 *                test block reads 16.63 dx against 16.45 with mirrors;
 *   exposed      attached particles with a particle outside the clot (c = 0,
 *                real or mirror) closer than 1.5 dx: the surface layer (on a
 *                lattice: face and edge neighbours; a lower bound of the
 *                area in particles, A / dx^(dim-1) counts each face);
 *   the step clot: length_step, height_step, volume_step, step (count) of
 *                the groups with an anchor on the step face or within dx of
 *                its corners (wall point |x - x_step| <= dx): the clot the
 *                experiment measures, without the solid that settles on its
 *                own on the walls downstream (which length and height
 *                include: in the 2D step a few emboli re-anchored 10 mm
 *                past the clot);
 *   solid, attached, embolised = solid - attached (solid in groups with no
 *   anchor: torn off or never attached), groups, emboli (bonded groups,
 *   those without an anchor; an isolated solid is a group of one), anchors,
 *   bonds (the network's counts), volume_embolised.
 *
 * Reattachment (sph_clot_wallflow_*): the axial velocity of the wall
 * layer (2D |y - wall| < band, 3D R2 - r < band) summed into bins of width
 * w along x from x0 (the step face), over as many calls as the caller
 * makes (a time average); the reattachment is the last change of the bin
 * means from backflow (u_x < 0) to forward flow, interpolated linearly
 * between the bin centres (the "last sign change of u_x in the
 * near-wall layer of the outer wall"; a corner eddy next to the step,
 * forward flow at the wall, is passed over). The length the clot grows
 * into (thesis 4.4: it stops near the reattachment).
 *
 * Trigger region (sph_clot_step_face, sph_clot_step_face2d): the no-slip
 * (adherence) triangles whose unit normal lies along x (|n_x| > 1 - 1e-9)
 * with all three nodes within tol of x = x0: the annular step face of the
 * expansion, pi (R2^2 - R1^2) for the circles' inscribed polygons; 2D the
 * step's vertical segments. They get region tag `region` (the injured
 * region of sph_thrombus.h) when region >= 0; the return value is their
 * count, *area (or *length) their total.
 *
 * A run's history (sph_clot_watch: examples/bfs.c's history.csv): the
 * metrics between two steps on lists of their own (sph_clot_measure_now:
 * the solver's lists and mirror rows are the last step's then), the slab
 * fluxes and recirculating volume (sph_clot_flow), the reattachment's
 * window, and the stop rule (sph_clot_stop: the attached length changing
 * by less than 1 % over 0.5 s, not before 3 s; plain data, saved whole in
 * a checkpoint). sph_clot_band_text writes the clot against the measured
 * band (SPH_CLOT_BOVINE_*, SPH_CLOT_HUMAN_*: Yang et al. 2021).
 *
 * Conventions: SI units; positions rows of double[3] (2D: z = 0), real
 * particles 0 .. n-1 then mirrors n .. n+nm-1 (msrc[k] the source of
 * mirror n + k, as sph_isph's s.msrc); neighbour lists CSR over
 * n + nm rows as sph_cells.h builds them (radius 2h; rows of mirrors are
 * not read), or NULL: brute force, O((n + nm) n), for tests and small
 * clouds. In a thrombus run (sph_thrombus.h) after sph_isph_begin, whose
 * lists cover fluid and mirrors: sph_clot_measure(&cd, s.n, s.nm,
 * (const double (*)[3])s.x, s.msrc, th.solid, &th.net, s.cells.nb_start,
 * s.cells.nb, &cm, &err). Bonds and anchors are read from the network (sph_springs.h):
 * bond[b].i, .j and anchor[a].i, particle indices < n. Errors: SPH_ERR_ARG
 * (bad desc, NULL array, index out of range), SPH_ERR_NOMEM; the reason in
 * *err.
 *
 * References: thesis section 4.4 (the step, its clot's length and height);
 * Bonet & Lok (1999) Comput. Methods Appl. Mech. Eng. 180:97 (the
 * corrected gradient);
 * MODEL.md section 7 (the measured band: Yang, Neuberger & Manning 2021);
 * Federer (1959) / the coarea formula for the area; Tarjan (1975) J. ACM
 * 22:215 (union-find with path halving).
 *
 * History: 2026-12 first version; 2026-12 sph_clot_measure_now, _flow,
 * _stop, _watch, _band_text (the step case's stages 2 and 3).
 */
#ifndef SPH_CLOT_H
#define SPH_CLOT_H

#ifndef SPH_SPRINGS_H
#include "sph_springs.h"
#endif
#ifndef SPH_KERNEL_H
#include "sph_kernel.h"
#endif
#ifndef SPH_MESH2D_H
#include "sph_mesh2d.h"
#endif
#ifndef SPH_CELLS_H
#include "sph_cells.h"
#endif
#if !defined(SPH_SPRINGS_H) || !defined(SPH_KERNEL_H) || !defined(SPH_MESH2D_H) || !defined(SPH_CELLS_H)
#error "sph_clot.h needs sph_springs.h, sph_kernel.h, sph_mesh2d.h and sph_cells.h (and theirs) beside it"
#endif

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Settings; zero means the documented default. */
typedef struct sph_clot_desc {
    sph_domain dom; /* dim (0: 3), h [m] (0: 1.3 dx), periods (as the flow's) */
    double dx;      /* [m] particle spacing; > 0 */
    double V;       /* [m^dim] particle volume (0: dx^dim) */
    double x_step;  /* [m] the step face's x */
    double wall;    /* [m] 3D: the downstream radius R2; 2D: the wall's y */
} sph_clot_desc;

typedef struct sph_clot_metrics {
    double length;   /* [m] attached clot, from the step face */
    double height;   /* [m] attached clot, from the wall */
    double volume;   /* [m^dim] attached count x V */
    double area;     /* [m^(dim-1)] exposed area (coarea estimate) */
    double volume_embolised; /* [m^dim] */
    int solid, attached, embolised, exposed;
    int groups, emboli;      /* bonded groups of solid, those without anchor */
    int64_t anchors, bonds;
    /* the step clot: the groups anchored on the step face or within dx of
       its corners (an anchor's wall point at |x - x_step| <= dx); the rest of
       the attached solid sits on the walls downstream on its own */
    double length_step, height_step; /* [m] as length, height */
    double volume_step;              /* [m^dim] */
    int step;                        /* its particles */
} sph_clot_metrics;

/* g <- B^-T g... the corrected gradient: B = -sum_j V_j x_ij (x) grad_i W_ij
 * (I on a complete, regular neighbourhood; Bonet & Lok 1999) maps the
 * gradient of a linear field to B^T grad f: solve B^T y = g (dim x dim);
 * g is left as it is when B is singular (det below 1e-6 of its scale). */
static inline void sph__clot_correct(double B[3][3], int dim, double g[3])
{
    double y[3];
    if (dim == 2) {
        double det = B[0][0] * B[1][1] - B[0][1] * B[1][0];
        double sc = B[0][0] * B[0][0] + B[1][1] * B[1][1];
        if (!(fabs(det) > 1e-6 * sc)) return;
        y[0] = (B[1][1] * g[0] - B[1][0] * g[1]) / det;
        y[1] = (-B[0][1] * g[0] + B[0][0] * g[1]) / det;
        g[0] = y[0]; g[1] = y[1];
    } else {
        double T[3][3], det, sc = 0;
        int p, q;
        for (p = 0; p < 3; p++)
            for (q = 0; q < 3; q++) { T[p][q] = B[q][p]; sc += T[p][q] * T[p][q]; }
        det = T[0][0] * (T[1][1] * T[2][2] - T[1][2] * T[2][1]) -
              T[0][1] * (T[1][0] * T[2][2] - T[1][2] * T[2][0]) +
              T[0][2] * (T[1][0] * T[2][1] - T[1][1] * T[2][0]);
        if (!(fabs(det) > 1e-6 * sc * sqrt(sc))) return;
        for (p = 0; p < 3; p++) { /* Cramer */
            double M[3][3];
            int r, s;
            for (r = 0; r < 3; r++)
                for (s = 0; s < 3; s++) M[r][s] = s == p ? g[r] : T[r][s];
            y[p] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                    M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                    M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
        }
        g[0] = y[0]; g[1] = y[1]; g[2] = y[2];
    }
}

/* Measures the clot (see the top comment). x: n + nm rows; msrc: nm
 * sources (NULL if nm = 0); solid: n flags; nb_start/nb: CSR lists within
 * 2h over n + nm rows, or both NULL (brute force). */
static inline int sph_clot_measure(const sph_clot_desc *desc, int n, int nm,
                                   const double (*x)[3], const int *msrc,
                                   const unsigned char *solid, const sph_springs *net,
                                   const int64_t *nb_start, const int *nb,
                                   sph_clot_metrics *out, sph_error *err)
{
    sph_clot_desc d;
    int *par = NULL, *has = NULL, i, k, nt = n + nm;
    unsigned char *c = NULL;
    double lmax = -INFINITY, hmax = -INFINITY, rmin = INFINITY, s2;
    double lst = -INFINITY, hst = -INFINITY, rst = INFINITY;
    int64_t b;
    sph_error_clear(err);
    if (!desc || !out || n < 0 || nm < 0 || (n > 0 && (!x || !solid)) || !net ||
        (nm > 0 && !msrc) || (!nb_start) != (!nb))
        return sph_error_set(err, SPH_ERR_ARG, -1, "clot: NULL argument or negative count");
    d = *desc;
    if (!(d.dx > 0) || !isfinite(d.dx))
        return sph_error_set(err, SPH_ERR_ARG, -1, "clot: dx %g must be > 0", d.dx);
    if (d.dom.h == 0) d.dom.h = 1.3 * d.dx;
    if (sph_domain_resolve(&d.dom, &d.dom) != SPH_OK)
        return sph_error_set(err, SPH_ERR_ARG, -1, "clot: bad domain (dim 2 or 3, h > 0)");
    if (d.V == 0) d.V = d.dom.dim == 2 ? d.dx * d.dx : d.dx * d.dx * d.dx;
    if (!(d.V > 0)) return sph_error_set(err, SPH_ERR_ARG, -1, "clot: V %g must be > 0", d.V);
    for (k = 0; k < nm; k++)
        if (msrc[k] < 0 || msrc[k] >= n)
            return sph_error_set(err, SPH_ERR_ARG, n + k, "clot: mirror %d: source %d not in 0..%d",
                                 n + k, msrc[k], n - 1);
    memset(out, 0, sizeof *out);
    out->anchors = net->nanchor;
    out->bonds = net->nbond;
    par = (int *)malloc((size_t)(n > 0 ? n : 1) * sizeof *par);
    has = (int *)calloc((size_t)(n > 0 ? n : 1), sizeof *has);
    c = (unsigned char *)calloc((size_t)(nt > 0 ? nt : 1), 1);
    if (!par || !has || !c) {
        free(par); free(has); free(c);
        return sph_error_set(err, SPH_ERR_NOMEM, -1, "clot: out of memory (%d particles)", nt);
    }
    if (sph_springs_groups(net, n, par, &b) != SPH_OK) {
        int p = net->bond[b].i, q = net->bond[b].j;
        free(par); free(has); free(c);
        return sph_error_set(err, SPH_ERR_ARG, (long)b, "clot: bond %ld: (%d, %d) not in 0..%d",
                             (long)b, p, q, n - 1);
    }
    for (b = 0; b < net->nanchor; b++) {
        int p = net->anchor[b].i;
        if (p < 0 || p >= n) {
            free(par); free(has); free(c);
            return sph_error_set(err, SPH_ERR_ARG, (long)b, "clot: anchor %ld: particle %d not in 0..%d",
                                 (long)b, p, n - 1);
        }
        k = par[p];
        if (fabs(net->anchor[b].x[0] - d.x_step) <= d.dx * (1 + 1e-9)) has[k] = 2; /* at the step face */
        else if (!has[k]) has[k] = 1;
    }
    /* groups: one root each (bonds join solids only) */
    for (i = 0; i < n; i++) {
        int r = par[i];
        if (!solid[i]) continue;
        out->solid++;
        if (r == i) { out->groups++; if (!has[i]) out->emboli++; }
        if (has[r]) {
            c[i] = 1;
            out->attached++;
            lmax = fmax(lmax, x[i][0] - d.x_step);
            if (d.dom.dim == 2) hmax = fmax(hmax, fabs(x[i][1] - d.wall));
            else rmin = fmin(rmin, sqrt(x[i][1] * x[i][1] + x[i][2] * x[i][2]));
        }
        if (has[r] == 2) {
            out->step++;
            lst = fmax(lst, x[i][0] - d.x_step);
            if (d.dom.dim == 2) hst = fmax(hst, fabs(x[i][1] - d.wall));
            else rst = fmin(rst, sqrt(x[i][1] * x[i][1] + x[i][2] * x[i][2]));
        }
    }
    for (k = 0; k < nm; k++) c[n + k] = c[msrc[k]];
    out->embolised = out->solid - out->attached;
    out->volume = out->attached * d.V;
    out->volume_embolised = out->embolised * d.V;
    if (out->attached > 0) {
        out->length = lmax + 0.5 * d.dx;
        out->height = (d.dom.dim == 2 ? hmax : d.wall - rmin) + 0.5 * d.dx;
    }
    out->volume_step = out->step * d.V;
    if (out->step > 0) {
        out->length_step = lst + 0.5 * d.dx;
        out->height_step = (d.dom.dim == 2 ? hst : d.wall - rst) + 0.5 * d.dx;
    }
    /* exposed area: sum_i V_i |B_i^-1 sum_j V_j (c_j - c_i) grad W_ij| */
    s2 = 2.25 * d.dx * d.dx;
    for (i = 0; i < n && out->attached > 0; i++) {
        double g[3] = {0, 0, 0}, B[3][3] = {{0}}, e[3], gw[3], r2, h2 = 4 * d.dom.h * d.dom.h;
        int64_t a0 = nb_start ? nb_start[i] : 0, a1 = nb_start ? nb_start[i + 1] : nt, a;
        int near = 0, any = 0, p, q;
        for (a = a0; a < a1; a++) {
            int j = nb ? nb[a] : (int)a;
            if (j == i) continue;
            r2 = sph_domain_xij(&d.dom, x[i], x[j], e);
            if (r2 >= h2) continue;
            sph_kernel_grad(e, d.dom.h, d.dom.dim, gw);
            for (p = 0; p < 3; p++)
                for (q = 0; q < 3; q++) B[p][q] -= d.V * e[p] * gw[q];
            if (c[j] == c[i]) continue;
            for (k = 0; k < 3; k++) g[k] += d.V * (c[j] - c[i]) * gw[k];
            any = 1;
            if (c[i] && r2 < s2) near = 1;
        }
        if (any) {
            sph__clot_correct(B, d.dom.dim, g);
            out->area += d.V * sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        }
        out->exposed += near;
    }
    free(par); free(has); free(c);
    return SPH_OK;
}

/* The step face of a 3D mesh: adherence triangles with normal along x and
 * all nodes within tol [m] of x = x0; retagged `region` if region >= 0.
 * Returns their count (>= 0) or SPH_ERR_ARG; *area [m^2] (may be NULL). */
static inline int sph_clot_step_face(sph_mesh *m, double x0, double tol, int region,
                                     double *area)
{
    int t, k, cnt = 0;
    double a = 0;
    if (!m || !(tol >= 0) || !isfinite(x0)) return SPH_ERR_ARG;
    for (t = 0; t < m->nt; t++) {
        int on = m->cond[t] == SPH_MESH_ADHERENCE && fabs(m->plane[t][0]) > 1 - 1e-9;
        for (k = 0; k < 3 && on; k++)
            if (!(fabs(m->x[m->tri[t][k]][0] - x0) <= tol)) on = 0;
        if (!on) continue;
        cnt++;
        a += m->area[t];
        if (region >= 0) m->region[t] = region;
    }
    if (area) *area = a;
    return cnt;
}

/* The 2D analogue: adherence segments with normal along x and both nodes
 * within tol [m] of x = x0; *length [m] their total (may be NULL). */
static inline int sph_clot_step_face2d(sph_mesh2d *m, double x0, double tol, int region,
                                       double *length)
{
    int s, cnt = 0;
    double l = 0;
    if (!m || !(tol >= 0) || !isfinite(x0)) return SPH_ERR_ARG;
    for (s = 0; s < m->ns; s++) {
        if (m->cond[s] != SPH_MESH_ADHERENCE || !(fabs(m->line[s][0]) > 1 - 1e-9) ||
            !(fabs(m->x[m->seg[s][0]][0] - x0) <= tol) || !(fabs(m->x[m->seg[s][1]][0] - x0) <= tol))
            continue;
        cnt++;
        l += m->len[s];
        if (region >= 0) m->region[s] = region;
    }
    if (length) *length = l;
    return cnt;
}

/* ------------------------------------------------------------------ */
/* The recirculation behind the step: reattachment                      */

/* Bins of the axial velocity in the wall layer (|y - wall| < band in 2D,
 * R2 - r < band in 3D) along x0 <= x < x0 + nbin w, summed over calls (a
 * time average when called every step or every k steps). */
typedef struct sph_clot_wallflow {
    int nbin;
    double x0, w, band; /* [m] */
    double *sum;        /* [nbin] sum of u_x [m/s] */
    long *cnt;          /* [nbin] samples */
} sph_clot_wallflow;

static inline void sph_clot_wallflow_free(sph_clot_wallflow *f)
{
    free(f->sum); free(f->cnt);
    memset(f, 0, sizeof *f);
}

/* nbin bins of width w [m] from x0 [m]; band [m] the layer's depth (e.g.
 * dx: the first particle layer). SPH_ERR_ARG or SPH_ERR_NOMEM. */
static inline int sph_clot_wallflow_init(sph_clot_wallflow *f, double x0, double w, int nbin,
                                         double band)
{
    memset(f, 0, sizeof *f);
    if (!(w > 0) || nbin < 2 || !(band > 0) || !isfinite(x0)) return SPH_ERR_ARG;
    f->sum = (double *)calloc((size_t)nbin, sizeof *f->sum);
    f->cnt = (long *)calloc((size_t)nbin, sizeof *f->cnt);
    if (!f->sum || !f->cnt) { sph_clot_wallflow_free(f); return SPH_ERR_NOMEM; }
    f->nbin = nbin; f->x0 = x0; f->w = w; f->band = band;
    return SPH_OK;
}

static inline void sph_clot_wallflow_reset(sph_clot_wallflow *f)
{
    memset(f->sum, 0, (size_t)f->nbin * sizeof *f->sum);
    memset(f->cnt, 0, (size_t)f->nbin * sizeof *f->cnt);
}

/* Adds the u_x of the wall-layer particles among the n (desc: dim, wall;
 * 2D the wall y = desc->wall, 3D the cylinder r = desc->wall). */
static inline void sph_clot_wallflow_add(sph_clot_wallflow *f, const sph_clot_desc *desc, int n,
                                         const double (*x)[3], const double (*u)[3])
{
    int i, dim = desc->dom.dim ? desc->dom.dim : 3;
    for (i = 0; i < n; i++) {
        double dw = dim == 2 ? fabs(x[i][1] - desc->wall)
                             : desc->wall - sqrt(x[i][1] * x[i][1] + x[i][2] * x[i][2]);
        double b = floor((x[i][0] - f->x0) / f->w);
        if (!(dw < f->band) || !(b >= 0) || !(b < f->nbin)) continue;
        f->sum[(int)b] += u[i][0];
        f->cnt[(int)b]++;
    }
}

/* Reattachment [m, from x0]: the last change of the bin means from
 * u_x < 0 to u_x >= 0, interpolated linearly between the bin centres (the
 * last sign change of the wall layer's u_x: upstream of it the wall
 * sees backflow, secondary corner eddies included). 0 if the layer has no
 * backflow; nbin w if it still flows back in the last bin with samples. */
static inline double sph_clot_wallflow_reattach(const sph_clot_wallflow *f)
{
    double xr = 0, prev = 0, xp = 0;
    int b, have = 0;
    for (b = 0; b < f->nbin; b++) {
        double m, xc;
        if (!f->cnt[b]) continue;
        m = f->sum[b] / f->cnt[b];
        xc = (b + 0.5) * f->w;
        if (have && prev < 0 && m >= 0) xr = xp + (xc - xp) * (-prev) / (m - prev);
        prev = m; xp = xc; have = 1;
    }
    if (have && prev < 0) xr = f->nbin * f->w;
    return xr;
}

/* ------------------------------------------------------------------ */
/* A run's own measuring: lists of its own, the flow's figures, the stop */

/* sph_clot_measure between two steps, when the solver's lists and mirrors
 * are those of the step before (inflow particles may sit in the mirror
 * rows): the n real particles only (nm = 0; the corrected gradient makes
 * up for most of a wall's missing support, top comment), on lists within
 * 2h of their own (sph_cells.h over the particles' bounding box, built
 * and freed here: O(n) where the brute force is O(n^2)). */
static inline int sph_clot_measure_now(const sph_clot_desc *desc, int n, const double (*x)[3],
                                       const unsigned char *solid, const sph_springs *net,
                                       sph_clot_metrics *out, sph_error *err)
{
    sph_cells_desc cd;
    sph_cells c;
    double h;
    int i, a, st;
    if (!desc || !(desc->dx > 0) || n < 1 || !x)
        return sph_clot_measure(desc, n, 0, x, NULL, solid, net, NULL, NULL, out, err);
    memset(&cd, 0, sizeof cd);
    cd.dim = desc->dom.dim ? desc->dom.dim : 3;
    h = desc->dom.h > 0 ? desc->dom.h : 1.3 * desc->dx;
    cd.radius = 2 * h;
    for (a = 0; a < 3; a++) {
        cd.lo[a] = HUGE_VAL; cd.hi[a] = -HUGE_VAL;
        cd.periodic[a] = desc->dom.period[a] > 0;
    }
    for (i = 0; i < n; i++)
        for (a = 0; a < 3; a++) { cd.lo[a] = fmin(cd.lo[a], x[i][a]); cd.hi[a] = fmax(cd.hi[a], x[i][a]); }
    for (a = 0; a < 3; a++) {
        if (cd.periodic[a]) { cd.lo[a] = 0; cd.hi[a] = desc->dom.period[a]; } /* the solver's box from 0 */
        else { cd.lo[a] -= cd.radius; cd.hi[a] += cd.radius; }
    }
    if (sph_cells_init(&c, &cd) != SPH_OK)
        return sph_error_set(err, SPH_ERR_ARG, -1, "clot: lists: bad box");
    st = sph_cells_build(&c, n, x);
    if (st != SPH_OK) {
        sph_error_set(err, st, c.err.index, "clot: lists: %.200s", c.err.msg);
        sph_cells_free(&c);
        return st;
    }
    st = sph_clot_measure(desc, n, 0, x, NULL, solid, net, c.nb_start, c.nb, out, err);
    sph_cells_free(&c);
    return st;
}

/* The step's flow figures of a run (issue 13's history): the volume flux
 * through the slabs |x - xs[k]| < w/2, w = SPH_CLOT_FLUX_SLAB dx (sum u_x V
 * / w, k = 0, 1: mid inlet pipe and before the outlet) [m^3/s, 2D m^2/s]
 * into flux[2], and the recirculating volume (u_x < 0 past the step face)
 * [m^dim] into *vrec. A slab one spacing wide holds one layer of particles
 * more or less as the disordered layers pass: on the 2D step (10 across
 * the inlet) it read the imposed inflow as 0.61 - 1.33 of itself from one
 * row to the next; 8 spacings average that out (tests/test_clot_stages.c). */
#ifndef SPH_CLOT_FLUX_SLAB
#define SPH_CLOT_FLUX_SLAB 8
#endif
static inline void sph_clot_flow(const sph_clot_desc *desc, int n, const double (*x)[3],
                                 const double (*u)[3], const double *V, const double xs[2],
                                 double flux[2], double *vrec)
{
    const double w = SPH_CLOT_FLUX_SLAB * desc->dx;
    int i, k;
    flux[0] = flux[1] = *vrec = 0;
    for (i = 0; i < n; i++) {
        for (k = 0; k < 2; k++)
            if (fabs(x[i][0] - xs[k]) < 0.5 * w) flux[k] += u[i][0] * V[i] / w;
        if (x[i][0] > desc->x_step && u[i][0] < 0) *vrec += V[i];
    }
}

/* The stop rule (issue 13): the attached length, sampled at times t
 * (every 0.05 s), has changed by less than tol (0.01) of its value over the
 * last window (0.5 s): every sample of [t - window, t] within tol L(t) of
 * L(t) > 0, a sample at or before t - window present, and t >= t_min
 * (3 s). Plain data (no pointers): a run saves it whole in a checkpoint
 * (sph_run_state). The samples of the last SPH_CLOT_STOP_N rows are kept;
 * a window longer than they span is never met. */
#ifndef SPH_CLOT_STOP_N
#define SPH_CLOT_STOP_N 64
#endif
typedef struct sph_clot_stop {
    double window, tol, t_min; /* [s], [-], [s]; 0: 0.5, 0.01, 3 */
    int n;                     /* samples held (the latest last) */
    double t[SPH_CLOT_STOP_N], L[SPH_CLOT_STOP_N]; /* [s], [m] */
    double t_met;              /* [s] the first time the rule held (-1: not yet) */
} sph_clot_stop;

static inline void sph_clot_stop_init(sph_clot_stop *r, double window, double tol, double t_min)
{
    memset(r, 0, sizeof *r);
    r->window = window > 0 ? window : 0.5;
    r->tol = tol > 0 ? tol : 0.01;
    r->t_min = t_min > 0 ? t_min : 3.0;
    r->t_met = -1;
}

/* Adds the sample (t, L) [s, m]; 1 when the rule holds at t (and from
 * then on r.t_met set), else 0. */
static inline int sph_clot_stop_add(sph_clot_stop *r, double t, double L)
{
    int k, full = 0, ok;
    double eps = 1e-9 * (r->window > 0 ? r->window : 1);
    if (r->n == SPH_CLOT_STOP_N) {
        memmove(r->t, r->t + 1, (SPH_CLOT_STOP_N - 1) * sizeof *r->t);
        memmove(r->L, r->L + 1, (SPH_CLOT_STOP_N - 1) * sizeof *r->L);
        r->n--;
    }
    r->t[r->n] = t; r->L[r->n++] = L;
    ok = L > 0 && t >= r->t_min - eps;
    for (k = r->n - 1; k >= 0 && ok; k--) {
        if (r->t[k] < t - r->window - eps) break;
        if (r->t[k] <= t - r->window + eps) full = 1;
        if (!(fabs(r->L[k] - L) < r->tol * L)) ok = 0;
    }
    if (ok && full && r->t_met < 0) r->t_met = t;
    return ok && full;
}

/* A run's clot and flow history in one (issue 13's history.csv): the
 * reattachment's window (wf), the flow's figures, the stop rule and the
 * last metrics. Call sph_clot_watch_step after every step (the wall layer
 * into the bins, the slabs' fluxes into the window's dt-weighted sums),
 * sph_clot_watch_row at a row's time (the recirculating volume now, the
 * fluxes and the reattachment as the window's means, clot metrics by
 * sph_clot_measure_now; the window reset when reset). The fluxes are time
 * means because a step's flux pulses: each inlet layer inserted at once
 * moves the whole incompressible flow (a straight 3D pipe at 8 across:
 * flux / Q 0.75 - 1.26 from step to step, mean 0.990; doc/bfs_clot.md).
 * A checkpoint saves wf.sum, wf.cnt (wf.nbin each) and p (plain data)
 * with sph_run_state. */
typedef struct sph_clot_watch {
    sph_clot_desc desc;
    sph_clot_wallflow wf;
    struct {
        long nsamp;            /* steps in the window */
        double xr;             /* [m] reattachment past the step (last row's) */
        double xs[2], flux[2]; /* [m] the slabs' x, their fluxes (sph_clot_flow) */
        double vrec;           /* [m^dim] recirculating volume */
        sph_clot_stop stop;
    } p;
    sph_clot_metrics cm;       /* the last row's */
    double fsum[2], tsum;      /* [m^3/s s], [s] the window's dt-weighted fluxes, its time (not saved: a
                                  restart's first row averages the steps since the restart) */
} sph_clot_watch;

/* desc: the clot's; bins of dx over len [m] from the step face, band dx;
 * the flux slabs at xs0, xs1 [m]; the stop rule's defaults, t_min [s].
 * SPH_ERR_ARG or SPH_ERR_NOMEM. */
static inline int sph_clot_watch_init(sph_clot_watch *w, const sph_clot_desc *desc, double len, double xs0,
                                      double xs1, double t_min)
{
    memset(w, 0, sizeof *w);
    w->desc = *desc;
    w->p.xs[0] = xs0; w->p.xs[1] = xs1;
    sph_clot_stop_init(&w->p.stop, 0, 0, t_min);
    return sph_clot_wallflow_init(&w->wf, desc->x_step, desc->dx, (int)(len / desc->dx + 0.5), desc->dx);
}

static inline void sph_clot_watch_free(sph_clot_watch *w) { sph_clot_wallflow_free(&w->wf); }

/* After a step of dt [s] (x, u, V [m^3, 2D m^2] the step's end state). */
static inline void sph_clot_watch_step(sph_clot_watch *w, int n, const double (*x)[3], const double (*u)[3],
                                       const double *V, double dt)
{
    double f[2], vr;
    sph_clot_wallflow_add(&w->wf, &w->desc, n, x, u);
    sph_clot_flow(&w->desc, n, x, u, V, w->p.xs, f, &vr);
    w->fsum[0] += f[0] * dt, w->fsum[1] += f[1] * dt, w->tsum += dt;
    w->p.nsamp++;
}

static inline int sph_clot_watch_row(sph_clot_watch *w, int n, const double (*x)[3], const double (*u)[3],
                                     const double *V, const unsigned char *solid, const sph_springs *net,
                                     int reset, sph_error *err)
{
    double f[2];
    sph_clot_flow(&w->desc, n, x, u, V, w->p.xs, f, &w->p.vrec);
    w->p.flux[0] = w->tsum > 0 ? w->fsum[0] / w->tsum : f[0]; /* no step yet: the state's */
    w->p.flux[1] = w->tsum > 0 ? w->fsum[1] / w->tsum : f[1];
    if (w->p.nsamp) w->p.xr = sph_clot_wallflow_reattach(&w->wf);
    if (reset) {
        sph_clot_wallflow_reset(&w->wf);
        w->p.nsamp = 0, w->fsum[0] = w->fsum[1] = w->tsum = 0;
    }
    return sph_clot_measure_now(&w->desc, n, x, solid, net, &w->cm, err);
}

/* history.csv's columns (after t and before the caller's own) and one
 * row of them from the last sph_clot_watch_row; `broken` the bonds broken
 * so far (sph_thrombus th.broken). Returns snprintf's count. */
#define SPH_CLOT_WATCH_HEADER "reattach_m,recirc_volume,flux_in,flux_out,length_m,height_m,volume,area," \
    "solid,anchors,bonds,broken,embolised,step_length_m,step_height_m,step_volume"
static inline int sph_clot_watch_text(const sph_clot_watch *w, long broken, char *buf, size_t len)
{
    return snprintf(buf, len, "%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%ld,%ld,%ld,%d,%.6g,%.6g,%.6g",
                    w->p.xr, w->p.vrec, w->p.flux[0], w->p.flux[1], w->cm.length, w->cm.height, w->cm.volume,
                    w->cm.area,
                    w->cm.solid, (long)w->cm.anchors, (long)w->cm.bonds, broken, w->cm.embolised,
                    w->cm.length_step, w->cm.height_step, w->cm.volume_step);
}

/* The measured band (Yang, Neuberger & Manning 2021, MAGMA, doi 10.1007/s10334-020-00872-2, on the
 * rig of Taylor et al. 2014 at 0.76 l/min after 30 min; MODEL.md section
 * 7): bovine and human blood, mean and spread; and the thesis's result. */
#define SPH_CLOT_BOVINE_LENGTH 18.1e-3 /* [m] +- 1.3e-3 */
#define SPH_CLOT_BOVINE_HEIGHT 2.6e-3  /* [m] +- 0.04e-3 */
#define SPH_CLOT_BOVINE_VOLUME 0.093e-6 /* [m^3] +- 0.007e-6 */
#define SPH_CLOT_HUMAN_LENGTH 13.3e-3  /* [m] +- 0.6e-3 */
#define SPH_CLOT_HUMAN_HEIGHT 2.3e-3   /* [m] +- 0.1e-3 */
#define SPH_CLOT_THESIS_LENGTH 25e-3   /* [m] (10 d), height about 2.5e-3 */

/* The step clot against the band, one text (for a summary line): length
 * and height [mm], volume [cm^3] (2D: the section [mm^2] per unit depth,
 * not comparable with a volume), each with the band's numbers, then the
 * attached solid's length (step clot and solid settled downstream).
 * Returns snprintf's count. */
static inline int sph_clot_band_text(const sph_clot_metrics *m, int dim, char *buf, size_t len)
{
    return snprintf(buf, len, "step clot length %.2f mm (bovine 18.1 +- 1.3, human 13.3 +- 0.6, thesis "
                    "25), height %.2f mm (bovine 2.6 +- 0.04, human 2.3 +- 0.1, thesis 2.5), %s %.4g %s; all "
                    "attached solid to %.2f mm", m->length_step * 1e3, m->height_step * 1e3,
                    dim == 2 ? "section" : "volume", m->volume_step * 1e6,
                    dim == 2 ? "mm^2 (2D, per unit depth)" : "cm^3 (bovine 0.093 +- 0.007, human 0.069 +- "
                    "0.004)", m->length * 1e3);
}

#endif /* SPH_CLOT_H */
