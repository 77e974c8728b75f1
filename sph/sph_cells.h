/* sph_cells.h - cell-list neighbour search in 2D and 3D, CSR neighbour lists.
 *
 * Needs sph_status.h (status codes) beside it; libc and libm otherwise.
 * Optional OpenMP: the build runs in parallel when compiled with -fopenmp and
 * gives the same lists, in the same order, with or without it.
 *
 * Use:
 *     enum { N = 1000 };                            // particles on a 10^3 lattice
 *     static double x[N][3];                        // [m]
 *     double h = 1.3e-3;                            // [m] smoothing length
 *     int i;
 *     for (i = 0; i < N; i++) {
 *         x[i][0] = (i % 10 + 0.5) * 1e-3; x[i][1] = (i / 10 % 10 + 0.5) * 1e-3;
 *         x[i][2] = (i / 100 + 0.5) * 1e-3;
 *     }
 *     sph_cells_desc d = {0};
 *     d.dim = 3; d.radius = 2.0 * h;                // [m] support radius 2h
 *     d.hi[0] = d.hi[1] = d.hi[2] = 1e-2;           // [m] domain box (lo = 0)
 *     d.periodic[0] = 1;                            // x periodic, period hi-lo
 *     sph_cells c;
 *     if (sph_cells_init(&c, &d) != SPH_OK) return 1;       // checks the desc
 *     int st = sph_cells_build(&c, N, (const double (*)[3])x); // C needs the cast
 *     if (st != SPH_OK) printf("%s\n", c.err.msg);  // names particle c.err.index
 *     for (i = 0; i < c.n; i++)
 *         for (int64_t k = c.nb_start[i]; k < c.nb_start[i + 1]; k++) {
 *             int j = c.nb[k];                      // |x_i - x_j| < radius, j != i
 *             (void)j;
 *         }
 *     // particles move: sph_cells_build again (memory is reused)
 *     sph_cells_free(&c);
 *
 * Conventions:
 *   - Positions are rows of double[3]; in 2D only x and y are read.
 *   - A pair (i, j) is listed in row i when |x_i - x_j| < radius strictly,
 *     j != i; every pair appears in both rows. Coincident particles (j != i
 *     at distance 0) are neighbours. On a periodic axis the distance is taken
 *     to the nearest image, which is unique because the period must exceed
 *     2 * radius; the caller's x is never modified.
 *   - Domain: lo <= x <= hi on a closed axis, lo <= x < hi on a periodic
 *     axis (sph_cells_wrap() brings coordinates into that range).
 *   - Rows are indexed by the caller's particle index; within a row the
 *     neighbours come in cell order. The order is the same on every build
 *     of the same input, whatever the number of threads.
 *
 * Memory: sph_cells_build() allocates and owns every array in sph_cells
 * (grid, permutation, sorted coordinates, the lists, the passes' per-thread
 * candidate buffers, the hit words: ceil(m / 64) words a particle, m the
 * candidates of its 3^dim cells, 81 bytes a particle in the pipe tracer's
 * first step against the lists' 204) and grows them only when n, the pair
 * count, the words or the fullest cell outgrows them (with headroom: 1/8
 * for n, the pairs and the words), so a rebuild after particles moved
 * allocates nothing (tests/test_alloc.c: none in a step after the first).
 * sph_cells_free() releases them all.
 * The arrays stay valid until the next build or free.
 *
 * Algorithm: cells of side >= radius; particles are counting-sorted by cell
 * (stable) and their coordinates copied into cell order. For each cell the
 * candidates of its 3^dim neighbour cells are gathered once into a small
 * contiguous buffer (periodic images shifted there), shared by the ~18
 * particles of the cell. Each particle tests them all in a loop the
 * compiler vectorises, producing one hit byte per candidate; the bytes are
 * packed 64 to a word and the row is written by walking the set bits, so
 * the ~85% of candidates that miss cost almost nothing and no branch
 * depends on a distance. Two passes (count, then fill) write the lists
 * straight into their CSR place with no atomics; the count pass keeps the
 * words (one bit per candidate, c.bits), so the fill pass tests no
 * distance again.
 *
 * Locality: sph_cells_permute() reorders any per-particle array into cell
 * order (the permutation of the last build). Reordering the particle arrays
 * every few steps keeps neighbours close in memory for all operators.
 *
 * Errors (the status, with details in c.err, a sph_error: err.index the
 * particle, err.msg one line naming it; and the count in c.err_count):
 *   SPH_ERR_ARG      bad desc (dim, radius, box, period <= 2 radius), n < 0,
 *                    or a grid of more than SPH_CELLS_MAX_CELLS cells
 *   SPH_ERR_NAN      a coordinate is NaN or infinite (err.index = particle)
 *   SPH_ERR_DOMAIN   a particle lies outside the box (err.index = particle)
 *   SPH_ERR_CAPACITY a particle has more than max_neighbours neighbours
 *                    (err.index = the first such particle, err_count = its
 *                    count) or the total exceeds INT64 range; no list is
 *                    truncated: the lists are left empty (nb_start all 0)
 *   SPH_ERR_NOMEM    an allocation failed
 *   n = 0 is valid and gives empty lists.
 *
 * Configuration macros:
 *   SPH_CELLS_MAX_CELLS      grid size cap (default 1 << 26 cells)
 *   SPH_CELLS_DEFAULT_CAP    default max_neighbours (default 512)
 *
 * History: 2026-12 first version; 2026-12 errors in c.err, a sph_error (was
 * c.err_index), with the count kept in c.err_count; 2026-12 the passes'
 * buffers kept between builds, n's arrays with headroom (a build no
 * longer allocates); 2026-12 sph_cells_build_rows: lists for the first
 * rows only (the solver's mirrors are neighbours, never rows); 2026-12 the
 * count pass's hit words kept for the fill pass (c.bits), the same lists.
 */
#ifndef SPH_CELLS_H
#define SPH_CELLS_H

#ifndef SPH_STATUS_H
#include "sph_status.h"
#endif
#ifndef SPH_STATUS_H
#error "sph_cells.h needs sph_status.h (copy it beside this header)"
#endif

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#ifndef SPH_CELLS_MAX_CELLS
#define SPH_CELLS_MAX_CELLS (1L << 26)
#endif
#ifndef SPH_CELLS_DEFAULT_CAP
#define SPH_CELLS_DEFAULT_CAP 512
#endif


/* Settings; zero means the documented default. */
typedef struct sph_cells_desc {
    int dim;             /* 2 or 3 (0: 3) */
    double radius;       /* [m] search radius, usually 2h; must be > 0 */
    double lo[3], hi[3]; /* [m] domain box; in 2D lo[2], hi[2] are ignored */
    int periodic[3];     /* nonzero: the axis is periodic with period hi - lo */
    int max_neighbours;  /* cap per particle (0: SPH_CELLS_DEFAULT_CAP) */
} sph_cells_desc;

typedef struct sph_cells {
    /* Results of the last build (read only). */
    int n;                /* particles in the last build */
    int rows;             /* of them listed: rows [rows, n) are empty
                             (sph_cells_build_rows; sph_cells_build: n) */
    int64_t *nb_start;    /* [n + 1] row offsets into nb */
    int *nb;              /* [nb_start[n]] neighbour indices */
    int *order;           /* [n] order[k] = particle at cell-order position k */
    int *cell_start;      /* [ncell + 1] first position of each cell */
    sph_error err;        /* the last error (index: the particle, or -1) */
    int err_count;        /* its neighbour count (SPH_ERR_CAPACITY) */
    /* Grid (set by sph_cells_init). */
    int dim, max_nb, ncell;
    int nc[3], periodic[3];
    double radius, r2;
    double lo[3], hi[3], len[3], cs[3], inv_cs[3]; /* [m], [m], [m], [m], [1/m] */
    /* Work arrays and their capacities. */
    int *pcell;           /* [n] cell of each particle */
    double *sxyz;         /* [3n] coordinates in cell order, x then y then z */
    int cap_n;
    int64_t cap_nb;
    int max_in_cell;
    unsigned char *scratch; /* the passes' per-thread candidate buffers */
    size_t cap_scratch;     /* its bytes */
    uint64_t *bits;       /* the count pass's hit words, which the fill pass reads */
    int64_t *boff;        /* [ncell + 1] each cell's first word in bits */
    int64_t cap_bits;
} sph_cells;

/* Checks the desc and sets up the grid; allocates nothing. Enters with any
 * c, leaves c ready for sph_cells_build (lists empty). */
static inline int sph_cells_init(sph_cells *c, const sph_cells_desc *d)
{
    int a;
    long total = 1;
    if (!c) return SPH_ERR_ARG;
    memset(c, 0, sizeof *c);
    sph_error_clear(&c->err);
    if (!d) return sph_error_set(&c->err, SPH_ERR_ARG, -1, "cells: no desc");
    c->dim = d->dim ? d->dim : 3;
    c->max_nb = d->max_neighbours ? d->max_neighbours : SPH_CELLS_DEFAULT_CAP;
    c->radius = d->radius;
    c->r2 = d->radius * d->radius;
    if ((c->dim != 2 && c->dim != 3) || !(d->radius > 0) || !isfinite(d->radius) ||
        c->max_nb < 0)
        return sph_error_set(&c->err, SPH_ERR_ARG, -1,
                             "cells: bad desc (dim %d, radius %g m, max_neighbours %d)", c->dim,
                             d->radius, c->max_nb);
    for (a = 0; a < 3; a++) {
        if (a >= c->dim) { /* 2D: one cell layer, z ignored */
            c->nc[a] = 1; c->cs[a] = 1; c->inv_cs[a] = 0; c->len[a] = 0;
            continue;
        }
        c->lo[a] = d->lo[a];
        c->hi[a] = d->hi[a];
        c->len[a] = d->hi[a] - d->lo[a];
        c->periodic[a] = d->periodic[a] != 0;
        if (!isfinite(c->len[a]) || !(c->len[a] > 0))
            return sph_error_set(&c->err, SPH_ERR_ARG, -1, "cells: empty box on axis %d (%g .. %g m)",
                                 a, d->lo[a], d->hi[a]);
        /* Nearest image unique only if the period exceeds 2 radius. */
        if (c->periodic[a] && !(c->len[a] > 2.0 * d->radius))
            return sph_error_set(&c->err, SPH_ERR_ARG, -1,
                                 "cells: period %g m of axis %d not above 2 radius = %g m",
                                 c->len[a], a, 2.0 * d->radius);
        /* Cells a hair wider than the radius, so that a cell index rounded
         * at a cell face still finds every neighbour in the 3^dim block. */
        c->nc[a] = (int)fmin(floor(c->len[a] / (d->radius * (1.0 + 1e-9))), 1e9);
        if (c->nc[a] < 1) c->nc[a] = 1;
        c->cs[a] = c->len[a] / c->nc[a];
        c->inv_cs[a] = 1.0 / c->cs[a];
        total *= c->nc[a];
        if (total > SPH_CELLS_MAX_CELLS)
            return sph_error_set(&c->err, SPH_ERR_ARG, -1,
                                 "cells: more than SPH_CELLS_MAX_CELLS cells (radius %g m)",
                                 d->radius);
    }
    c->ncell = (int)total;
    return SPH_OK;
}

/* Releases every array; c can be built again only after sph_cells_init. */
static inline void sph_cells_free(sph_cells *c)
{
    free(c->nb_start); free(c->nb); free(c->order); free(c->cell_start);
    free(c->pcell); free(c->sxyz); free(c->scratch); free(c->bits); free(c->boff);
    c->nb_start = NULL; c->nb = NULL; c->order = NULL; c->cell_start = NULL;
    c->pcell = NULL; c->sxyz = NULL; c->scratch = NULL; c->bits = NULL; c->boff = NULL;
    c->cap_n = 0; c->cap_nb = 0; c->n = 0; c->cap_scratch = 0; c->cap_bits = 0;
}

/* Wraps the periodic coordinates of n particles into [lo, hi). */
static inline void sph_cells_wrap(const sph_cells *c, int n, double (*x)[3])
{
    int i, a;
    for (i = 0; i < n; i++)
        for (a = 0; a < c->dim; a++) {
            double v;
            if (!c->periodic[a] || !isfinite(x[i][a])) continue;
            v = x[i][a] - c->len[a] * floor((x[i][a] - c->lo[a]) / c->len[a]);
            if (v >= c->hi[a]) v = c->lo[a]; /* rounding at the upper face */
            if (v < c->lo[a]) v = c->lo[a];
            x[i][a] = v;
        }
}

/* out[k] = in[order[k]] for k < n, elem bytes per element (any type).
 * in and out must not overlap. */
static inline void sph_cells_permute(const sph_cells *c, size_t elem,
                                     const void *in, void *out)
{
    const char *src = (const char *)in;
    char *dst = (char *)out;
    int k;
SPH_OMP(omp parallel for schedule(static) if(c->n >= SPH_OMP_MIN))
    for (k = 0; k < c->n; k++)
        memcpy(dst + (size_t)k * elem, src + (size_t)c->order[k] * elem, elem);
}

static inline int sph__cells_grow(void **p, size_t bytes)
{
    void *q = realloc(*p, bytes ? bytes : 1);
    if (!q) return SPH_ERR_NOMEM;
    *p = q;
    return SPH_OK;
}

/* Cell of a particle, or -1 (NaN) / -2 (outside). */
static inline int sph__cells_cell(const sph_cells *c, const double *x)
{
    int a, ci[3] = {0, 0, 0};
    for (a = 0; a < c->dim; a++) {
        double v = x[a];
        if (!isfinite(v)) return -1;
        if (v < c->lo[a] || v > c->hi[a] || (c->periodic[a] && v == c->hi[a])) return -2;
        ci[a] = (int)((v - c->lo[a]) * c->inv_cs[a]);
        if (ci[a] >= c->nc[a]) ci[a] = c->nc[a] - 1;
    }
    return ci[0] + c->nc[0] * (ci[1] + c->nc[1] * ci[2]);
}

/* Gathers the candidates of the 3^dim cells around cell `cell` into
 * (bx, by, bz, bi): coordinates, periodic images shifted, and caller
 * indices (bx NULL: no coordinates; bi NULL: no indices either). Returns
 * their number, and in *self the buffer position of the cell's own first
 * particle. */
static inline int sph__cells_gather(const sph_cells *c, int cell, double *bx,
                                    double *by, double *bz, int *bi, int *self)
{
    int ic[3], jc[3], o[3], a, m = 0, n = c->n, w = c->dim == 3 ? 27 : 9, t;
    const double *sx = c->sxyz, *sy = c->sxyz + n, *sz = c->sxyz + 2 * (size_t)n;
    ic[0] = cell % c->nc[0];
    ic[1] = (cell / c->nc[0]) % c->nc[1];
    ic[2] = cell / (c->nc[0] * c->nc[1]);
    for (t = 0; t < w; t++) { /* offsets in x-fastest order: -1, 0, 1 */
        double sh[3] = {0, 0, 0};
        int k, k0, k1, skip = 0;
        o[0] = t % 3 - 1; o[1] = t / 3 % 3 - 1; o[2] = c->dim == 3 ? t / 9 - 1 : 0;
        for (a = 0; a < 3; a++) {
            jc[a] = ic[a] + o[a];
            if (jc[a] >= 0 && jc[a] < c->nc[a]) continue;
            if (!c->periodic[a]) { skip = 1; break; }
            sh[a] = jc[a] < 0 ? -c->len[a] : c->len[a];
            jc[a] += jc[a] < 0 ? c->nc[a] : -c->nc[a];
        }
        if (skip) continue;
        if (!o[0] && !o[1] && !o[2]) *self = m;
        k = jc[0] + c->nc[0] * (jc[1] + c->nc[1] * jc[2]);
        k0 = c->cell_start[k];
        k1 = c->cell_start[k + 1];
        if (bi) memcpy(bi + m, c->order + k0, (size_t)(k1 - k0) * sizeof(int));
        if (!bx) { m += k1 - k0; continue; }
        for (k = k0; k < k1; k++, m++) {
            bx[m] = sx[k] + sh[0];
            by[m] = sy[k] + sh[1];
            bz[m] = sz[k] + sh[2];
        }
    }
    return m;
}

/* hit[j] = 1 where candidate j lies strictly within the radius of
 * (xi, yi, zi), else 0; candidates m .. up to the next multiple of 64 are 0.
 * One loop the compiler vectorises, called by both passes so they agree
 * bit for bit. */
static inline void sph__cells_hits(int m, double xi, double yi, double zi, double r2,
                                   const double *bx, const double *by,
                                   const double *bz, unsigned char *hit)
{
    int j;
    for (j = 0; j < m; j++) {
        double ex = xi - bx[j], ey = yi - by[j], ez = zi - bz[j];
        hit[j] = ex * ex + ey * ey + ez * ez < r2;
    }
    for (; j & 63; j++) hit[j] = 0;
}

/* Bits of 8 hit bytes: bit t = hit[t]. On little-endian machines one
 * multiply gathers the low bit of each byte into the top byte. */
static inline uint64_t sph__cells_pack8(const unsigned char *hit)
{
    static const union { uint32_t u; unsigned char b[4]; } one = {1};
    uint64_t v;
    int t;
    if (one.b[0]) {
        memcpy(&v, hit, 8);
        return (v * 0x0102040810204080ULL) >> 56;
    }
    for (v = 0, t = 0; t < 8; t++) v |= (uint64_t)hit[t] << t;
    return v;
}

static inline int sph__cells_ctz(uint64_t v) /* v != 0 */
{
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(v);
#else
    int t = 0;
    while (!(v & 1)) { v >>= 1; t++; }
    return t;
#endif
}

/* One pass over all cells. fill = 0: row counts into nb_start[i + 1] and
 * the hits, packed 64 candidates to a word, into c.bits (the words of the
 * particle at cell-order position k of cell q from boff[q] + (k -
 * cell_start[q]) ceil(m_q / 64), m_q the cell's candidates); fill = 1:
 * rows into nb from those words, visiting only the hits (a neighbour
 * costs a few instructions, a miss almost nothing). The fill pass reads
 * the count pass's words instead of testing the distances again: the
 * same rows at one distance test per candidate instead of two
 * (doc/ppe_perf.md section 8). */
static inline int sph__cells_pass(sph_cells *c, int fill)
{
    int status = SPH_OK, n = c->n, nthr = 1;
    size_t cand = (size_t)c->max_in_cell * (c->dim == 3 ? 27 : 9) + 64;
    /* per thread: 3 cand doubles, 2 cand ints, cand bytes, in 64-byte
     * strides; kept between builds (grown by a quarter), so that a step
     * does not allocate */
    size_t stride = (cand * (3 * sizeof(double) + 2 * sizeof(int) + 1) + 63) / 64 * 64;
#ifdef _OPENMP
    nthr = omp_get_max_threads();
#endif
    if (stride * (size_t)nthr > c->cap_scratch) {
        size_t want = stride * (size_t)nthr + stride * (size_t)nthr / 4;
        void *q = realloc(c->scratch, want);
        if (!q) return SPH_ERR_NOMEM;
        c->scratch = (unsigned char *)q;
        c->cap_scratch = want;
    }
    SPH_OMP(omp parallel if(n >= SPH_OMP_MIN))
    {
        int me = 0, cell;
        double *bx;
        int *bi;
        unsigned char *hit;
#ifdef _OPENMP
        me = omp_get_thread_num();
        if (me >= nthr) me = nthr - 1; /* (cannot happen: at most nthr threads) */
#endif
        bx = (double *)(void *)(c->scratch + (size_t)me * stride);
        bi = (int *)(void *)(bx + 3 * cand);
        hit = (unsigned char *)(bi + 2 * cand);
        SPH_OMP(omp for schedule(dynamic, 16))
        for (cell = 0; cell < c->ncell; cell++) {
            int k, m, self = 0, k0 = c->cell_start[cell], k1 = c->cell_start[cell + 1];
            double *by, *bz;
            int *row;
            if (k0 == k1) continue;
            by = bx + cand; bz = by + cand; row = bi + cand;
            m = sph__cells_gather(c, cell, fill ? NULL : bx, by, bz, bi, &self);
            for (k = k0; k < k1; k++) {
                int i = c->order[k], j, cnt = 0, words = (m + 63) / 64;
                uint64_t *wd = c->bits + c->boff[cell] + (int64_t)(k - k0) * words;
                if (i >= c->rows) { /* a candidate only: no row of its own */
                    if (!fill) c->nb_start[i + 1] = 0;
                    continue;
                }
                if (!fill) {
                    sph__cells_hits(m, c->sxyz[k], c->sxyz[n + k], c->sxyz[2 * (size_t)n + k],
                                    c->r2, bx, by, bz, hit);
                    hit[self + (k - k0)] = 0; /* i itself */
                    for (j = 0; j < m; j++) cnt += hit[j];
                    c->nb_start[i + 1] = cnt;
                    for (j = 0; j < m; j += 64) {
                        uint64_t bits = 0;
                        int g;
                        for (g = 0; g < 8; g++) bits |= sph__cells_pack8(hit + j + 8 * g) << (8 * g);
                        wd[j / 64] = bits;
                    }
                    continue;
                }
                for (j = 0; j < words; j++) {
                    uint64_t bits = wd[j];
                    for (; bits; bits &= bits - 1) row[cnt++] = bi[64 * j + sph__cells_ctz(bits)];
                }
                /* Guard: a compiler rounding the two passes differently must
                 * not overrun a row. */
                if (cnt != c->nb_start[i + 1] - c->nb_start[i]) {
                    SPH_OMP(omp critical)
                    status = SPH_ERR_CAPACITY;
                    cnt = 0;
                }
                memcpy(c->nb + c->nb_start[i], row, (size_t)cnt * sizeof(int));
            }
        }
    }
    return status;
}

/* Builds the neighbour lists of the first `rows` of n particles at x:
 * rows i < rows list every particle j < n within the radius, rows
 * [rows, n) are empty (particles that are only neighbours, e.g. mirrors,
 * whose own rows no operator reads: 0.28 of the rows of the step bench's
 * pipe, and the same share of the search). Row i's list is the one
 * sph_cells_build gives, entry for entry. Enters with c from
 * sph_cells_init (or a previous build); leaves the lists, the permutation
 * and the cell starts of this x, or an error status with empty lists. */
static inline int sph_cells_build_rows(sph_cells *c, int n, int rows, const double (*x)[3])
{
    int i, k, bad = -1, badkind = 0, st;
    int64_t total;
    sph_error_clear(&c->err);
    c->err_count = 0;
    c->n = 0;
    if (n < 0 || rows < 0 || rows > n || c->ncell < 1 || (n > 0 && !x))
        return sph_error_set(&c->err, SPH_ERR_ARG, -1, "cells build: n %d < 0, rows %d not in "
                             "0 .. n, no positions or no init", n, rows);
    c->rows = rows;
    /* The arrays grow, with 1/8 headroom for a count that moves (open
     * boundaries), and are kept: a build at most the size of an earlier
     * one allocates nothing. */
    if (!c->cell_start &&
        sph__cells_grow((void **)&c->cell_start, ((size_t)c->ncell + 1) * sizeof(int)))
        return sph_error_set(&c->err, SPH_ERR_NOMEM, -1, "cells build: out of memory");
    if (n > c->cap_n || !c->nb_start) {
        int cap = n + n / 8 + 16;
        if (cap < n) cap = n; /* (int overflow) */
        if (sph__cells_grow((void **)&c->nb_start, ((size_t)cap + 1) * sizeof(int64_t)) ||
            sph__cells_grow((void **)&c->order, (size_t)cap * sizeof(int)) ||
            sph__cells_grow((void **)&c->pcell, (size_t)cap * sizeof(int)) ||
            sph__cells_grow((void **)&c->sxyz, 3 * (size_t)cap * sizeof(double)))
            return sph_error_set(&c->err, SPH_ERR_NOMEM, -1, "cells build: out of memory");
        c->cap_n = cap;
    }
    c->nb_start[0] = 0;
    /* 1. cell of every particle; the first bad particle is reported. */
SPH_OMP(omp parallel for schedule(static) if(n >= SPH_OMP_MIN))
    for (i = 0; i < n; i++) c->pcell[i] = sph__cells_cell(c, x[i]);
    for (i = 0; i < n; i++)
        if (c->pcell[i] < 0) { bad = i; badkind = c->pcell[i]; break; }
    if (bad >= 0) {
        memset(c->nb_start, 0, ((size_t)n + 1) * sizeof(int64_t));
        if (badkind == -1)
            return sph_error_set(&c->err, SPH_ERR_NAN, bad,
                                 "cells build: particle %d has a non-finite coordinate", bad);
        return sph_error_set(&c->err, SPH_ERR_DOMAIN, bad,
                             "cells build: particle %d at (%g, %g, %g) m is outside the box", bad,
                             x[bad][0], x[bad][1], c->dim == 3 ? x[bad][2] : 0.0);
    }
    /* 2. stable counting sort by cell. */
    memset(c->cell_start, 0, ((size_t)c->ncell + 1) * sizeof(int));
    for (i = 0; i < n; i++) c->cell_start[c->pcell[i] + 1]++;
    c->max_in_cell = 0;
    for (k = 0; k < c->ncell; k++) {
        if (c->cell_start[k + 1] > c->max_in_cell) c->max_in_cell = c->cell_start[k + 1];
        c->cell_start[k + 1] += c->cell_start[k];
    }
    for (i = 0; i < n; i++) c->order[c->cell_start[c->pcell[i]]++] = i;
    for (k = c->ncell; k > 0; k--) c->cell_start[k] = c->cell_start[k - 1];
    c->cell_start[0] = 0;
    c->n = n;
    /* 3. coordinates in cell order (2D: z = 0). */
SPH_OMP(omp parallel for schedule(static) if(n >= SPH_OMP_MIN))
    for (k = 0; k < n; k++) {
        const double *p = x[c->order[k]];
        c->sxyz[k] = p[0];
        c->sxyz[n + k] = p[1];
        c->sxyz[2 * (size_t)n + k] = c->dim == 3 ? p[2] : 0.0;
    }
    /* 4. the hit words' place: per cell, its particles times the words of
     * its candidates (grown with 1/8 headroom, as the lists); 5. count,
     * check the cap, prefix sum; 6. fill. */
    if (!c->boff &&
        sph__cells_grow((void **)&c->boff, ((size_t)c->ncell + 1) * sizeof(int64_t)))
        return sph_error_set(&c->err, SPH_ERR_NOMEM, -1, "cells build: out of memory");
    total = 0;
    for (k = 0; k < c->ncell; k++) {
        int np = c->cell_start[k + 1] - c->cell_start[k], self;
        c->boff[k] = total;
        if (np) /* (a gather with no buffers counts the candidates) */
            total += (int64_t)np * ((sph__cells_gather(c, k, NULL, NULL, NULL, NULL, &self) + 63) / 64);
    }
    c->boff[c->ncell] = total;
    if (total > c->cap_bits || !c->bits) {
        int64_t cap = total + total / 8 + 64;
        if (sph__cells_grow((void **)&c->bits, (size_t)cap * sizeof(uint64_t)))
            return sph_error_set(&c->err, SPH_ERR_NOMEM, -1, "cells build: out of memory");
        c->cap_bits = cap;
    }
    st = sph__cells_pass(c, 0);
    if (st != SPH_OK) {
        c->n = 0;
        return sph_error_set(&c->err, st, -1, "cells build: %s", sph_status_str(st));
    }
    total = 0;
    for (i = 0; i < n; i++) {
        int64_t cnt = c->nb_start[i + 1];
        if (cnt > c->max_nb && bad < 0) {
            bad = i;
            c->err_count = (int)cnt;
        }
        total += cnt;
        c->nb_start[i + 1] = total;
    }
    if (bad >= 0 || total > INT64_MAX / 8) {
        memset(c->nb_start, 0, ((size_t)n + 1) * sizeof(int64_t));
        if (bad < 0)
            return sph_error_set(&c->err, SPH_ERR_CAPACITY, -1,
                                 "cells build: %lld neighbour entries in all, too many",
                                 (long long)total);
        return sph_error_set(&c->err, SPH_ERR_CAPACITY, bad,
                             "cells build: particle %d has %d neighbours, more than "
                             "max_neighbours = %d", bad, c->err_count, c->max_nb);
    }
    if (total > c->cap_nb || !c->nb) { /* 1/8 headroom: moving particles
                                          * change the count a little */
        int64_t cap = total + total / 8 + 64;
        if (sph__cells_grow((void **)&c->nb, (size_t)cap * sizeof(int)))
            return sph_error_set(&c->err, SPH_ERR_NOMEM, -1, "cells build: out of memory");
        c->cap_nb = cap;
    }
    st = sph__cells_pass(c, 1);
    if (st != SPH_OK) return sph_error_set(&c->err, st, -1, "cells build: %s", sph_status_str(st));
    return SPH_OK;
}

/* Builds the neighbour lists of n particles at x (every row listed). */
static inline int sph_cells_build(sph_cells *c, int n, const double (*x)[3])
{
    return sph_cells_build_rows(c, n, n, x);
}

#endif /* SPH_CELLS_H */
