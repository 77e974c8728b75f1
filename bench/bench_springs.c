/* bench_springs.c - cost of the spring force of sph/sph_springs.h per
 * particle: the header's gather over per-particle rows against a scatter
 * over the bond list (each bond evaluated once, added to both ends; the
 * usual serial loop, which cannot be threaded without atomics or colouring).
 *
 *   out/build/bench/bench_springs [ns=30] [reps=10]
 *
 * A clot of ns^3 solid particles on a jittered lattice, bonded within
 * 2h = 2.6 dx (about 80 bonds per particle, 40 per particle in the list),
 * displaced by 5% dx so that every bond carries force. Reports ns per
 * particle, the median of reps, at 1 thread and at all threads; ratio =
 * gather / scatter (the gather evaluates every bond twice, so ~2 at one
 * thread is the price of thread-count independence). Also the cost of one
 * row rebuild (after the bonds changed) and of bonding the whole clot.
 */
#include "bench/bench.h" /* first: it sets _POSIX_C_SOURCE */
#include "sph/sph_springs.h"
#include "sph/sph_cells.h"

static void scatter(const sph_springs *net, int n, const double (*x)[3], const double *m,
                    double (*f)[3])
{
    int64_t b;
    int i;
    memset(f, 0, (size_t)n * sizeof *f);
    for (b = 0; b < net->nbond; b++) {
        int u = net->bond[b].i, v = net->bond[b].j;
        double e[3], l, w;
        e[0] = x[u][0] - x[v][0]; e[1] = x[u][1] - x[v][1]; e[2] = x[u][2] - x[v][2];
        l = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        w = net->k * (net->bond[b].rest - l) / l;
        f[u][0] += w * e[0]; f[u][1] += w * e[1]; f[u][2] += w * e[2];
        f[v][0] -= w * e[0]; f[v][1] -= w * e[1]; f[v][2] -= w * e[2];
    }
    for (i = 0; i < n; i++) {
        double c = 1.0 / m[i];
        f[i][0] *= c; f[i][1] *= c; f[i][2] *= c;
    }
}

int main(int argc, char **argv)
{
    int ns = (int)bench_arg_l(argc, argv, "ns", 30);
    int reps = (int)bench_arg_l(argc, argv, "reps", 10), n, i, j, k, c = 0, tc, nt[2];
    int maxt = bench_threads();
    double dx = 1e-3, (*x)[3], (*f)[3], (*g)[3], *m, t[64], t0, hi, diff = 0, scale = 0;
    unsigned char *solid;
    uint64_t s = 88172645463325252ULL;
    sph_springs_desc sd;
    sph_springs net;
    sph_cells_desc cd;
    sph_cells cl;
    if (ns < 4 || ns > 200 || reps < 1) {
        fprintf(stderr, "bench_springs: ns in [4, 200], reps >= 1\n");
        return 1;
    }
    if (reps > 64) reps = 64;
    n = ns * ns * ns;
    x = malloc((size_t)n * sizeof *x);
    f = malloc((size_t)n * sizeof *f);
    g = malloc((size_t)n * sizeof *g);
    m = malloc((size_t)n * sizeof *m);
    solid = malloc((size_t)n);
    if (!x || !f || !g || !m || !solid) {
        fprintf(stderr, "bench_springs: out of memory\n");
        return 1;
    }
    for (k = 0; k < ns; k++)
        for (j = 0; j < ns; j++)
            for (i = 0; i < ns; i++, c++) {
                int a;
                x[c][0] = i * dx; x[c][1] = j * dx; x[c][2] = k * dx;
                for (a = 0; a < 3; a++) {
                    s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                    x[c][a] += 0.1 * dx * ((double)(s >> 11) / 9007199254740992.0 - 0.5);
                }
                m[c] = 1060 * dx * dx * dx;
                solid[c] = 1;
            }
    memset(&sd, 0, sizeof sd);
    sd.dx = dx; sd.k_e = 7.12;
    sph_springs_init(&net, &sd);
    memset(&cd, 0, sizeof cd);
    hi = ns * dx;
    cd.radius = net.d.radius;
    cd.lo[0] = cd.lo[1] = cd.lo[2] = -dx;
    cd.hi[0] = cd.hi[1] = cd.hi[2] = hi;
    if (sph_cells_init(&cl, &cd) != SPH_OK ||
        sph_cells_build(&cl, n, (const double (*)[3])x) != SPH_OK) {
        fprintf(stderr, "bench_springs: neighbour search failed\n");
        return 1;
    }
    t0 = bench_now();
    sph_springs_bond_new_solids(&net, n, (const double (*)[3])x, solid, cl.nb_start, cl.nb);
    t[0] = bench_now() - t0;
    printf("spring force, %d particles, %ld bonds, median of %d\n", n, (long)net.nbond, reps);
    bench_header();
    bench_row("springs", "bond whole clot", n, maxt, "ns/particle", 1e9 * t[0] / n, "ns", 0.0);
    /* the per-step call once the clot is bonded: every candidate is found
     * bonded already (binary search in its row) */
    for (k = -1; k < reps; k++) {
        t0 = bench_now();
        if (sph_springs_bond_new_solids(&net, n, (const double (*)[3])x, solid, cl.nb_start,
                                        cl.nb) != 0)
            return 1;
        if (k >= 0) t[k] = bench_now() - t0;
    }
    bench_row("springs", "bond again (none new)", n, maxt, "ns/particle",
              1e9 * bench_median(t, reps) / n, "ns", 0.0);
    for (c = 0; c < n; c++)
        for (k = 0; k < 3; k++)
            x[c][k] += 0.05 * dx * (double)((c * 7 + k * 3) % 11 - 5) / 5.0;
    for (k = 0; k < reps; k++) {
        net.stale = 1;
        t0 = bench_now();
        sph_springs_rows(&net, n);
        t[k] = bench_now() - t0;
    }
    bench_row("springs", "row rebuild", n, 1, "ns/particle", 1e9 * bench_median(t, reps) / n,
              "ns", 0.0);
    /* same forces both ways (to rounding) */
    sph_springs_force(&net, n, (const double (*)[3])x, m, 0, f);
    scatter(&net, n, (const double (*)[3])x, m, g);
    for (c = 0; c < n; c++)
        for (k = 0; k < 3; k++) {
            if (fabs(f[c][k] - g[c][k]) > diff) diff = fabs(f[c][k] - g[c][k]);
            if (fabs(g[c][k]) > scale) scale = fabs(g[c][k]);
        }
    if (diff > 1e-12 * scale) {
        fprintf(stderr, "bench_springs: gather and scatter differ by %g of %g\n", diff, scale);
        return 1;
    }
    for (k = -1; k < reps; k++) {
        t0 = bench_now();
        scatter(&net, n, (const double (*)[3])x, m, g);
        if (k >= 0) t[k] = bench_now() - t0;
    }
    {
        double tsc = 1e9 * bench_median(t, reps) / n;
        bench_row("springs", "scatter (bond list)", n, 1, "ns/particle", tsc, "ns", 0.0);
        nt[0] = 1;
        nt[1] = maxt;
        for (tc = 0; tc < (maxt > 1 ? 2 : 1); tc++) {
            bench_set_threads(nt[tc]);
            for (k = -1; k < reps; k++) {
                t0 = bench_now();
                sph_springs_force(&net, n, (const double (*)[3])x, m, 0, f);
                if (k >= 0) t[k] = bench_now() - t0;
            }
            bench_row("springs", "gather (header)", n, nt[tc], "ns/particle",
                      1e9 * bench_median(t, reps) / n, "ns", tsc);
        }
        bench_set_threads(maxt);
    }
    sph_cells_free(&cl);
    sph_springs_free(&net);
    free(x); free(f); free(g); free(m); free(solid);
    return 0;
}
