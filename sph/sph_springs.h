/* sph_springs.h - the thrombus as a spring network: bonds between solid
 * particles that survive reordering and open-boundary insertion/removal,
 * fluid-to-solid switching, wall anchors, breaking, the force per unit mass
 * of thesis eq. 4.16, the elastic energy and the explicit stability limit.
 *
 * Needs sph_domain.h (x_ip, periods) and sph_status.h (status codes,
 * sph_error, SPH_OMP) beside it; libc and libm
 * otherwise. Optional OpenMP: every loop over particles gathers (row i
 * writes only particle i), so the results are the same, bit for bit, with
 * any number of threads.
 *
 * Use:
 *     enum { N = 2 };                      // two solid particles, one on a wall
 *     double dx = 1e-4;                    // [m]
 *     double x[N][3] = {{0, 5e-5, 0}, {1e-4, 5e-5, 0}}, m[N] = {1e-9, 1e-9}; // [m], [kg]
 *     double foot[N][3] = {{0, 0, 0}, {1e-4, 0, 0}};  // [m] wall foot points
 *     double c_bp[N] = {1e15, 1e15}, c_bp_star = 1e14; // [PLT/m^3]
 *     double f[N][3] = {{0}}, dt_spring;
 *     unsigned char solid[N] = {0, 0};
 *     int64_t nb_start[N + 1] = {0, 1, 2};  // lists of radius 2h (sph_cells)
 *     int nb[2] = {1, 0}, new_of_old[N] = {1, 0};
 *     const double (*cx)[3] = (const double (*)[3])x;
 *     sph_springs_desc sd = {0};
 *     sd.dx = dx;                          // [m] initial spacing, h = 1.3 dx
 *     sd.k_e = 200.0 / 28.08;              // [Pa] E = 200 Pa (see Calibration)
 *     sd.dom.dim = 2;                      // the flow's sph_domain (periods, dim)
 *     sph_springs net;
 *     if (sph_springs_init(&net, &sd) != SPH_OK) return 1;   // checks the desc
 *     // every step, after the neighbour lists (sph_cells) are built:
 *     sph_springs_switch(N, c_bp, c_bp_star, solid);   // fluid -> solid
 *     sph_springs_bond_new_solids(&net, N, cx, solid, nb_start, nb);
 *     sph_springs_anchor_new(&net, N, cx, solid, (const double (*)[3])foot);
 *     sph_springs_break(&net, N, cx);                  // bonds past l_max
 *     sph_springs_dt_limit(&net, N, cx, m, &dt_spring); // [s] for dt control
 *     if (sph_springs_force(&net, N, cx, m, 1, f) != SPH_OK)  // f += [N/kg]
 *         fprintf(stderr, "%s\n", net.err.msg);
 *     // particles reordered, removed at an outlet or inserted at an inlet:
 *     sph_springs_remap(&net, N, new_of_old);          // -1 = removed
 *     printf("%lld bonds, %lld anchors, dt <= %g s\n", (long long)net.nbond,
 *            (long long)net.nanchor, dt_spring);
 *     sph_springs_free(&net);
 *
 * Model (thesis section 4.3.3, eq. 4.16; MODEL.md section 6):
 *   f_i = (k_e dx / m_i) sum_p (l0_ip - l_ip) xhat_ip,
 *   xhat_ip = (x_i - x_p) / l_ip,  l_ip = |x_i - x_p|,
 *   the sum over the bonds of i (and its wall anchor, whose far end x_p is a
 *   fixed point on the wall). Units: k_e [Pa] times dx [m] is a spring
 *   stiffness k = k_e dx [N/m]; times a length [m] a force [N]; over m_i
 *   [kg] a force per unit mass [N/kg = m/s^2], the body force the caller adds
 *   to the ISPH predictor (thesis ACTION 4). A bond's energy is
 *   0.5 k (l - l0)^2 [J]; -grad_i of the sum is m_i f_i. A stretched bond
 *   (l > l0) pulls i towards p.
 *
 * Rules (thesis 4.3.3, ACTIONS 10 and 11):
 *   - switch: a fluid particle with C_bp > C_bp* becomes solid (for good).
 *   - bonds: every pair of solid particles closer than the bonding radius
 *     (default 2h, strictly less, the sph_cells test) that is not bonded yet
 *     gets a bond; a new solid thus bonds to its solid neighbours within 2h
 *     and to none beyond, and old solids gain bonds to new neighbours (also
 *     a broken pair that comes back within 2h, as the thesis's list update).
 *   - anchors: a solid particle closer than anchor_dist (default dx/2) to
 *     its wall foot point (given by the caller, e.g. from sph_mirror.h) is
 *     bonded to that point; at most one anchor per particle.
 *   - breaking: a bond or anchor longer than l_max (default 1.1 * 2h) is
 *     removed (dissolution, embolisation); groups may drift away.
 *
 * Rest length (desc.rest):
 *   SPH_SPRINGS_REST_DISTANCE (the default) l0 = the distance at bonding.
 *   SPH_SPRINGS_REST_FIXED  l0 = desc.l0 for every bond (0: dx sqrt 2, the
 *     thesis's).
 *   Why the default is the distance: a new bond carries no force, so the
 *   switch injects no energy (the fixed rule puts 0.18 k dx^2 into every
 *   new bond of a jittered lattice) and the clot has no residual stress.
 *   With l0 = dx sqrt 2 on a lattice bonded within 2h = 2.6 dx the bonds at
 *   dx are compressed (push) and those at dx sqrt 3, 2 dx, dx sqrt 5,
 *   dx sqrt 6 stretched (pull); the pull wins: the unstrained lattice is
 *   under an isotropic tension of 19.0 k_e, a free block shrinks, one held
 *   at its length narrows to 0.58 of its width while the grips pull with
 *   11.6 k_e, and its modulus is that of the deformed lattice (40.0 k_e
 *   instead of 28.1: the bonds of the narrowed block lie closer to the
 *   axis). In a flow the PPE resists that pull; a torn-off group collapses.
 *   dx sqrt 2 is the mean bond length only for bonds within 2 dx (26
 *   neighbours, mean 1.4165 dx): the thesis's rule is nearly stress-free
 *   at h = dx and strongly pre-stressed at the h = 1.3 dx used here.
 *   Anchors take the distance at anchoring (desc.anchor_rest = 0) whatever
 *   the bond rule: dx sqrt 2 from a particle closer than dx / 2 would kick
 *   every anchored particle off the wall.
 *
 * Calibration, E / k_e (thesis: a bonded cube in tension, E / k_e = 6.31):
 *   Stress-free bonds of the lattice of spacing dx bonded within R: an
 *   affine strain is exact in the bulk of a Bravais lattice, so the cubic
 *   elastic constants follow from the bond sum, C11 = (k_e / 2) sum_p
 *   s_x^4 / s^2, C12 = C44 = (k_e / 2) sum_p s_x^2 s_y^2 / s^2 (s = bond /
 *   dx, over the neighbours of one site), and uniaxial tension along a cube
 *   axis with free lateral faces gives E = 1 / S11 = (C11 - C12)(C11 +
 *   2 C12) / (C11 + C12):
 *       h / dx              bonds   E / k_e stress-free   l0 = dx sqrt 2
 *       1.0 (R = 2 dx excl.)  26        2.70                 3.49
 *       1.05 - 1.11           32        7.31                 8.00
 *       1.3 - 1.41 (default)  80       28.08                39.97
 *       1.5                   92       33.54                53.38
 *   (the last column: the tangent modulus of the lattice held at its length
 *   with the lateral stretch relaxed). A finite cube is softer, its surface
 *   particles lacking bonds; tests/test_springs.c measures N^3 cubes at
 *   h = 1.3 dx (faces held in x only, lateral faces free, FIRE to
 *   equilibrium): stress-free 16.06, 18.66, 20.31 at N = 6, 8, 10
 *   (extrapolated 27.7, 28.07 from N = 12, 16, 20), l0 = dx sqrt 2 24.23,
 *   27.81, 30.07 (extrapolated 40.0). The thesis does not state its h / dx;
 *   6.31 is what a small stress-free cube bonded to 2 dx gives (6.21 at
 *   N = 8, 6.44 at N = 10, h = 1.05 dx). For a clot with E given, take the
 *   bulk value: k_e = E / 28.08 at h = 1.3 dx.
 *
 * Stability (sph_springs_dt_limit):
 *   Linearised about x, M u'' = -K u with the 3 x 3 block of a bond
 *   H = k n n^T + t (I - n n^T), t = k (1 - l0 / l) (axial stiffness and
 *   the geometric stiffness of the tension). Velocity Verlet, leapfrog and
 *   the symplectic Euler of the ISPH step (velocity first, then position)
 *   are stable for dt < 2 / omega_max, omega_max^2 = lambda_max(M^-1/2 K
 *   M^-1/2). With K_ii = sum_p H_p and K_ip = -H_p, Gershgorin bounds it
 *   two ways, and the smaller is used:
 *     scalar rows  max_(i,a) sum_p rowabs_a(H_p) (1 / m_i + 1 / sqrt(m_i m_p))
 *     blocks       max_i     sum_p max(k, |t_p|) (1 / m_i + 1 / sqrt(m_i m_p))
 *   (rowabs_a(H) = sum_b |H_ab|; anchors have the 1 / m_i term only;
 *   Feingold & Varga for the blocks). The function returns 2 / sqrt(bound)
 *   <= 2 / omega_max: guaranteed for the linearised network at x. For
 *   stress-free bonds and equal masses the block bound is 2 k N_max / m,
 *   so dt >= sqrt(2 m / (k N_max)) (N_max the most bonds on a particle):
 *   0.158 sqrt(m / k) for the 80 bonds of the bulk at h = 1.3 dx, the
 *   MODEL's "~0.2 sqrt(m / k)". Measured (tests/test_springs.c, a 4^3
 *   cluster, masses +-20%, anchored): the bound is 0.55 of the exact
 *   critical dt (Lanczos), 0.60 on the pre-stressed lattice; velocity
 *   Verlet diverges at 0.998 of the exact value. The caller takes a safety
 *   factor for the nonlinearity and the other forces.
 *
 * Conventions:
 *   - Positions are rows of double[3]; 2D runs with z = 0 work unchanged.
 *     x_ip = x_i - x_p; on a periodic axis (desc.dom.period) the nearest image,
 *     positions wrapped into one period (sph_cells_wrap).
 *   - Bonds: net.bond[0 .. net.nbond) of {i < j, rest}, caller particle
 *     indices, kept in (i, j) order (a canonical order: the same network
 *     gives the same arrays, whatever the history). Anchors:
 *     net.anchor[0 .. net.nanchor) of {i, x (wall point), rest}; a caller
 *     with moving walls may move anchor[a].x.
 *   - Neighbour lists are CSR (nb_start[n + 1], nb) as sph_cells.h builds
 *     them, symmetric (j in row i iff i in row j); indices >= n (mirror
 *     particles) are ignored.
 *   - Per-particle rows (CSR of the anchor and the bond partners in
 *     increasing order) are rebuilt by the functions that need them when
 *     the bonds changed or n differs: the force is a gather, and the
 *     "bonded already?" test a binary search.
 *   - Functions that count return the count (>= 0) or a negative status;
 *     the others return a status. SPH_ERR_ARG: bad desc, pointer, index or
 *     n; SPH_ERR_NAN: a non-finite position, mass, or C_bp (net.err.index
 *     names the particle, net.err.msg in one line); SPH_ERR_NOMEM: an allocation failed.
 *   - C does not convert double (*)[3] to const double (*)[3] by itself:
 *     callers cast, e.g. (const double (*)[3])x.
 *
 * Memory: the network owns its bond, anchor, row and work arrays and grows
 * them as needed (reused, never shrunk); sph_springs_free() releases them.
 *
 * Cost (bench/bench_springs.c, 27000 particles, 80 bonds each): the force
 * 490 ns per particle on one thread, 1.4x a serial scatter over the bond
 * list (which evaluates each bond once but cannot be threaded without
 * atomics); a row rebuild ~700 ns, a bonding pass that finds nothing new
 * ~800 ns per particle.
 *
 * Configuration macros:
 *   SPH_SPRINGS_PAR_MIN  fewest particles for which the loops run in
 *                        parallel (default 4096): a force call on a small
 *                        clot is a few microseconds of work, less than a
 *                        fork/join (on a loaded machine, far less).
 *
 * References: thesis section 4.3.3, eq. 4.16 (force), ACTIONS 3, 4, 10, 11;
 * l_max = 1.1 kh (section 4.4); Monteleone et al. (the spring calibration
 * the thesis follows); Tosenberger et al. (2016) J. Math. Biol. 72:649
 * (breaking); Gershgorin (1931), Feingold & Varga (1962) Pacific J. Math.
 * 12:1241 (block discs); Bitzek et al. (2006) Phys. Rev. Lett. 97:170201
 * (FIRE, used by the test's equilibrium solves).
 *
 * History: 2026-12 first version; 2026-12 periods and dim from desc.dom (a
 * sph_domain, was desc.period), x_ip from sph_domain_xij, errors in
 * net.err (was net.err_index).
 */
#ifndef SPH_SPRINGS_H
#define SPH_SPRINGS_H

#ifndef SPH_DOMAIN_H
#include "sph_domain.h"
#endif
#ifndef SPH_DOMAIN_H
#error "sph_springs.h needs sph_domain.h and sph_status.h (copy them beside this header)"
#endif

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef SPH_SPRINGS_PAR_MIN
#define SPH_SPRINGS_PAR_MIN 4096
#endif

enum {
    SPH_SPRINGS_REST_DISTANCE = 0, /* l0 = distance at bonding (default) */
    SPH_SPRINGS_REST_FIXED = 1     /* l0 = desc.l0 (0: dx sqrt 2, thesis) */
};

/* Settings; zero means the documented default. */
typedef struct sph_springs_desc {
    double dx;          /* [m] initial particle spacing; must be > 0 */
    double k_e;         /* [Pa] spring modulus, stiffness k = k_e dx; > 0 */
    double h;           /* [m] smoothing length (0: dom.h, or 1.3 dx) */
    double radius;      /* [m] bonding radius, pairs strictly closer (0: 2h) */
    double l_max;       /* [m] break length (0: 1.1 radius); > radius */
    int rest;           /* SPH_SPRINGS_REST_DISTANCE (0) or _FIXED */
    double l0;          /* [m] rest length of REST_FIXED (0: dx sqrt 2) */
    double anchor_dist; /* [m] anchoring distance to the wall (0: dx / 2) */
    double anchor_rest; /* [m] anchor rest length (0: distance at anchoring) */
    sph_domain dom;     /* the flow's domain: dim (0: 3) and periods [m]
                           (0: not periodic; nonzero ones must exceed
                           2 l_max); its h stands in for h when h is 0,
                           its eta2 is not used */
} sph_springs_desc;

/* A bond between particles i < j with rest length rest [m]. */
typedef struct sph_springs_bond {
    int i, j;
    double rest;
} sph_springs_bond;

/* An anchor: particle i tied to the wall point x [m], rest length [m]. */
typedef struct sph_springs_anchor {
    int i;
    double x[3];
    double rest;
} sph_springs_anchor;

typedef struct sph_springs {
    sph_springs_desc d;   /* resolved settings (read only) */
    double k;             /* [N/m] k_e dx */
    /* Bonds, kept sorted by (i, j) when rows are built (a canonical order:
     * the same network gives the same arrays whatever its history). */
    int64_t nbond, cap_bond;
    sph_springs_bond *bond;
    int sorted;           /* bond[] is in (i, j) order */
    /* Anchors, at most one per particle, in the order they were made. */
    int64_t nanchor, cap_anchor;
    sph_springs_anchor *anchor;
    /* Rows: entries row_start[i] .. row_start[i + 1] of particle i, its
     * anchor first (row_other = -1 - anchor index), then its bond partners
     * row_other >= 0 in increasing order, rest lengths row_rest [m]. Valid
     * while !stale and n_rows == n. */
    int n_rows, stale;
    int64_t *row_start;
    int *row_other;
    double *row_rest;
    int64_t cap_row;
    int cap_rows_n;
    /* Work arrays. */
    int64_t *work;
    int cap_work;
    sph_springs_bond *fresh; /* new bonds before they are merged in */
    int64_t cap_fresh;
    sph_error err;        /* last failure (index: the particle, or -1) */
} sph_springs;

/* Checks the desc and resolves its defaults; allocates nothing. Enters with
 * any net, leaves an empty network. */
static inline int sph_springs_init(sph_springs *net, const sph_springs_desc *d)
{
    int a;
    sph_springs_desc *r;
    if (!net) return SPH_ERR_ARG;
    memset(net, 0, sizeof *net);
    sph_error_clear(&net->err);
    net->stale = 1;
    net->sorted = 1;
    if (!d) return sph_error_set(&net->err, SPH_ERR_ARG, -1, "springs: no desc");
    net->d = *d;
    r = &net->d;
    if (!(r->dx > 0) || !isfinite(r->dx) || !(r->k_e > 0) || !isfinite(r->k_e))
        return sph_error_set(&net->err, SPH_ERR_ARG, -1, "springs: bad dx %g m or k_e %g Pa",
                             r->dx, r->k_e);
    if (r->h == 0) r->h = r->dom.h > 0 ? r->dom.h : 1.3 * r->dx;
    if (r->radius == 0) r->radius = 2.0 * r->h;
    if (r->l_max == 0) r->l_max = 1.1 * r->radius;
    if (r->l0 == 0) r->l0 = r->dx * sqrt(2.0);
    if (r->anchor_dist == 0) r->anchor_dist = 0.5 * r->dx;
    if (!(r->h > 0) || !isfinite(r->h) || !(r->radius > 0) || !isfinite(r->radius) ||
        !(r->l_max > r->radius) || !isfinite(r->l_max) || !(r->l0 > 0) ||
        !isfinite(r->l0) || !(r->anchor_dist > 0) || !isfinite(r->anchor_dist) ||
        !(r->anchor_rest >= 0) || !isfinite(r->anchor_rest) ||
        (r->rest != SPH_SPRINGS_REST_DISTANCE && r->rest != SPH_SPRINGS_REST_FIXED))
        return sph_error_set(&net->err, SPH_ERR_ARG, -1,
                             "springs: bad desc (h %g, radius %g, l_max %g, l0 %g, anchor %g / %g m, rest %d)",
                             r->h, r->radius, r->l_max, r->l0, r->anchor_dist, r->anchor_rest,
                             r->rest);
    if (r->dom.h == 0) r->dom.h = r->h; /* x_ij needs only dim and periods */
    if (sph_domain_resolve(&r->dom, &r->dom) != SPH_OK)
        return sph_error_set(&net->err, SPH_ERR_ARG, -1, "springs: bad domain (dim %d)",
                             r->dom.dim);
    for (a = 0; a < 3; a++)
        if (r->dom.period[a] > 0 && !(r->dom.period[a] > 2.0 * r->l_max))
            return sph_error_set(&net->err, SPH_ERR_ARG, -1,
                                 "springs: period %g m of axis %d not above 2 l_max = %g m",
                                 r->dom.period[a], a, 2.0 * r->l_max);
    net->k = r->k_e * r->dx;
    return SPH_OK;
}

/* Releases every array; the settings stay, the network is empty. */
static inline void sph_springs_free(sph_springs *net)
{
    if (!net) return;
    free(net->bond); free(net->anchor);
    free(net->row_start); free(net->row_other); free(net->row_rest);
    free(net->work); free(net->fresh);
    net->bond = NULL; net->anchor = NULL;
    net->row_start = NULL; net->row_other = NULL; net->row_rest = NULL;
    net->work = NULL; net->fresh = NULL;
    net->nbond = net->cap_bond = net->nanchor = net->cap_anchor = 0;
    net->cap_row = 0; net->cap_rows_n = 0; net->cap_work = 0; net->cap_fresh = 0;
    net->n_rows = 0; net->stale = 1; net->sorted = 1;
}

static inline int sph__springs_grow(void **p, size_t bytes)
{
    void *q = realloc(*p, bytes ? bytes : 1);
    if (!q) return SPH_ERR_NOMEM;
    *p = q;
    return SPH_OK;
}

/* Room for at least `need` elements of `size` bytes in *p (capacity *cap);
 * grows by half again. */
static inline int sph__springs_reserve(void **p, int64_t *cap, int64_t need, size_t size)
{
    int64_t c = *cap;
    if (need <= c) return SPH_OK;
    c = need > c + c / 2 ? need : c + c / 2;
    if (sph__springs_grow(p, (size_t)c * size)) return SPH_ERR_NOMEM;
    *cap = c;
    return SPH_OK;
}

static inline int sph__springs_reserve_work(sph_springs *net, int n)
{
    int c = n + 1 + n / 8 + 16; /* headroom: n moves with open boundaries */
    if (n + 1 <= net->cap_work) return SPH_OK;
    if (sph__springs_grow((void **)&net->work, (size_t)c * sizeof *net->work))
        return SPH_ERR_NOMEM;
    net->cap_work = c;
    return SPH_OK;
}

/* x_i - x_p (sph_domain_xij: nearest image, z = 0 in 2D); returns the
 * length l_ip [m]. */
static inline double sph__springs_xip(const sph_domain *dom, const double *xi,
                                      const double *xp, double e[3])
{
    return sqrt(sph_domain_xij(dom, xi, xp, e));
}

static inline int sph__springs_cmp(const void *a, const void *b)
{
    const sph_springs_bond *u = (const sph_springs_bond *)a, *v = (const sph_springs_bond *)b;
    if (u->i != v->i) return u->i < v->i ? -1 : 1;
    return (u->j > v->j) - (u->j < v->j);
}

/* Builds the per-particle rows for particles 0 .. n-1: a counting sort of
 * the bond ends in (i, j) order, which leaves every row's partners in
 * increasing order (row u receives first the bonds (w, u), w < u, in w
 * order, then the bonds (u, v) in v order). Sorts the bonds first if they
 * are not (after sph_springs_add or a remap that permuted). Every bond and
 * anchor index must be < n. Called by the functions that need the rows; a
 * caller who edits net.bond or net.anchor by hand sets net.stale = 1 and
 * net.sorted = 0. */
static inline int sph_springs_rows(sph_springs *net, int n)
{
    int64_t b, a, total, *cnt;
    int i;
    if (!net || n < 0) return SPH_ERR_ARG;
    if (!net->stale && net->n_rows == n) return SPH_OK;
    for (b = 0; b < net->nbond; b++)
        if (net->bond[b].i < 0 || net->bond[b].j >= n || net->bond[b].i >= net->bond[b].j)
            return SPH_ERR_ARG;
    for (a = 0; a < net->nanchor; a++)
        if (net->anchor[a].i < 0 || net->anchor[a].i >= n) return SPH_ERR_ARG;
    if (!net->sorted) {
        qsort(net->bond, (size_t)net->nbond, sizeof *net->bond, sph__springs_cmp);
        net->sorted = 1;
    }
    total = 2 * net->nbond + net->nanchor;
    if (n + 1 > net->cap_rows_n) { /* headroom: a network that grows by a few
                                      bonds a step must not allocate each step */
        int c = n + 1 + n / 8 + 16;
        if (sph__springs_grow((void **)&net->row_start, (size_t)c * sizeof(int64_t)))
            return SPH_ERR_NOMEM;
        net->cap_rows_n = c;
    }
    if (total > net->cap_row) {
        int64_t c = total > net->cap_row + net->cap_row / 2 ? total : net->cap_row + net->cap_row / 2;
        if (sph__springs_grow((void **)&net->row_other, (size_t)c * sizeof(int)) ||
            sph__springs_grow((void **)&net->row_rest, (size_t)c * sizeof(double)))
            return SPH_ERR_NOMEM;
        net->cap_row = c;
    }
    if (sph__springs_reserve_work(net, n)) return SPH_ERR_NOMEM;
    cnt = net->work;
    memset(net->row_start, 0, ((size_t)n + 1) * sizeof(int64_t));
    for (b = 0; b < net->nbond; b++) {
        net->row_start[net->bond[b].i + 1]++;
        net->row_start[net->bond[b].j + 1]++;
    }
    for (a = 0; a < net->nanchor; a++) net->row_start[net->anchor[a].i + 1]++;
    for (i = 0; i < n; i++) net->row_start[i + 1] += net->row_start[i];
    memcpy(cnt, net->row_start, (size_t)n * sizeof(int64_t));
    for (a = 0; a < net->nanchor; a++) {
        int u = net->anchor[a].i;
        net->row_other[cnt[u]] = (int)(-1 - a);
        net->row_rest[cnt[u]++] = net->anchor[a].rest;
    }
    for (b = 0; b < net->nbond; b++) {
        int u = net->bond[b].i, v = net->bond[b].j;
        net->row_other[cnt[u]] = v; net->row_rest[cnt[u]++] = net->bond[b].rest;
        net->row_other[cnt[v]] = u; net->row_rest[cnt[v]++] = net->bond[b].rest;
    }
    net->n_rows = n;
    net->stale = 0;
    return SPH_OK;
}

/* Adds one bond (i, j) with rest length `rest` [m] (>= 0), in either order;
 * the caller makes sure it is not a duplicate. For networks built by hand
 * (tests, other rules); the solid rule is sph_springs_bond_new_solids. */
static inline int sph_springs_add(sph_springs *net, int i, int j, double rest)
{
    sph_springs_bond *b;
    if (!net || i < 0 || j < 0 || i == j || !(rest >= 0) || !isfinite(rest))
        return SPH_ERR_ARG;
    if (sph__springs_reserve((void **)&net->bond, &net->cap_bond, net->nbond + 1,
                             sizeof *net->bond))
        return SPH_ERR_NOMEM;
    b = net->bond + net->nbond;
    b->i = i < j ? i : j;
    b->j = i < j ? j : i;
    b->rest = rest;
    if (net->nbond > 0 && sph__springs_cmp(b - 1, b) > 0) net->sorted = 0;
    net->nbond++;
    net->stale = 1;
    return SPH_OK;
}

/* Fluid-to-solid switch (thesis ACTION 10): solid[i] = 1 where solid[i] was
 * 0 and c_bp[i] > c_bp_star [PLT/m^3, or the caller's unit of C_bp], for
 * i < n. Returns how many switched, or SPH_ERR_ARG / SPH_ERR_NAN (a
 * non-finite c_bp of a fluid particle: nothing is switched). */
static inline int sph_springs_switch(int n, const double *c_bp, double c_bp_star,
                                     unsigned char *solid)
{
    int i, bad = 0, count = 0;
    if (n < 0 || (n > 0 && (!c_bp || !solid)) || !isfinite(c_bp_star)) return SPH_ERR_ARG;
SPH_OMP(omp parallel for schedule(static) reduction(+:bad) if(n >= SPH_SPRINGS_PAR_MIN))
    for (i = 0; i < n; i++)
        if (!solid[i] && !isfinite(c_bp[i])) bad++;
    if (bad) return SPH_ERR_NAN;
SPH_OMP(omp parallel for schedule(static) reduction(+:count) if(n >= SPH_SPRINGS_PAR_MIN))
    for (i = 0; i < n; i++)
        if (!solid[i] && c_bp[i] > c_bp_star) { solid[i] = 1; count++; }
    return count;
}

/* Rest length of a new bond at distance l [m]. */
static inline double sph__springs_rest(const sph_springs *net, double l)
{
    return net->d.rest == SPH_SPRINGS_REST_FIXED ? net->d.l0 : l;
}

/* Is p >= 0 among the bond partners of i? Binary search: a row is its
 * anchor (negative) and then its partners in increasing order. */
static inline int sph__springs_bonded(const sph_springs *net, int i, int p)
{
    int64_t lo = net->row_start[i], hi = net->row_start[i + 1];
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (net->row_other[mid] < p) lo = mid + 1;
        else hi = mid;
    }
    return lo < net->row_start[i + 1] && net->row_other[lo] == p;
}

/* New bonds of solid i (to solid j > i within the radius, not yet bonded):
 * counts them, or writes them to out (sorted by j) when out != NULL. */
static inline int64_t sph__springs_new_row(const sph_springs *net, int n,
                                           const double (*x)[3],
                                           const unsigned char *solid,
                                           const int64_t *nb_start, const int *nb,
                                           int i, sph_springs_bond *out)
{
    int64_t k, cnt = 0, t;
    double e[3];
    for (k = nb_start[i]; k < nb_start[i + 1]; k++) {
        int j = nb[k];
        double l;
        if (j <= i || j >= n || !solid[j]) continue;
        l = sph__springs_xip(&net->d.dom, x[i], x[j], e);
        if (!(l < net->d.radius) || sph__springs_bonded(net, i, j)) continue;
        if (out) { /* insertion by j: rows hold tens of entries */
            for (t = cnt; t > 0 && out[t - 1].j > j; t--) out[t] = out[t - 1];
            out[t].i = i;
            out[t].j = j;
            out[t].rest = sph__springs_rest(net, l);
        }
        cnt++;
    }
    return cnt;
}

/* Bonds every pair of solid particles i, j < n closer than the bonding
 * radius that is not bonded yet (thesis ACTION 10), rest length by the
 * desc's rule. nb_start / nb: symmetric CSR neighbour lists whose radius
 * is at least the bonding radius (sph_cells with radius 2h); entries >= n
 * are skipped. Two passes over the particles (count, then fill at the
 * prefix-sum offsets: no atomics) and a merge into the sorted bond array,
 * so the result does not depend on the threads. Returns the number of new
 * bonds, or a negative status (SPH_ERR_ARG, SPH_ERR_NOMEM). */
static inline int64_t sph_springs_bond_new_solids(sph_springs *net, int n,
                                                  const double (*x)[3],
                                                  const unsigned char *solid,
                                                  const int64_t *nb_start,
                                                  const int *nb)
{
    int i, st;
    int64_t total, *start, a, b, c;
    if (!net || n < 0 || (n > 0 && (!x || !solid || !nb_start || !nb))) return SPH_ERR_ARG;
    if ((st = sph_springs_rows(net, n)) != SPH_OK) return st; /* sorts the bonds */
    if (sph__springs_reserve_work(net, n)) return SPH_ERR_NOMEM;
    start = net->work;
SPH_OMP(omp parallel for schedule(dynamic, 64) if(n >= SPH_SPRINGS_PAR_MIN))
    for (i = 0; i < n; i++)
        start[i + 1] = solid[i] ? sph__springs_new_row(net, n, x, solid, nb_start, nb, i, NULL)
                                : 0;
    start[0] = 0;
    for (i = 0; i < n; i++) start[i + 1] += start[i];
    total = start[n];
    if (total == 0) return 0;
    if (sph__springs_reserve((void **)&net->fresh, &net->cap_fresh, total,
                             sizeof *net->fresh) ||
        sph__springs_reserve((void **)&net->bond, &net->cap_bond, net->nbond + total,
                             sizeof *net->bond))
        return SPH_ERR_NOMEM;
SPH_OMP(omp parallel for schedule(dynamic, 64) if(n >= SPH_SPRINGS_PAR_MIN))
    for (i = 0; i < n; i++)
        if (start[i + 1] > start[i])
            sph__springs_new_row(net, n, x, solid, nb_start, nb, i, net->fresh + start[i]);
    /* fresh[] is in (i, j) order: merge from the back into bond[] */
    a = net->nbond - 1; b = total - 1; c = net->nbond + total - 1;
    while (b >= 0) {
        if (a >= 0 && sph__springs_cmp(net->bond + a, net->fresh + b) > 0)
            net->bond[c--] = net->bond[a--];
        else
            net->bond[c--] = net->fresh[b--];
    }
    net->nbond += total;
    net->stale = 1;
    return total;
}

/* Anchors every solid particle i < n that has no anchor yet and lies closer
 * than anchor_dist to its wall foot point foot[i] [m] (thesis ACTION 11);
 * a row of foot with a non-finite coordinate means no wall nearby. Rest
 * length: desc.anchor_rest, or the distance at anchoring. Returns the number
 * of new anchors or a negative status. */
static inline int64_t sph_springs_anchor_new(sph_springs *net, int n,
                                             const double (*x)[3],
                                             const unsigned char *solid,
                                             const double (*foot)[3])
{
    int i, st;
    int64_t cnt = 0;
    double v[3];
    if (!net || n < 0 || (n > 0 && (!x || !solid || !foot))) return SPH_ERR_ARG;
    if ((st = sph_springs_rows(net, n)) != SPH_OK) return st;
    for (i = 0; i < n; i++) {
        double l;
        sph_springs_anchor *an;
        if (!solid[i] || !isfinite(foot[i][0]) || !isfinite(foot[i][1]) ||
            !isfinite(foot[i][2]))
            continue;
        if (net->row_start[i + 1] > net->row_start[i] && net->row_other[net->row_start[i]] < 0)
            continue; /* anchored already (the anchor leads the row) */
        l = sph__springs_xip(&net->d.dom, x[i], foot[i], v);
        if (!(l < net->d.anchor_dist)) continue;
        if (sph__springs_reserve((void **)&net->anchor, &net->cap_anchor, net->nanchor + 1,
                                 sizeof *net->anchor))
            return SPH_ERR_NOMEM;
        an = net->anchor + net->nanchor++;
        an->i = i;
        memcpy(an->x, foot[i], sizeof an->x);
        an->rest = net->d.anchor_rest > 0 ? net->d.anchor_rest : l;
        cnt++;
    }
    if (cnt) net->stale = 1;
    return cnt;
}


/* The network's bonded groups over particles 0..n-1: root[i] [n] is the
 * smallest index in i's group (a particle without bonds is a group of its
 * own). Union-find with path halving, the larger root under the smaller,
 * so root[i] <= i throughout and one pass in index order flattens it.
 * SPH_ERR_ARG if a bond names a particle outside 0..n-1 (*bad = that
 * bond, if bad is not NULL). */
static inline int sph_springs_groups(const sph_springs *net, int n, int *root, int64_t *bad)
{
    int64_t b;
    int i;
    for (i = 0; i < n; i++) root[i] = i;
    for (b = 0; b < net->nbond; b++) {
        int p = net->bond[b].i, q = net->bond[b].j;
        if (p < 0 || p >= n || q < 0 || q >= n) {
            if (bad) *bad = b;
            return SPH_ERR_ARG;
        }
        while (root[p] != p) p = root[p] = root[root[p]];
        while (root[q] != q) q = root[q] = root[root[q]];
        if (p != q) root[p < q ? q : p] = p < q ? p : q;
    }
    for (i = 0; i < n; i++) root[i] = root[root[i]];
    return SPH_OK;
}

/* Removes every bond and anchor longer than l_max (strictly) at x, keeping
 * the order of the others. n: particles in x (every bond index must be
 * < n). Returns the number removed (bonds + anchors) or a negative status
 * (SPH_ERR_NAN: a bond with a non-finite length, nothing removed). */
static inline int64_t sph_springs_break(sph_springs *net, int n, const double (*x)[3])
{
    int64_t b, a, kept = 0, removed = 0;
    double lmax, e[3];
    if (!net || n < 0 || (n > 0 && !x)) return SPH_ERR_ARG;
    lmax = net->d.l_max;
    for (b = 0; b < net->nbond; b++)
        if (net->bond[b].i < 0 || net->bond[b].j >= n) return SPH_ERR_ARG;
    for (a = 0; a < net->nanchor; a++)
        if (net->anchor[a].i < 0 || net->anchor[a].i >= n) return SPH_ERR_ARG;
    for (b = 0; b < net->nbond; b++) {
        const sph_springs_bond *o = net->bond + b;
        if (!isfinite(sph__springs_xip(&net->d.dom, x[o->i], x[o->j], e))) {
            return sph_error_set(&net->err, SPH_ERR_NAN, o->i,
                                 "springs break: bond %lld (particles %d, %d) has a non-finite length",
                                 (long long)b, o->i, o->j);
        }
    }
    for (b = 0; b < net->nbond; b++) {
        double l = sph__springs_xip(&net->d.dom, x[net->bond[b].i], x[net->bond[b].j], e);
        if (l > lmax) removed++;
        else net->bond[kept++] = net->bond[b];
    }
    net->nbond = kept;
    kept = 0;
    for (a = 0; a < net->nanchor; a++) {
        double l = sph__springs_xip(&net->d.dom, x[net->anchor[a].i], net->anchor[a].x, e);
        if (l > lmax) removed++;
        else net->anchor[kept++] = net->anchor[a];
    }
    net->nanchor = kept;
    if (removed) net->stale = 1;
    return removed;
}

/* Renumbers the particles: new_of_old[i] (i < n_old) is the new index of
 * old particle i, or -1 if it was removed (its bonds and anchor are
 * dropped). Particles inserted later simply have no bonds. new_of_old must
 * be one-to-one on its non-negative values. An order-keeping map (removal
 * with compaction, insertion at the end) keeps the bonds sorted; a
 * permutation leaves them to be sorted at the next row build. */
static inline int sph_springs_remap(sph_springs *net, int n_old, const int *new_of_old)
{
    int64_t b, a, kept = 0;
    if (!net || n_old < 0 || (n_old > 0 && !new_of_old)) return SPH_ERR_ARG;
    for (b = 0; b < net->nbond; b++)
        if (net->bond[b].i < 0 || net->bond[b].j >= n_old) return SPH_ERR_ARG;
    for (a = 0; a < net->nanchor; a++)
        if (net->anchor[a].i < 0 || net->anchor[a].i >= n_old) return SPH_ERR_ARG;
    for (b = 0; b < net->nbond; b++) {
        int u = new_of_old[net->bond[b].i], v = new_of_old[net->bond[b].j];
        sph_springs_bond *o = net->bond + kept;
        if (u < 0 || v < 0 || u == v) continue;
        o->i = u < v ? u : v;
        o->j = u < v ? v : u;
        o->rest = net->bond[b].rest;
        if (kept > 0 && sph__springs_cmp(o - 1, o) > 0) net->sorted = 0;
        kept++;
    }
    net->nbond = kept;
    kept = 0;
    for (a = 0; a < net->nanchor; a++) {
        int u = new_of_old[net->anchor[a].i];
        if (u < 0) continue;
        net->anchor[kept] = net->anchor[a];
        net->anchor[kept++].i = u;
    }
    net->nanchor = kept;
    net->stale = 1;
    return SPH_OK;
}

/* Spring force per unit mass, eq. 4.16, of particles i < n:
 * f_i (=, or += when add) (k / m_i) sum_p (l0 - l_ip) xhat_ip [N/kg].
 * m [kg] at every bonded index (> 0). A bond of length 0 has no direction
 * and contributes nothing. Particles without bonds get 0 (add: untouched).
 * Gather over the rows: thread-count independent, and the two ends of a
 * bond see exactly opposite forces (x_i - x_p = -(x_p - x_i) in floating
 * point). SPH_ERR_NAN when a result is not finite (net.err.index = the first
 * such particle; f is written anyway). */
static inline int sph_springs_force(sph_springs *net, int n, const double (*x)[3],
                                    const double *m, int add, double (*f)[3])
{
    int i, st, bad = n;
    if (!net || n < 0 || (n > 0 && (!x || !m || !f))) return SPH_ERR_ARG;
    if ((st = sph_springs_rows(net, n)) != SPH_OK) return st;
    sph_error_clear(&net->err);
SPH_OMP(omp parallel for schedule(static) reduction(min:bad) if(n >= SPH_SPRINGS_PAR_MIN))
    for (i = 0; i < n; i++) {
        int64_t e;
        double s[3] = {0, 0, 0}, c;
        int a;
        for (e = net->row_start[i]; e < net->row_start[i + 1]; e++) {
            int p = net->row_other[e];
            const double *xp = p >= 0 ? x[p] : net->anchor[-1 - p].x;
            double v[3], l = sph__springs_xip(&net->d.dom, x[i], xp, v), w;
            if (l == 0) continue; /* coincident: no direction (NaN goes on) */
            w = (net->row_rest[e] - l) / l; /* (l0 - l) xhat = w (x_i - x_p) */
            s[0] += w * v[0]; s[1] += w * v[1]; s[2] += w * v[2];
        }
        if (net->row_start[i + 1] == net->row_start[i]) {
            if (!add) f[i][0] = f[i][1] = f[i][2] = 0.0;
            continue;
        }
        c = net->k / m[i];
        for (a = 0; a < 3; a++) {
            if (add) f[i][a] += c * s[a];
            else f[i][a] = c * s[a];
        }
        if (!isfinite(f[i][0] + f[i][1] + f[i][2]) && i < bad) bad = i;
    }
    if (bad < n)
        return sph_error_set(&net->err, SPH_ERR_NAN, bad,
                             "springs force: particle %d has a non-finite force", bad);
    return SPH_OK;
}

/* Elastic energy sum 0.5 k (l - l0)^2 over bonds and anchors [J] at x (a
 * sequential sum in bond order; same with any thread count). Every bond
 * index must be valid in x. Returns -1 for a NULL net. */
static inline double sph_springs_energy(const sph_springs *net, const double (*x)[3])
{
    int64_t b;
    double sum = 0, e[3];
    if (!net) return -1.0;
    for (b = 0; b < net->nbond; b++) {
        double l = sph__springs_xip(&net->d.dom, x[net->bond[b].i], x[net->bond[b].j], e);
        sum += (l - net->bond[b].rest) * (l - net->bond[b].rest);
    }
    for (b = 0; b < net->nanchor; b++) {
        double l = sph__springs_xip(&net->d.dom, x[net->anchor[b].i], net->anchor[b].x, e);
        sum += (l - net->anchor[b].rest) * (l - net->anchor[b].rest);
    }
    return 0.5 * net->k * sum;
}

/* Row sums |H_a.| of the 3 x 3 stiffness block H = k n n^T + t (I - n n^T)
 * of a bond of length l > 0, rest l0, along v (unnormalised, length l), and
 * the block's 2-norm max(k, |t|) (its eigenvalues are k and t, t twice). */
static inline double sph__springs_rowabs(double k, double l0, const double v[3], double l,
                                         double out[3])
{
    double t = k * (1.0 - l0 / l), n[3];
    int a, b;
    for (a = 0; a < 3; a++) n[a] = v[a] / l;
    for (a = 0; a < 3; a++) {
        out[a] = 0;
        for (b = 0; b < 3; b++) out[a] += fabs((k - t) * n[a] * n[b] + (a == b ? t : 0.0));
    }
    return fabs(t) > k ? fabs(t) : k;
}

/* Explicit stability limit of the network at x [s] (see "Stability" at the
 * top): *dt = 2 / sqrt(Lambda), Lambda the smaller of the scalar and the
 * block Gershgorin bounds of lambda_max(M^-1/2 K M^-1/2), so *dt <= the
 * critical dt 2 / omega_max of leapfrog / velocity Verlet / symplectic
 * Euler for the linearised network at x. HUGE_VAL without bonds. m [kg] > 0
 * at every bonded index (else SPH_ERR_NAN, net.err.index = the particle). A
 * bond of length 0 (no direction) counts with k in every direction. */
static inline int sph_springs_dt_limit(sph_springs *net, int n, const double (*x)[3],
                                       const double *m, double *dt)
{
    int i, st, bad = n;
    double lam = 0, lamb = 0;
    if (!net || !dt || n < 0 || (n > 0 && (!x || !m))) return SPH_ERR_ARG;
    *dt = HUGE_VAL;
    if ((st = sph_springs_rows(net, n)) != SPH_OK) return st;
SPH_OMP(omp parallel for schedule(static) reduction(max:lam, lamb) reduction(min:bad) \
        if(n >= SPH_SPRINGS_PAR_MIN))
    for (i = 0; i < n; i++) {
        int64_t e;
        double row[3] = {0, 0, 0}, blk = 0, mi = m[i];
        int a;
        if (net->row_start[i + 1] == net->row_start[i]) continue;
        if (!(mi > 0) || !isfinite(mi)) { if (i < bad) bad = i; continue; }
        for (e = net->row_start[i]; e < net->row_start[i + 1]; e++) {
            int p = net->row_other[e];
            const double *xp = p >= 0 ? x[p] : net->anchor[-1 - p].x;
            double v[3], r[3], l = sph__springs_xip(&net->d.dom, x[i], xp, v), w, nrm;
            if (p >= 0 && !(m[p] > 0 && isfinite(m[p]))) { if (p < bad) bad = p; break; }
            if (!isfinite(l)) { if (i < bad) bad = i; break; }
            w = 1.0 / mi + (p >= 0 ? 1.0 / sqrt(mi * m[p]) : 0.0);
            if (l > 0) nrm = sph__springs_rowabs(net->k, net->row_rest[e], v, l, r);
            else nrm = r[0] = r[1] = r[2] = net->k;
            for (a = 0; a < 3; a++) row[a] += w * r[a];
            blk += w * nrm;
        }
        for (a = 0; a < 3; a++)
            if (row[a] > lam) lam = row[a];
        if (blk > lamb) lamb = blk;
    }
    if (bad < n)
        return sph_error_set(&net->err, SPH_ERR_NAN, bad,
                             "springs dt limit: particle %d has a non-finite position or a mass not > 0",
                             bad);
    if (lamb < lam) lam = lamb;
    if (lam > 0) *dt = 2.0 / sqrt(lam);
    return SPH_OK;
}

#endif /* SPH_SPRINGS_H */
