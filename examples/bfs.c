/* bfs.c - thesis case 4.4: the backward-facing step of Taylor et al. (2014) in three stages, issue 13.
 * dim=3: axisymmetric expansion along x (inlet x = 0, Ø 10 mm to the step face d = 2.5 mm at x = l = 20 mm,
 * Ø 15 mm to x = 120 mm; ring fill, PPE volume term 0.05: doc/bfs3d.md); dim=2: the planar step of the same
 * d and ratio (5 mm over the step, 7.5 mm past it; doc/step2d.md). Blood rho 1060, mu 3.5e-3 Pa s; Q 0.76
 * l/min (mean inlet 0.161 m/s), parabolic or flat, ramped; 0 Pa outlet, no-slip walls, at rest at t = 0.
 * Stages (sph_thrombus.h): flow; species from t_species (Table 2's bulk, ap 5 % of rp, inlet the same,
 * thrombin inactivation k_in); thrombus from t_clot (C_w = 1e5 C_th* on the step face, Phi where SSR < ssr
 * within amp_dist of the face, front=1|2 also within 2h of any solid | the step's clot, solid above cbp,
 * E, l_max 1.1 * 2h, anchors within dx/2). Out in out/bfs/: frames, history.csv every 0.05 s (sph_clot.h's
 * watch: reattachment, recirculating volume, fluxes, the clot), probes.csv (the thesis's points A-E, d/2
 * then d apart past the step at mid step height, z = 0) and a summary line. Stop: the step clot's length
 * within 1 % over 0.5 s from t_min, or the clot at the outlet. Choices and runs: doc/bfs_clot.md. */
#include "sph/sph_run.h"
#include "sph/sph_mesh_build.h"
#include "sph/sph_mesh_fill.h"
#include "sph/sph_probe.h"
#include "sph/sph_run_clot.h"
#define STEP_FACE 5 /* the trigger's wall region */
static int below_edge(void *ctx, const double x[3]) /* amp_mask: nearer the outer wall than the step's edge */
{
    const double *e = (const double *)ctx; /* 2D: y < S; 3D: r > R1 */
    return e[1] > 0 ? x[1] * x[1] + x[2] * x[2] > e[1] * e[1] : x[1] < e[0];
}
int main(int argc, char **argv)
{
    const double l1 = 20e-3, l2 = 100e-3, D1 = 10e-3, D2 = 15e-3, S = 2.5e-3; /* [m] */
    sph_case cs; sph_run r = {0}; sph_isph_desc d = {0}; sph_isph s; sph_species_params sp;
    sph_thrombus_desc td = {0}; sph_thrombus th; sph_clot_desc cd = {0};
    sph_clot_watch w; /* history.csv's flow and clot figures, the stop rule (sph_run_clot.h) */
    char band[512];
    double (*x0)[3] = NULL, *vol, pr[5][3], f[5][11], w0[5], q_lmin, ramp, dx, mu, probe_dt, u_mean, c3, cbp;
    double edge[2], frame_dt, t_min;
    double kc = (sph_species_params_default(&sp), sph_species_k_crit(&sp, sp.c_init));
    int i, k, n0 = 0, st, dim, inflow, ch, cp, below;
    sph_case_param P[] = {
        SPH_CASE_INT("dim", &dim, 3, 2, 3, "3: axisymmetric expansion; 2: planar step"),
        SPH_CASE_REAL("dx", &dx, 1e-3, 1e-4, 1.25e-3, 0, "particle spacing [m] (thesis: about 4.5e-4)"),
        SPH_RUN_T_END(&r.t_end, 0.3, 100), SPH_RUN_MAX_N(&r.max_n, 5e6), SPH_RUN_RESTART(&r),
        SPH_CASE_REAL("q", &q_lmin, 0.76, 1e-3, 100, 0, "flow rate [l/min] (2D: its 3D mean speed)"),
        SPH_CASE_CHOICE("inflow", &inflow, 0, "parabolic|flat", "inlet profile"),
        SPH_CASE_REAL("ramp", &ramp, 0.05, 0, 100, 0, "inflow ramp-up time [s] (0: impulsive start)"),
        SPH_CASE_REAL("mu", &mu, 3.5e-3, 1e-5, 1, 0, "dynamic viscosity [Pa s] (nu = mu / rho)"),
        SPH_RUN_RHO(&d.rho, 1060), SPH_RUN_H_DX(&d.h_dx, 0),
        SPH_CASE_REAL("alpha", &d.ppe_density, 0, 0, 1, SPH_CASE_AUTO, "PPE volume term (0: 0.05, bfs3d.md)"),
        SPH_CASE_REAL("probe_dt", &probe_dt, 0.01, 0, 100, SPH_CASE_OPEN_LO, "probe interval [s]"),
        SPH_RUN_TOL(&d.ppe_tol, 1e-6), SPH_RUN_CFL(&d.cfl, 0.25), SPH_RUN_MIRRORS(&r.mirrors, 2),
        SPH_CASE_REAL("frame_dt", &frame_dt, 0.1, 0, 100, SPH_CASE_OPEN_LO, "frame interval [s]"),
        SPH_CASE_REAL("t_species", &td.t_species, 0.5, 0, 100, 0, "species from [s]"),
        SPH_CASE_REAL("t_clot", &td.t_clot, 0.75, 0, 100, 0, "trigger, Phi and solids from [s]"),
        SPH_CASE_REAL("t_min", &t_min, 3, 0, 100, 0, "stop rule not before [s]"),
        SPH_CASE_REAL("cbp", &cbp, 2e7, 1, 1e12, 0, "C_bp*: solid above it [PLT/ml] (2 C_ap: bfs_clot.md)"),
        SPH_CASE_REAL("E", &td.E, 200, 0, 1e9, SPH_CASE_OPEN_LO, "clot Young's modulus [Pa]"),
        SPH_CASE_REAL("phi", &sp.amp_phi, 1e5, 1, 1e9, 0, "thrombin amplification Phi [-]"),
        SPH_CASE_REAL("ssr", &sp.amp_ssr_max, 10, 0, 1e6, 0, "Phi where SSR below this [1/s]"),
        SPH_CASE_REAL("ssr_min", &sp.amp_ssr_min, 0, 0, 1e6, 0, "and not below this [1/s] (still blood)"),
        SPH_CASE_REAL("amp_dist", &td.amp_dist, 0, 0, 1, SPH_CASE_AUTO,
                      "Phi only this near the step face [m] (0: 2h; 1: everywhere)"),
        SPH_CASE_INT("front", &td.amp_front, 0, 0, 2, "Phi also within 2h of 1: any solid, 2: the step clot"),
        SPH_CASE_INT("below", &below, 0, 0, 1, "1: Phi only nearer the outer wall than the step's edge"),
        SPH_CASE_REAL("k_in", &sp.k_in, 2 * kc, 0, 1e4, 0, "thrombin inactivation [1/s] (2 k_crit; 0: none)"),
        SPH_CASE_REAL("tau_dep", &td.tau_dep, 0, 0, 100, 0, "no new solid where mu SSR above [Pa] (0: off)"),
        SPH_CASE_REAL("t_dep", &td.t_dep, 0.05, 0, 100, 0, "tau_dep: SSR mean over [s] (0: this step)"),
    };
    if (sph_case_args(&cs, "bfs", argc, argv, P, sizeof P / sizeof P[0])) return cs.status;
    sph_case_auto(&cs, "alpha", 0.05), sph_case_auto(&cs, "h_dx", SPH_ISPH_H_DX(dim)); /* bfs3d.md, h_dx.md */
    sph_case_auto(&cs, "amp_dist", 2 * d.h_dx * dx); /* Phi everywhere clots the bulk (doc/bfs_clot.md) */
    if (td.amp_dist > 2 * d.h_dx * dx * (1 + 1e-9) && td.amp_dist < 1) /* kept by the face's mirrors */
        return sph_case_refuse(&cs, "amp_dist", "%g m: beyond the mirrors' reach 2h", td.amp_dist);
    if (sp.amp_ssr_min > 0 && !(sp.amp_ssr_min < sp.amp_ssr_max))
        return sph_case_refuse(&cs, "ssr_min", "%g 1/s: not below ssr %g", sp.amp_ssr_min, sp.amp_ssr_max);
    if (dim == 2 && S < 5 * dx * (1 - 1e-9)) /* 2.5 across (dx = 1e-3): the PPE diverged at step 3 */
        return sph_case_refuse(&cs, "dx", "%g m: %.1f across the 2D step, under 5", dx, S / dx);
    c3 = dim == 3 ? 0.25 * SPH_KERNEL_PI * (D1 * D1 * l1 + D2 * D2 * l2) / (dx * dx * dx)
                  : (0.5 * D1 * l1 + 0.5 * D2 * l2) / (dx * dx);
    if (sph_case_check_size(&cs, c3, r.max_n, "dx, dim", "max_n")) return cs.status;
    r.frames = (int)(r.t_end / frame_dt + 0.5); /* the frame clock's interval t_end / frames */
    r.branch = "cbp|E|phi|ssr|ssr_min|amp_dist|front|below|k_in|tau_dep|t_dep", r.branch_t = td.t_species;
    if (sph_run_start(&r, &cs, "history.csv|probes.csv")) return cs.status;
    sph_case_phase(&cs, "geometry and fill");
    if (dim == 3) {
        st = sph_mesh_build_expansion(l1, D1, l2, D2, dx, &r.mesh);
        if (st == SPH_OK && sph_clot_step_face(&r.mesh, l1, 1e-9, STEP_FACE, NULL) < 1) st = SPH_ERR_ARG;
        if (st == SPH_OK) st = sph_mesh_fill_expansion(l1, D1, l2, D2, dx, &n0, &x0); /* rings: bfs3d.md */
    } else {
        st = sph_mesh2d_build_step(l1, l2, 0.5 * D1, 0.5 * D2, dx, &r.mesh2d);
        if (st == SPH_OK && sph_clot_step_face2d(&r.mesh2d, l1, 1e-9, STEP_FACE, NULL) < 1) st = SPH_ERR_ARG;
        if (st == SPH_OK) st = sph_mesh2d_fill(&r.mesh2d, &(sph_mesh_fill_desc){.dx = dx}, &n0, &x0);
    }
    if (sph_case_phase_end(&cs, st, "geometry")) return sph_run_end(&r, "no run");
    u_mean = q_lmin * 1e-3 / 60 / (0.25 * SPH_KERNEL_PI * D1 * D1);
    d.dim = dim; d.dx = dx; d.nu = mu / d.rho;
    d.open.profile = inflow ? SPH_OPEN_FLAT : SPH_OPEN_PARABOLIC; d.open.u_mean = u_mean; d.open.ramp = ramp;
    d.n_max = n0 + n0 / 2, d.u_blowup = 20 * u_mean; /* room for the particles the inlet inserts */
    d.dt_max = d.cfl * dx / (2 * u_mean); /* the parabolic inlet's centreline is 2 u_mean (3D; 2D 1.5) */
    if (sph_run_init(&r, &s, &d, n0, sph_run_keep(&r, x0))) return sph_run_end(&r, "no run");
    sp.amp_mode = SPH_SPECIES_AMP_STEP; sp.c_bp_star = cbp * SPH_SPECIES_PER_ML;
    td.sp = &sp; td.injured_region = STEP_FACE; /* model springs, species on from t_species */
    if (td.amp_dist >= 1) td.amp_dist = 0; /* everywhere */
    edge[0] = S, edge[1] = dim == 3 ? 0.5 * D1 : 0;
    if (below) td.amp_mask = below_edge, td.amp_ctx = edge; /* y < S (2D), r > R1 (3D) */
    if (sph_run_check(&r, sph_thrombus_init(&th, &td, &s), th.err.msg)) return sph_run_end(&r, "no run");
    r.th = &th;
    vol = sph_run_alloc(&r, (size_t)s.n_max, sizeof *vol); /* the lattice's: s.V is set by the first step */
    for (i = 0; i < s.n_max; i++) vol[i] = dim == 3 ? dx * dx * dx : dx * dx;
    cd.dom = *sph_isph_domain(&s); cd.dx = dx; cd.x_step = l1; cd.wall = dim == 3 ? 0.5 * D2 : 0;
    if (sph_clot_watch_init(&w, &cd, l2, 0.5 * l1, l1 + l2 - 5 * dx, t_min) != SPH_OK) /* flux slabs */
        return sph_run_end(&r, "no run");
    for (k = 0; k < 5; k++) /* A-E: d/2, then d apart; mid step height in the plane z = 0 */
        pr[k][0] = l1 + (k + 0.5) * S, pr[k][1] = dim == 3 ? 0.5 * (D1 + S) : 0.5 * S, pr[k][2] = 0;
    sph_run_field(&r, sph_vtk_vector("velocity", s.u[0])); /* then p, the 7 species, solid */
    sph_run_field(&r, sph_vtk_column("pressure", s.psi, 1, d.rho)), sph_run_thrombus_fields(&r, &th);
    if ((ch = sph_run_clot_history(&r, &w, 0.05)) < 0 || (cp = sph_run_csv(&r, "probes.csv",
        "t,point,ux,uy,uz,p,kernel_sum,th,fi,ap,bp\n", probe_dt)) < 0)
        return sph_run_end(&r, "no run");
    do { /* history.csv's row, the stop rule from t_clot, the clot at the outlet (no length to converge) */
        if (sph_run_clot_step(&r, &w, ch, td.t_clot, l2 - 5 * dx)) return sph_run_end(&r, "failed");
        if (sph_run_due(&r, cp)) { /* u, psi, the species: 11 values per point */
            sph_probe_field pf[3] = {{s.u[0], 3, 0}, {s.psi, 1, 0}, {th.c[0], SPH_NSPECIES, 0}};
            sph_probe_shepard(&cd.dom, s.n, (const double (*)[3])s.x, vol, NULL, 3, pf, 5,
                              (const double (*)[3])pr, f[0], w0, NULL);
            for (k = 0; k < 5; k++)
                sph_run_row(&r, cp, "%.6g,%c,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g,%.4g,%.4g,%.4g\n", s.t, 'A' + k,
                            f[k][0], f[k][1], f[k][2], f[k][3] * d.rho, w0[k], f[k][5], f[k][7], f[k][9],
                            f[k][10]);
        }
    } while (sph_run_go(&r) && sph_run_stepped(&r, sph_thrombus_step(&th), th.err.msg));
    sph_clot_band_text(&w.cm, dim, band, sizeof band);
    st = sph_run_end(&r, "dim %d dx %.3g mm %s t %.3g s%s: reattachment %.2f mm = %.2f d (thesis 17 mm = "
                     "6.8 d), flux out / in %.4f, Re %.0f, particles %d -> %d, %ld steps, CG mean %.0f; clot "
                     "(C_bp* %.3g /ml): %s, %d solid, %d embolised; wall time %.0f s", dim, dx * 1e3, inflow ?
                     "flat" : "parabolic", s.t, w.p.stop.t_met >= 0 ? " (stop rule met)" : r.halt == 2 ?
                     " (clot at the outlet)" : "", w.p.xr * 1e3, w.p.xr / S, w.p.flux[0] != 0 ? w.p.flux[1] /
                     w.p.flux[0] : 0.0, u_mean * D1 / d.nu, n0, s.n, s.step, s.step ? (double)r.cg_sum /
                     s.step : 0.0, cbp, band, w.cm.solid, w.cm.embolised, sph_run_wall(&r));
    sph_thrombus_free(&th);
    return st;
}
