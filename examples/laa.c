/* laa.c - thesis case 5.2, the left atrial appendage, issue 17: moving walls, sinus rhythm against
 * fibrillation (flow and stasis; no thrombus yet). geometry=DIR reads DIR/boundary.inp and DIR/wall_K.txt
 * (the thesis's Appendix A files, sph_wallmotion.h); without it the synthetic chicken wing of
 * sph_mesh_laa.h is written as those files into <out>/geometry/ and read back. rhythm=sinus: the wall
 * contracts toward the centre-line, most at the tip, the volume falling by `drop` (most contracted at t = 0
 * of the cycle, relaxed at T / 2), no section below `floor` of its rest size (0.55: >= 3.3 dx across at dx
 * = 1 mm; 0: the tip's reach 1.6 dx and the runs stop); the 0 Pa opening lets fluid out and back in
 * (sph_open.h backflow); rhythm=fibrillation: at rest. A tracer of 1 on the particles in the appendage
 * (z > 0) at the start, 0 on those entering. history.csv every 0.01 s: t, enclosed and fluid volume, out
 * and back in through the opening [m^3], mean speed in the appendage [m/s], the appendage wall's area
 * fraction with SSR < 5 1/s now and throughout the cycle so far (sph_stasis.h), the tracer's residual
 * fraction. Summary: the last whole cycle's fraction, the final residual, the run's mean speed. doc/laa.md.
 * The tip's dome has a radius near 2h: a particle by its centre mirrors in every facet. */
#define SPH_MIRROR_MAX_PER_PARTICLE 64
#include "sph/sph_run.h"
#include "sph/sph_mesh_fill.h"
#include "sph/sph_mesh_laa.h"
#include "sph/sph_stasis.h"
#include <sys/stat.h>
/* The walls at the step's start (t + phase), the solver told; the step, with the SSR of u^n sampled on
 * the appendage's wall between its halves. */
static int step(sph_isph *s, sph_wallmotion *wm, sph_mesh *m, double phase, int moving, sph_stasis_wall *w,
                double *ssr)
{
    sph_error e;
    int st;
    if (moving && (st = sph_wallmotion_apply(wm, m, s->t + phase, &e)) != SPH_OK)
        return sph_error_set(&s->err, st, -1, "%s", e.msg);
    if ((moving && (st = sph_isph_walls_moved(s)) != SPH_OK) || (st = sph_isph_begin(s)) != SPH_OK ||
        (st = sph_isph_velocity_gradient(s)) != SPH_OK)
        return st;
    sph_ops_shear_rate(3, s->n, (const double (*)[9])s->G, ssr);
    if ((st = sph_stasis_wall_add(w, m, s->n, (const double (*)[3])s->x, ssr, 2 * s->h)) != SPH_OK)
        return sph_error_set(&s->err, st, -1, "laa: wall SSR: %s", sph_status_str(st));
    return sph_isph_finish(s);
}
int main(int argc, char **argv)
{
    sph_case cs;
    sph_run r = {0};
    sph_isph_desc d = {0};
    sph_isph s;
    sph_wallmotion wm; sph_wallmotion_desc wd = {0};
    sph_laa L; sph_laa_desc ld = {0};
    sph_stasis_wall w; sph_error e = {0};
    char geo[400] = "", dir[480], path[1100];
    double (*x0)[3] = NULL, *c = NULL, *ssr = NULL, dx, mu, phase, cycle, v3, vm = 0, um = 0, usum = 0;
    double app[4] = {0, 0, 1, 0}, c0 = 1, res = 1, f5 = 0, f5c = -1, t_cyc = 0;
    int rhythm, nfiles, n0 = 0, st, i, ch, back; long ns = 0; /* steps in usum */
    sph_case_param P[] = {
        SPH_CASE_CHOICE("rhythm", &rhythm, 0, "sinus|fibrillation", "wall motion (fibrillation: at rest)"),
        SPH_CASE_REAL("dx", &dx, 1e-3, 2e-4, 2e-3, 0, "particle spacing [m] (thesis: h 0.5 mm, dx 3.8e-4)"),
        SPH_RUN_T_END(&r.t_end, 3.44, 100), SPH_RUN_MAX_N(&r.max_n, 2e6),
        SPH_CASE_TEXT("geometry", geo, sizeof geo, "folder of boundary.inp and wall_K.txt (none: synthetic)"),
        SPH_CASE_INT("nfiles", &nfiles, 40, 2, 100000, "wall files in a cycle [-]"),
        SPH_CASE_REAL("cycle", &cycle, 0.86, 0, 100, SPH_CASE_OPEN_LO, "cycle T [s] (thesis 0.86)"),
        SPH_CASE_REAL("phase", &phase, 0.43, 0, 100, 0, "time in the cycle at the start [s]"),
        SPH_CASE_REAL("drop", &ld.volume_drop, 0.6, 0.01, 0.9, 0, "sinus: appendage volume drop [-]"),
        SPH_CASE_REAL("floor", &ld.min_scale, 0.55, 0, 0.9, 0, "sinus: floor on the section scale (0: none)"),
        SPH_CASE_INT("backflow", &back, 1, 0, 1, "1: the opening lets fluid back in (sph_open.h)"),
        SPH_CASE_REAL("mu", &mu, 4e-3, 1e-5, 1, 0, "dynamic viscosity [Pa s] (nu = mu / rho)"),
        SPH_RUN_RHO(&d.rho, 1060), SPH_RUN_FRAMES(&r.frames, 8), SPH_RUN_H_DX(&d.h_dx, 1.41),
        SPH_RUN_TOL(&d.ppe_tol, 1e-6), SPH_RUN_CFL(&d.cfl, 0.25), SPH_RUN_MIRRORS(&r.mirrors, 2),
        SPH_CASE_REAL("alpha", &d.ppe_density, 0.05, 0, 1, 0, "PPE volume term (sph_isph.h; 0: off)"),
    };
    if (sph_case_args(&cs, "laa", argc, argv, P, sizeof P / sizeof P[0])) return cs.status;
    if (sph_case_check_size(&cs, 6e-6 / (v3 = dx * dx * dx), r.max_n, "dx", "max_n")) return cs.status;
    if (sph_run_start(&r, &cs, "history.csv")) return cs.status;
    sph_case_phase(&cs, "geometry and fill");
    snprintf(dir, sizeof dir, "%s", geo);
    if (!geo[0]) { /* the synthetic appendage, written as the thesis's files */
        sph_case_path(&cs, "geometry", path, sizeof path);
        snprintf(dir, sizeof dir, "%.470s", path); /* (the file names' buffers: 512) */
        mkdir(dir, 0777);
        ld.h = dx;
        if ((st = sph_laa_build(&ld, &L, &e)) == SPH_OK)
            st = sph_laa_write(&L, dir, nfiles, cycle, rhythm == 0, &e), sph_laa_free(&L);
    } else st = SPH_OK;
    snprintf(path, sizeof path, "%s/boundary.inp", dir);
    if (st == SPH_OK) st = sph_mesh_read_boundary(path, NULL, &r.mesh, &e);
    wd.dir = dir; wd.nfiles = nfiles; wd.dt_wall = cycle / nfiles; wd.dx = dx;
    if (st == SPH_OK) st = sph_wallmotion_open(&wm, &wd, &r.mesh, &e);
    if (st == SPH_OK) st = sph_wallmotion_apply(&wm, &r.mesh, phase, &e);
    if (st == SPH_OK) st = sph_mesh_fill(&r.mesh, &(sph_mesh_fill_desc){.dx = dx}, &n0, &x0);
    if (st == SPH_OK && sph_stasis_wall_init(&w, &r.mesh, SPH_MESH_REGION_SAC) != SPH_OK)
        st = sph_stasis_wall_init(&w, &r.mesh, -1); /* a user's mesh without the tag: every wall */
    if (st != SPH_OK && e.msg[0]) fprintf(stderr, "\n%s\n", e.msg);
    if (sph_case_phase_end(&cs, st, "geometry")) return sph_run_end(&r, "no run");
    d.dim = 3; d.dx = dx; d.nu = mu / d.rho; d.open.backflow = back;
    d.u_blowup = 1.0;                       /* [m/s]: walls move at ~15 mm/s */
    if (sph_run_init(&r, &s, &d, n0, sph_run_keep(&r, x0))) return sph_run_end(&r, "no run");
    c = (double *)calloc((size_t)s.n_max, sizeof *c), ssr = (double *)calloc((size_t)s.n_max, sizeof *ssr);
    if (!c || !ssr || sph_isph_attach(&s, c, sizeof *c, NULL)) return sph_run_end(&r, "no memory");
    for (i = 0, c0 = 0; i < s.n; i++) c0 += c[i] = s.x[i][2] > 0;
    sph_run_field(&r, sph_vtk_vector("velocity", s.u[0]));
    sph_run_field(&r, sph_vtk_column("pressure", s.psi, 1, d.rho));
    sph_run_field(&r, sph_vtk_column("tracer", c, 1, 1));
    ch = sph_run_csv(&r, "history.csv", "t,v_enclosed,v_fluid,v_out,v_in,u_mean_app,ssr5_now,ssr5_cycle,"
                     "tracer\n", 0.01);
    do {
        vm = sph_mesh_volume(&r.mesh);
        um = sph_stasis_mean_speed(s.n, (const double (*)[3])s.x, (const double (*)[3])s.u, app);
        res = sph_stasis_sum(s.n, (const double (*)[3])s.x, c, app) / c0;
        if (s.step) usum += um, ns++, f5 = sph_stasis_wall_fraction(&w, &r.mesh, 5.0, 1);
        if (sph_run_due(&r, ch) || s.t >= r.t_end)
            sph_run_row(&r, ch, "%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f,%.4f,%.4f\n", s.t, vm, s.n * v3,
                        s.op.removed_out * v3, s.op.inserted_back * v3, um,
                        sph_stasis_wall_fraction(&w, &r.mesh, 5.0, 0), f5, res);
        if (s.t >= t_cyc + cycle * (1 - 1e-9)) f5c = f5, t_cyc += cycle, sph_stasis_wall_reset(&w);
    } while (sph_run_go(&r) &&
             sph_run_stepped(&r, step(&s, &wm, &r.mesh, phase, rhythm == 0, &w, ssr), s.err.msg));
    sph_wallmotion_free(&wm), sph_stasis_wall_free(&w), free(c), free(ssr);
    return sph_run_end(&r, "%s dx %.3g mm t %.3g s: wall SSR < 5/s %s %.3f, tracer residual %.3f, mean speed "
                       "in the appendage %.3g mm/s; enclosed %.4g ml, fluid %.4g ml (N dx^3), out %.4g, in "
                       "%.4g ml; particles %d -> %d, %ld steps, CG mean %.0f, wall %.0f s",
                       rhythm ? "fibrillation" : "sinus", dx * 1e3, s.t, f5c >= 0 ? "last cycle" :
                       "part cycle", f5c >= 0 ? f5c : f5, res, ns ? usum / ns * 1e3 : 0.0, vm * 1e6,
                       s.n * v3 * 1e6, s.op.removed_out * v3 * 1e6, s.op.inserted_back * v3 * 1e6, n0,
                       s.n, s.step, s.step ? (double)r.cg_sum / s.step : 0.0, sph_run_wall(&r));
}
