/* test_ppe_walls.c - the PPE on curved walls, where mirrors make its
 * operator slightly non-symmetric.
 *
 * Each fluid particle's mirrors are reflections in its own nearest wall
 * triangles, so on a curved or cornered wall particle i's mirror of j and
 * j's mirror of i are not at the same distance and A (folded over the
 * mirrors) is not symmetric. Measured here on the pipe expansion of
 * examples/pipe_tracer.c at dx = 2 mm (3.75 particles across D1 = 7.5 mm,
 * the coarsest its --help allows): CG alone does not converge (the first
 * step's system), and CG + the BiCGStab fallback (sph_ppe.h) does, to the
 * true residual |f - A psi| / |f| <= tol computed here independently with
 * sph_ppe_apply; then, with the fallback on (the default), the run goes on
 * for 0.05 s of flow.
 */
#include "sph/sph_isph.h"
#include "sph/sph_mesh_build.h"
#include "sph/sph_mesh_fill.h"
#include "tests/check.h"
#include <stdlib.h>
#include <string.h>

/* |w.Av - v.Aw| / sum_i |w_i (Av)_i| over random fluid vectors */
static double asymmetry(sph_ppe *p)
{
    int nf = p->n_fluid, na = nf + p->n_mirror, i, t;
    double *v = calloc((size_t)na, sizeof *v), *w = calloc((size_t)na, sizeof *w);
    double *Av = calloc((size_t)na, sizeof *Av), *Aw = calloc((size_t)na, sizeof *Aw), worst = 0;
    for (t = 0; t < 4; t++) {
        double a = 0, b = 0, s = 0;
        for (i = 0; i < nf; i++) { v[i] = check_rnd() - 0.5; w[i] = check_rnd() - 0.5; }
        sph_ppe_apply(p, v, Av);
        sph_ppe_apply(p, w, Aw);
        for (i = 0; i < nf; i++) { a += w[i] * Av[i]; b += v[i] * Aw[i]; s += fabs(w[i] * Av[i]); }
        if (s > 0 && fabs(a - b) / s > worst) worst = fabs(a - b) / s;
    }
    free(v); free(w); free(Av); free(Aw);
    return worst;
}

/* |f - A psi| / |f| with f = -V rhs + b (sph_ppe.h's system), from apply */
static double true_residual(sph_ppe *p, const double *rhs, const double *psi_in)
{
    int nf = p->n_fluid, na = nf + p->n_mirror, i;
    double *psi = malloc((size_t)na * sizeof *psi), *Ap = calloc((size_t)na, sizeof *Ap), rr = 0, ff = 0;
    memcpy(psi, psi_in, (size_t)na * sizeof *psi);
    sph_ppe_apply(p, psi, Ap);
    for (i = 0; i < nf; i++) {
        double f = -p->vol[i] * rhs[i] + p->bconst[i];
        rr += (f - Ap[i]) * (f - Ap[i]);
        ff += f * f;
    }
    free(psi); free(Ap);
    return sqrt(rr / ff);
}

int main(void)
{
    const double dx = 2e-3;
    sph_mesh m;
    sph_mesh_fill_desc fd = {0};
    sph_isph_desc d = {0};
    sph_isph s;
    sph_ppe_result res;
    double (*x0)[3] = NULL, *psi, asym;
    int n0, st, na;
    fd.dx = dx;
    CHECK_EQ_INT(sph_mesh_build_expansion(7.5e-3, 7.5e-3, 3e-2, 1e-2, dx, &m), SPH_OK);
    CHECK_EQ_INT(sph_mesh_fill(&m, &fd, &n0, &x0), SPH_OK);
    d.dim = 3; d.dx = dx; d.mesh = &m; d.nu = 3.3e-6; d.rho = 1060;
    d.open.profile = SPH_OPEN_PARABOLIC; d.open.u_mean = 0.16; d.open.ramp = 0.01;
    d.n_max = 2 * n0; d.mirror_cap = 6 * n0; d.u_blowup = 3.2; d.dt_max = 0.25 * dx / 0.32;
    CHECK_EQ_INT(sph_isph_init(&s, &d, n0), SPH_OK);
    memcpy(s.x, x0, (size_t)n0 * sizeof *x0);
    /* the first step with CG alone: it fails, and the step stops right after
     * the solve, so the system (the lists it borrows) is still the step's */
    s.ppe.fallback = 0;
    st = sph_isph_step(&s);
    printf("  CG alone: %s\n", s.err.msg);
    CHECK_EQ_INT(st, SPH_ERR_NOCONV);
    na = s.ppe.n_fluid + s.ppe.n_mirror;
    psi = calloc((size_t)na, sizeof *psi);
    asym = asymmetry(&s.ppe);
    printf("  dx %g m: %d fluid, %d mirrors, asymmetry %.2e\n", dx, s.ppe.n_fluid, s.ppe.n_mirror, asym);
    CHECK(asym > 1e-5); /* the cause: not symmetric beyond rounding */
    /* the same system, cold start, CG + BiCGStab */
    s.ppe.fallback = 1;
    st = sph_ppe_solve(&s.ppe, s.rhs, psi, &res);
    printf("  CG + BiCGStab: %s after %d iterations (fallback %d), residual %.3g, independent %.3g\n",
           sph_status_str(st), res.iterations, res.fallback, res.residual,
           true_residual(&s.ppe, s.rhs, psi));
    CHECK_EQ_INT(st, SPH_OK);
    CHECK_EQ_INT(res.fallback, 1);
    CHECK(true_residual(&s.ppe, s.rhs, psi) <= 1.01 * s.d.ppe_tol);
    sph_isph_free(&s);
    /* and with the fallback (the default) the flow goes on: 0.05 s, 5 ramp times */
    CHECK_EQ_INT(sph_isph_init(&s, &d, n0), SPH_OK);
    memcpy(s.x, x0, (size_t)n0 * sizeof *x0);
    st = SPH_OK;
    while (st == SPH_OK && s.t < 0.05) st = sph_isph_step(&s);
    CHECK_EQ_INT(st, SPH_OK);
    if (st != SPH_OK) printf("  t %g s: %s\n", s.t, s.err.msg);
    printf("  t %.3g s after %ld steps, %d particles\n", s.t, s.step, s.n);
    free(psi);
    free(x0);
    sph_isph_free(&s);
    sph_mesh_free(&m);
    return CHECK_DONE();
}
