/* test_cells.c - neighbour lists against brute force; every error status. */
#include "sph/sph_cells.h"
#include "tests/check.h"
#include <stdlib.h>

static unsigned long long rng_state = 88172645463325252ULL;
static double urand(void) /* xorshift64*, [0, 1) */
{
    rng_state ^= rng_state >> 12; rng_state ^= rng_state << 25; rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Brute force: row i lists every j != i within radius of some periodic image,
 * images formed as x_j + s L like the cell list (same rounding). Returns the
 * number of rows that differ from the sorted cell-list rows. */
static int compare_brute(const sph_cells_desc *d, const sph_cells *c, int n,
                         const double (*x)[3])
{
    int i, j, bad = 0, dim = d->dim ? d->dim : 3;
    int px = d->periodic[0] != 0, py = d->periodic[1] != 0;
    int pz = dim == 3 && d->periodic[2];
    int *row = (int *)malloc((size_t)(n + 1) * sizeof(int));
    int *got = (int *)malloc((size_t)(n + 1) * sizeof(int));
    for (i = 0; i < n; i++) {
        int m = 0, g, k;
        for (j = 0; j < n; j++) {
            int sx, sy, sz, hit = 0;
            if (j == i) continue;
            for (sx = -px; sx <= px; sx++)
                for (sy = -py; sy <= py; sy++)
                    for (sz = -pz; sz <= pz; sz++) {
                        int s[3] = {sx, sy, sz}, a;
                        double d2 = 0;
                        for (a = 0; a < dim; a++) {
                            double e;
                            e = x[i][a] - (x[j][a] + s[a] * (d->hi[a] - d->lo[a]));
                            d2 += e * e;
                        }
                        if (d2 < d->radius * d->radius) hit = 1;
                    }
            if (hit) row[m++] = j;
        }
        g = (int)(c->nb_start[i + 1] - c->nb_start[i]);
        for (k = 0; k < g; k++) got[k] = c->nb[c->nb_start[i] + k];
        qsort(got, (size_t)g, sizeof(int), cmp_int);
        if (g != m || memcmp(got, row, (size_t)m * sizeof(int)) != 0) {
            if (!bad) printf("  row %d: %d neighbours, brute force %d\n", i, g, m);
            bad++;
        }
    }
    free(row); free(got);
    return bad;
}

/* Rebuild in cell order and check the lists are the same sets, renamed. */
static int compare_reordered(const sph_cells_desc *d, sph_cells *c, int n,
                             const double (*x)[3])
{
    double (*y)[3] = malloc((size_t)n * sizeof *y);
    int *old = malloc((size_t)n * sizeof(int)), *inv = malloc((size_t)n * sizeof(int));
    int64_t *start0 = malloc((size_t)(n + 1) * sizeof(int64_t));
    int *nb0, i, bad = 0;
    sph_cells c2;
    memcpy(old, c->order, (size_t)n * sizeof(int));
    memcpy(start0, c->nb_start, (size_t)(n + 1) * sizeof(int64_t));
    nb0 = malloc((size_t)(start0[n] + 1) * sizeof(int));
    memcpy(nb0, c->nb, (size_t)start0[n] * sizeof(int));
    sph_cells_permute(c, sizeof *y, x, y);
    for (i = 0; i < n; i++) inv[old[i]] = i;
    sph_cells_init(&c2, d);
    if (sph_cells_build(&c2, n, (const double (*)[3])y) != SPH_OK) bad = n;
    for (i = 0; i < n && !bad; i++) {
        int o = old[i], g = (int)(c2.nb_start[i + 1] - c2.nb_start[i]);
        int m = (int)(start0[o + 1] - start0[o]), k;
        int *a = malloc((size_t)(m + 1) * sizeof(int)), *b = malloc((size_t)(g + 1) * sizeof(int));
        for (k = 0; k < m; k++) a[k] = inv[nb0[start0[o] + k]];
        for (k = 0; k < g; k++) b[k] = c2.nb[c2.nb_start[i] + k];
        qsort(a, (size_t)m, sizeof(int), cmp_int);
        qsort(b, (size_t)g, sizeof(int), cmp_int);
        if (g != m || memcmp(a, b, (size_t)m * sizeof(int))) bad++;
        free(a); free(b);
    }
    /* The reordered build must visit particles in index order. */
    for (i = 0; i < n && !bad; i++) if (c2.order[i] != i) bad++;
    sph_cells_free(&c2);
    free(y); free(old); free(inv); free(start0); free(nb0);
    return bad;
}

static void random_case(int dim, const int per[3], int n, double radius)
{
    sph_cells_desc d;
    sph_cells c;
    double (*x)[3] = malloc((size_t)n * sizeof *x);
    int i, a, st;
    memset(&d, 0, sizeof d);
    d.dim = dim; d.radius = radius;
    for (a = 0; a < 3; a++) { d.lo[a] = -1.0 + 0.3 * a; d.hi[a] = d.lo[a] + 7.3 - a; d.periodic[a] = per[a]; }
    for (i = 0; i < n; i++)
        for (a = 0; a < 3; a++) x[i][a] = a < dim ? d.lo[a] + urand() * (d.hi[a] - d.lo[a]) : 0.0;
    /* Duplicates and points on the box faces. */
    for (a = 0; a < 3; a++) { x[n - 1][a] = x[0][a]; x[n - 2][a] = x[0][a]; }
    x[n - 3][0] = d.lo[0];
    x[n - 4][1] = per[1] ? d.lo[1] : d.hi[1];
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_OK);
    st = sph_cells_build(&c, n, (const double (*)[3])x);
    CHECK_EQ_INT(st, SPH_OK);
    if (st == SPH_OK) {
        CHECK_EQ_INT(compare_brute(&d, &c, n, (const double (*)[3])x), 0);
        CHECK_EQ_INT(compare_reordered(&d, &c, n, (const double (*)[3])x), 0);
        /* Lists for the first rows only (the solver's fluid rows, its
         * mirrors candidates): those rows entry for entry as the full
         * build's, the others empty. */
        {
            sph_cells r;
            int rows = n / 3, bad = 0;
            int64_t k;
            CHECK_EQ_INT(sph_cells_init(&r, &d), SPH_OK);
            CHECK_EQ_INT(sph_cells_build_rows(&r, n, rows, (const double (*)[3])x), SPH_OK);
            CHECK_EQ_INT(r.rows, rows);
            for (i = 0; i < n; i++) {
                int64_t len = r.nb_start[i + 1] - r.nb_start[i];
                if (i >= rows) { bad += len != 0; continue; }
                if (len != c.nb_start[i + 1] - c.nb_start[i]) { bad++; continue; }
                for (k = 0; k < len; k++)
                    bad += r.nb[r.nb_start[i] + k] != c.nb[c.nb_start[i] + k];
            }
            CHECK_EQ_INT(bad, 0);
            CHECK_EQ_INT(r.nb_start[n], c.nb_start[rows]);
            CHECK_EQ_INT(sph_cells_build_rows(&r, n, n + 1, (const double (*)[3])x), SPH_ERR_ARG);
            sph_cells_free(&r);
        }
        /* Rebuild with the same object after a move (memory reused). */
        for (i = 0; i < n; i++)
            for (a = 0; a < dim; a++) x[i][a] += 0.05 * (urand() - 0.5);
        sph_cells_wrap(&c, n, x);
        for (i = 0; i < n; i++) /* closed axes: clamp back into the box */
            for (a = 0; a < dim; a++)
                if (!per[a]) x[i][a] = fmin(fmax(x[i][a], d.lo[a]), d.hi[a]);
        CHECK_EQ_INT(sph_cells_build(&c, n, (const double (*)[3])x), SPH_OK);
        CHECK_EQ_INT(compare_brute(&d, &c, n, (const double (*)[3])x), 0);
    }
    sph_cells_free(&c);
    free(x);
}

/* Lattice of spacing 0.5 in [0, 6]^dim with radius 2: cells are 3 wide,
 * so many points lie exactly on cell faces and many pairs exactly at the
 * radius (excluded: the test is strict). */
static void lattice_case(int dim, const int per[3])
{
    sph_cells_desc d;
    sph_cells c;
    int m = 12, n = 1, i, a;
    double (*x)[3];
    for (a = 0; a < dim; a++) n *= m + (per[a] ? 0 : 1);
    x = malloc((size_t)n * sizeof *x);
    memset(&d, 0, sizeof d);
    d.dim = dim; d.radius = 2.0;
    for (a = 0; a < 3; a++) { d.lo[a] = 0; d.hi[a] = 6; d.periodic[a] = per[a]; }
    for (i = 0; i < n; i++) {
        int r = i;
        for (a = 0; a < 3; a++) {
            int ma = m + (per[a] ? 0 : 1);
            x[i][a] = a < dim ? 0.5 * (r % ma) : 0.0;
            if (a < dim) r /= ma;
        }
    }
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_OK);
    CHECK_EQ_INT(c.nc[0], 2);
    CHECK_EQ_INT(sph_cells_build(&c, n, (const double (*)[3])x), SPH_OK);
    CHECK_EQ_INT(compare_brute(&d, &c, n, (const double (*)[3])x), 0);
    CHECK_EQ_INT(compare_reordered(&d, &c, n, (const double (*)[3])x), 0);
    /* An interior point has the lattice's count of points with |k| < 4. */
    {
        int expect = 0, p, q, r, mid = -1, got;
        for (p = -4; p <= 4; p++)
            for (q = -4; q <= 4; q++)
                for (r = (dim == 3 ? -4 : 0); r <= (dim == 3 ? 4 : 0); r++)
                    if (p * p + q * q + r * r < 16 && (p || q || r)) expect++;
        for (i = 0; i < n; i++)
            if (x[i][0] == 3 && x[i][1] == 3 && x[i][2] == (dim == 3 ? 3 : 0)) mid = i;
        got = mid >= 0 ? (int)(c.nb_start[mid + 1] - c.nb_start[mid]) : -1;
        CHECK_EQ_INT(got, expect);
    }
    sph_cells_free(&c);
    free(x);
}

static void error_cases(void)
{
    sph_cells_desc d;
    sph_cells c;
    double x[40][3];
    int i;
    memset(&d, 0, sizeof d);
    d.radius = 1; d.hi[0] = d.hi[1] = d.hi[2] = 10;
    /* Bad descs. */
    d.radius = 0; CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    d.radius = -1; CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    d.radius = NAN; CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    d.radius = 1; d.dim = 4; CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    d.dim = 3; d.hi[1] = 0; CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    d.hi[1] = 10; d.periodic[2] = 1; d.radius = 5; /* period 10 = 2 radius */
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    d.periodic[2] = 0; d.radius = 1e-6; /* 1e21 cells */
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_ERR_ARG);
    /* Misuse: no desc, no positions (refused, not a crash). */
    CHECK_EQ_INT(sph_cells_init(&c, NULL), SPH_ERR_ARG);
    CHECK_EQ_INT(sph_cells_init(NULL, &d), SPH_ERR_ARG);
    d.radius = 1;
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_OK);
    CHECK_EQ_INT(sph_cells_build(&c, 4, NULL), SPH_ERR_ARG);
    CHECK(strstr(c.err.msg, "no positions") != NULL);
    /* n = 0 is valid and empty; n < 0 is not. */
    CHECK_EQ_INT(sph_cells_build(&c, 0, (const double (*)[3])x), SPH_OK);
    CHECK_EQ_INT(c.nb_start[0], 0);
    CHECK_EQ_INT(sph_cells_build(&c, -1, (const double (*)[3])x), SPH_ERR_ARG);
    for (i = 0; i < 40; i++) { x[i][0] = 1 + 0.01 * i; x[i][1] = 2; x[i][2] = 3; }
    /* NaN and outside particles: status and index. */
    x[7][1] = NAN;
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_ERR_NAN);
    CHECK_EQ_INT(c.err.index, 7);
    x[7][1] = INFINITY;
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_ERR_NAN);
    x[7][1] = 2; x[9][2] = 10.5;
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_ERR_DOMAIN);
    CHECK_EQ_INT(c.err.index, 9);
    CHECK_EQ_INT(c.nb_start[40], 0);
    x[9][2] = 3;
    /* All 40 in one cell: fine under the default cap... */
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_OK);
    CHECK_EQ_INT(c.nb_start[40], 40 * 39);
    CHECK_EQ_INT(compare_brute(&d, &c, 40, (const double (*)[3])x), 0);
    sph_cells_free(&c);
    /* ...and over a cap of 20: an error, not a truncated list. */
    d.max_neighbours = 20;
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_OK);
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_ERR_CAPACITY);
    CHECK_EQ_INT(c.err.index, 0);
    CHECK_EQ_INT(c.err_count, 39);
    CHECK_EQ_INT(c.nb_start[40], 0);
    /* Periodic axis: x == hi is outside, wrap brings it to lo. */
    sph_cells_free(&c);
    d.max_neighbours = 0; d.periodic[0] = 1;
    CHECK_EQ_INT(sph_cells_init(&c, &d), SPH_OK);
    x[3][0] = 10;
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_ERR_DOMAIN);
    x[3][0] = -0.25; x[4][0] = 23.5;
    sph_cells_wrap(&c, 40, x);
    CHECK_NEAR(x[3][0], 9.75, 1e-12);
    CHECK_NEAR(x[4][0], 3.5, 1e-12);
    CHECK_EQ_INT(sph_cells_build(&c, 40, (const double (*)[3])x), SPH_OK);
    CHECK_EQ_INT(compare_brute(&d, &c, 40, (const double (*)[3])x), 0);
    sph_cells_free(&c);
    CHECK(strcmp(sph_status_str(SPH_ERR_CAPACITY), "count exceeds its cap") == 0);
}

#ifdef _OPENMP
/* The lists must not depend on the number of threads. */
static void thread_independence(void)
{
    sph_cells_desc d;
    sph_cells c1, c2;
    int n = 20000, i, a, same;
    double (*x)[3] = malloc((size_t)n * sizeof *x);
    memset(&d, 0, sizeof d);
    d.radius = 0.6;
    for (a = 0; a < 3; a++) { d.hi[a] = 10; d.periodic[a] = a == 1; }
    for (i = 0; i < n; i++) for (a = 0; a < 3; a++) x[i][a] = 10 * urand();
    sph_cells_init(&c1, &d); sph_cells_init(&c2, &d);
    omp_set_num_threads(1);
    CHECK_EQ_INT(sph_cells_build(&c1, n, (const double (*)[3])x), SPH_OK);
    omp_set_num_threads(2);
    CHECK_EQ_INT(sph_cells_build(&c2, n, (const double (*)[3])x), SPH_OK);
    same = memcmp(c1.nb_start, c2.nb_start, (size_t)(n + 1) * sizeof(int64_t)) == 0 &&
           memcmp(c1.nb, c2.nb, (size_t)c1.nb_start[n] * sizeof(int)) == 0;
    CHECK(same);
    sph_cells_free(&c1); sph_cells_free(&c2);
    free(x);
}
#endif

int main(void)
{
    int per[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                     {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
    int k;
    for (k = 0; k < 8; k++) {
        random_case(3, per[k], 1500, 1.1);
        lattice_case(3, per[k]);
        if (per[k][2] == 0) { random_case(2, per[k], 1500, 0.55); lattice_case(2, per[k]); }
    }
    random_case(3, per[0], 400, 2.5); /* few cells per axis */
    random_case(3, per[7], 400, 2.5);
    error_cases();
#ifdef _OPENMP
    thread_independence();
#endif
    return CHECK_DONE();
}
