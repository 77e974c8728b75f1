/* bfs_ppe.c - examples/bfs.c as it is, with the PPE's preconditioner as one more argument:
 * coarse=c (in h; sph_isph_desc.ppe_coarse: 0 Jacobi, the default; 3 the two-level of
 * doc/ppe_perf.md). Every other argument is bfs.c's. After bfs.c's own summary line it prints
 *   bfs_ppe coarse C: steps N, CG mean M max X, wall W s, cpu P s (process), cpu/wall R
 * (process CPU time: CLOCK_PROCESS_CPUTIME_ID over bfs.c's whole run; with OMP_NUM_THREADS=1 it
 * is the time the run had a core, so it reads the same on a loaded machine as on a quiet one
 * where the wall time does not; history.csv and the summary are bfs.c's).
 * The driver is included, not copied (examples/bfs.c's main renamed), so the two cannot drift:
 * sph_run_init sets desc.ppe_coarse on its way in, sph_run_end prints the line above.
 * Build: make out/build/bench/bfs_ppe (not in `make bench`: a run is minutes).
 * Run:   OMP_NUM_THREADS=1 out/build/bench/bfs_ppe dim=2 dx=5e-4 t_end=4 t_stop=0.45 coarse=3 out=o2
 * The comparison of doc/ppe_perf.md section 6: bench/bfs_ppe.sh. */
#include "sph/sph_run.h"
#include <time.h>

static double bfs_ppe_coarse; /* the coarse= argument */
static double bfs_ppe_cpu0;

static double bfs_ppe_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bfs_ppe_init(sph_run *r, sph_isph *s, sph_isph_desc *d, int n, double (*x0)[3])
{
    d->ppe_coarse = bfs_ppe_coarse;
    return sph_run_init(r, s, d, n, x0);
}

static void bfs_ppe_report(const sph_run *r)
{
    double wall = sph_run_wall(r), cpu = bfs_ppe_cpu() - bfs_ppe_cpu0;
    long steps = r->s ? r->s->step : 0;
    if (!r->s || !r->looping) return; /* refused or failed before the loop: bfs.c said why */
    printf("bfs_ppe coarse %g: steps %ld, CG mean %.1f max %d, wall %.1f s, cpu %.1f s (process), "
           "cpu/wall %.3f\n", bfs_ppe_coarse, steps, steps ? (double)r->cg_sum / steps : 0.0, r->cg_max,
           wall, cpu, wall > 0 ? cpu / wall : 0.0);
    fflush(stdout);
}

#define sph_run_init bfs_ppe_init
#define sph_run_end(r, ...) (bfs_ppe_report(r), (sph_run_end)(r, __VA_ARGS__))
#define main bfs_main
#include "examples/bfs.c"
#undef main
#undef sph_run_end
#undef sph_run_init

int main(int argc, char **argv)
{
    int i, k = 1;
    const char *e;
    for (i = 1; i < argc; i++) /* coarse= is ours; the rest goes to bfs.c */
        if (!strncmp(argv[i], "coarse=", 7)) setenv("BFS_PPE_COARSE", argv[i] + 7, 1);
        else argv[k++] = argv[i];
    argv[k] = NULL;
    /* through the environment: sph_case_args may exec the program again (OMP_WAIT_POLICY) with
     * the arguments bfs.c sees */
    if ((e = getenv("BFS_PPE_COARSE"))) bfs_ppe_coarse = atof(e);
    if (bfs_ppe_coarse < 0 || bfs_ppe_coarse > 100) {
        fprintf(stderr, "bfs_ppe: coarse=%g: 0 (Jacobi) or the aggregate side in h (3)\n", bfs_ppe_coarse);
        return 2;
    }
    bfs_ppe_cpu0 = bfs_ppe_cpu();
    return bfs_main(k, argv);
}
