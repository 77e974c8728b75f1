/* bfs_tip.c - examples/bfs.c as it is, and a row per particle that turns solid: the state the switch
 * saw (the end of the step before: x, |u|, the last step's SSR and amplification, th, rp, ap, bp, fi)
 * and the largest x of any solid after the step (the clot's tip where there is one clot), and
 * ssr_switch, th.ssr after the step: the SSR of u^n of the step that switched it (the amplification
 * recomputes it from the same u^n and lists as the switch; tau_dep's SSR when that is on), into
 * tips.csv in the working directory (TIP_CSV= another path). Particles are followed by the solver's
 * ids (s.id), across the outlet's removals. bench/bfs_tip.py tabulates it (and reads the frames).
 * The driver is included, not copied (examples/bfs.c's main renamed), as bench/bfs_ppe.c.
 * TAU_DEP=x and T_DEP=y set sph_thrombus_desc.tau_dep [Pa] and t_dep [s] (deposition against shear)
 * for a bfs.c without those rows.
 * Build: make out/build/bench/bfs_tip (not in `make bench`: a run is minutes).
 * Run:   cd run && OMP_NUM_THREADS=1 bfs_tip dim=2 dx=5e-4 ... restart=checkpoint.bin out=. */
#include "sph/sph_run.h"

static struct {
    FILE *f;
    long *id;
    unsigned char *solid;
    double (*row)[10];
    int *ord;
    int cap;
} bfs_tip;

static int bfs_tip_cmp(const void *a, const void *b)
{
    long u = bfs_tip.id[*(const int *)a], v = bfs_tip.id[*(const int *)b];
    return (u > v) - (u < v);
}

static int bfs_tip_step(sph_thrombus *th)
{
    sph_isph *s = th->s;
    int i, j, n0 = s->n, st;
    double xmax = -HUGE_VAL;
    if (!bfs_tip.f) {
        const char *p = getenv("TIP_CSV");
        bfs_tip.cap = s->n_max;
        bfs_tip.id = (long *)malloc((size_t)s->n_max * sizeof *bfs_tip.id);
        bfs_tip.solid = (unsigned char *)malloc((size_t)s->n_max);
        bfs_tip.row = (double (*)[10])malloc((size_t)s->n_max * sizeof *bfs_tip.row);
        bfs_tip.ord = (int *)malloc((size_t)s->n_max * sizeof *bfs_tip.ord);
        bfs_tip.f = fopen(p ? p : "tips.csv", "a");
        if (!bfs_tip.f || !bfs_tip.id || !bfs_tip.solid || !bfs_tip.row || !bfs_tip.ord) { /* no rows */
            free(bfs_tip.row), bfs_tip.row = NULL;
            return sph_thrombus_step(th);
        }
        fprintf(bfs_tip.f, "t,x,y,speed,ssr,amp,th,rp,ap,bp,fi,x_tip,ssr_switch\n");
    }
    for (i = 0; i < n0 && bfs_tip.row; i++) {
        const double *c = th->c[i], *u = s->u[i];
        double r[10] = {s->x[i][0], s->x[i][1], sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), th->ssr[i],
                        th->amp[i], c[SPH_TH], c[SPH_RP], c[SPH_AP], c[SPH_BP], c[SPH_FI]};
        bfs_tip.id[i] = s->id[i];
        bfs_tip.solid[i] = th->solid[i];
        memcpy(bfs_tip.row[i], r, sizeof r);
        bfs_tip.ord[i] = i;
    }
    qsort(bfs_tip.ord, (size_t)n0, sizeof *bfs_tip.ord, bfs_tip_cmp);
    st = sph_thrombus_step(th);
    if (st != SPH_OK || !bfs_tip.row) return st;
    for (i = 0; i < s->n; i++)
        if (th->solid[i] && s->x[i][0] > xmax) xmax = s->x[i][0];
    for (i = 0; i < s->n; i++) { /* the row of the same id before the step (binary search) */
        int lo = 0, hi = n0;
        if (!th->solid[i]) continue;
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (bfs_tip.id[bfs_tip.ord[mid]] < s->id[i]) lo = mid + 1;
            else hi = mid;
        }
        if (lo >= n0 || bfs_tip.id[j = bfs_tip.ord[lo]] != s->id[i] || bfs_tip.solid[j]) continue;
        fprintf(bfs_tip.f, "%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", s->t,
                bfs_tip.row[j][0], bfs_tip.row[j][1], bfs_tip.row[j][2], bfs_tip.row[j][3],
                bfs_tip.row[j][4], bfs_tip.row[j][5], bfs_tip.row[j][6], bfs_tip.row[j][7],
                bfs_tip.row[j][8], bfs_tip.row[j][9], xmax, th->ssr[i]);
    }
    fflush(bfs_tip.f);
    return st;
}

/* TAU_DEP=x [Pa], T_DEP=y [s]: sph_thrombus_desc.tau_dep, t_dep of the run */
static int bfs_tip_init(sph_thrombus *th, const sph_thrombus_desc *d, sph_isph *s)
{
    sph_thrombus_desc e = *d;
    const char *v = getenv("TAU_DEP");
    if (v) e.tau_dep = atof(v);
    if ((v = getenv("T_DEP")) != NULL) e.t_dep = atof(v);
    return sph_thrombus_init(th, &e, s);
}

#define sph_thrombus_step bfs_tip_step
#define sph_thrombus_init bfs_tip_init
#define main bfs_main
#include "examples/bfs.c"
#undef main
#undef sph_thrombus_step
#undef sph_thrombus_init

int main(int argc, char **argv)
{
    int st = bfs_main(argc, argv);
    if (bfs_tip.f) fclose(bfs_tip.f);
    free(bfs_tip.id), free(bfs_tip.solid), free(bfs_tip.row), free(bfs_tip.ord);
    return st;
}
