/* sph_thrombus.h - the thrombus step: coagulation species, fluid-to-solid
 * switch, spring network and wall anchors on top of the ISPH solver (thesis
 * section 4.3.3, ACTIONS 1-11), and the thesis's two earlier approaches
 * (4.3.1 viscosity increase, 4.3.2 aggregation springs) for comparison.
 *
 * Needs sph_isph.h (and what it needs), sph_species.h and sph_springs.h
 * beside it (layer 4); libc and libm.
 *
 * Use: a complete program (a 2D channel, periodic in x, injured bottom wall)
 *     #include <stdio.h>
 *     #include "sph/sph_thrombus.h"
 *     enum { NX = 20, NY = 10 };
 *     int main(void)
 *     {
 *         const double H = 1e-3, dx = H / NY, t_end = 0.01;  // [m], [m], [s]
 *         double th_max = 0;                                 // [mol/m^3]
 *         int i, st;
 *         sph_mesh2d w; sph_isph_desc d = {0}; sph_isph s;
 *         sph_thrombus_desc td = {0}; sph_thrombus th;
 *         if (sph_mesh2d_build_channel(NX * dx, H, &w) != SPH_OK) return 1;
 *         w.region[0] = 5;                                   // tag the bottom wall
 *         d.dim = 2; d.dx = dx; d.nu = 3.3e-6; d.rho = 1060; d.g[0] = 0.1;  // [m^2/s], [m/s^2]
 *         d.hi[0] = NX * dx; d.periodic[0] = 1; d.mesh2d = &w;
 *         if (sph_isph_init(&s, &d, NX * NY) != SPH_OK) return 1;   // s.err.msg: why
 *         for (i = 0; i < NX * NY; i++) {                    // a lattice at rest
 *             s.x[i][0] = (i % NX + 0.5) * dx; s.x[i][1] = (i / NX + 0.5) * dx;
 *         }
 *         td.model = SPH_THROMBUS_SPRINGS;                   // or _VISCOUS, _AGGREGATION
 *         td.injured_region = 5;                             // thrombin at C_w there
 *         st = sph_thrombus_init(&th, &td, &s);              // th.c: td.sp's initial state
 *         while (st == SPH_OK && s.t < t_end * (1 - 1e-12)) {
 *             sph_isph_limit_dt(&s, t_end - s.t, "output time");
 *             st = sph_thrombus_step(&th);                   // one solver step and the rest
 *         }
 *         for (i = 0; st == SPH_OK && i < s.n; i++)          // from 1e-12 at t = 0
 *             if (th.c[i][SPH_TH] > th_max) th_max = th.c[i][SPH_TH];
 *         if (st != SPH_OK) fprintf(stderr, "%s\n", th.err.msg);
 *         else printf("%ld steps (dt: %s), %d solid, thrombin up to %.3g mol/m^3\n", s.step,
 *                     s.dt_reason, th.n_solid, th_max);  // and th.occluded, th.lo / th.hi
 *         sph_thrombus_free(&th);                            // the solver is the caller's
 *         sph_isph_free(&s); sph_mesh2d_free(&w);
 *         return st != SPH_OK;
 *     }
 *
 * It drives the solver only through its face (sph_isph.h: the step's
 * neighbour lists, mirror info and copies, masses, force, period,
 * sph_isph_limit_dt), never through its internals.
 *
 * One step (the thesis's ACTIONS in a cyclic order that reuses one neighbour
 * search; a solver step's own order is in sph_isph.h):
 *   sph_isph_begin: open-port removals, mirrors, neighbour lists of x^n
 *                   (ACTIONS 8-9 of the previous step); the network follows
 *                   any removal (sph_springs_remap);
 *   ACTION 10-11:   fluid particles with C_bp > C_bp* turn solid
 *                   (sph_springs_switch), solids bond to solids within 2h,
 *                   solids within dx/2 of a no-slip wall anchor to their
 *                   foot point (found from their mirrors), bonds past l_max
 *                   break;
 *   ACTION 3:       spring forces per unit mass into sph_isph_force, and
 *                   the network's dt limit (this step's dt lowered to it);
 *   ACTION 1-2:     mirror concentrations (zero flux; thrombin at C_w on
 *                   the injured region), diffusion and sources (the stable
 *                   exponential-midpoint integrator of sph_species.h), with
 *                   the thrombin amplification of the shear rate if on;
 *   sph_isph_finish: predictor with them (ACTION 4), PPE (5), corrector
 *                   (6), move (7), inflow, shifting;
 *   clot viscosity: solid particles get nu_s = max(nu, Umax dx / Re_s)
 *                   for this step (desc.solid_re = Re_s, Stability below);
 *   held particles: (desc.held, Held particles below) back at their
 *                   positions at init with u = 0, thrombin at
 *                   desc.held_th if the species stage was on;
 *   dt control:     every limit through sph_isph_limit_dt (named in
 *                   s.dt_reason): before begin the last step's spring
 *                   ("spring"), species diffusion ("species diffusion")
 *                   and clot viscosity ("solid viscosity") limits, and
 *                   desc.cfl_solid dx / Umax once a clot exists if set
 *                   ("CFL solid"); after begin this step's new spring,
 *                   clot viscosity and species limits. A fixed dt above
 *                   one is refused.
 * Solid particles stay in the PPE like any other (monolithic: no
 * interface); only the springs and their viscosity make them solid.
 *
 * Stages (the step case of thesis 4.4: flow, then species, then thrombus;
 * each a function of s.t, so a restart lands in the right one): before
 * desc.t_species the species are not transported (every particle keeps
 * the initial state sph_species_init gave it, inflow particles the inflow
 * state); from t_species on they are, with zero flux on every wall and
 * no amplification; from t_clot on the injured region holds thrombin at
 * C_w, the amplification of sp.amp_mode acts and particles above C_bp*
 * turn solid. Both 0 (the default): one stage, everything from t = 0.
 *
 * Held particles (desc.held: a flag per particle at init; a fixed device
 * such as a flow diverter's wires, thesis 5.1.4: "particles that compose
 * the FD are fixed in the initial geometrical distribution", "imposing no
 * velocity on FD particles"): after every step each held particle is put
 * back at its position at init with u = 0, and from t_species on its
 * thrombin is set to desc.held_th if that is > 0 (the injured wall's
 * Dirichlet value carried by particles instead of mirrors: thrombin
 * released at the device). They stay in the PPE, the viscous sums and the
 * species exchange as particles (the monolithic treatment: the fluid sees
 * u = 0 on them at every step) and may turn solid like any other; solids
 * bond to them. A held particle keeps the blood's viscosity when solid
 * (not the clot's nu_s or visc_factor nu, nor in th.dt_solid): the device
 * is as viscous as in a run without clotting, so the flow past it does
 * not change when its particles turn solid with no clot on them (with the
 * clot's viscosity, 20 nu, on the aneurysm's 60 wire particles the dome
 * slowed by a third within 0.05 s of t_clot; doc/aneurysm.md). Not the
 * thrombus solid: a solid is held by springs to other solids and
 * anchored only within dx/2 of a wall, so over an open neck it would be
 * an elastic net moving with the flow, not a fixed device. th.held and
 * th.x_held are attached to the solver (they follow removals; inserted
 * particles are not held) and so are in checkpoints.
 *
 * Stability (doc/thrombus_stability.md has the measurements): a clot in a
 * fast flow needs, besides the flow's CFL,
 *     dt <= 2 / sqrt(Lambda) ~ 0.158 sqrt(m / (k_e dx))    springs
 *     U dx / nu_s <= Re_s, Re_s <= 5                        clot viscosity
 *     dt <= 0.1 h^2 / nu_s = 0.1 (h / dx)^2 Re_s dx / U      its viscous limit
 * with m the particle mass (rho dx^3), k_e dx the bond stiffness, U the
 * largest speed, Lambda the network's Gershgorin bound (sph_springs.h: the
 * value is that of the bulk of the lattice at h = 1.3 dx). The second is a
 * condition on nu_s, not on dt: with the fluid's nu on the solids (desc.
 * solid_re < 0, the thesis's reading) the injured pipe (at CFL 0.25 and
 * at the old cap 0.1) and a 2D channel with a pre-built clot (tests/
 * test_thrombus_stability.c; U dx / nu = 150 - 300; CFL 0.25, 0.1, 0.05)
 * ran away, the energy coming from the projection and the shift's
 * velocity correction next to the clot, not from the springs, the anchors
 * or the bonding (each ruled out by a run without it). A solid held still beside a flow that passes it
 * at U is a velocity jump over one spacing, at a shear rate ~ U / dx; the
 * viscosity damps grid-scale noise at ~ nu (pi / dx)^2, and the two
 * balance at U dx / nu ~ pi^2 ~ 10. Measured: Re_s 2, 3, 5 held to 1 s,
 * 7 failed at 0.97 s, 10 at 0.17 s (2D, 20 across, Xu); the default 3. The
 * third limit is then a Courant number U dt / dx <= 0.51 (h = 1.3 dx) or
 * 0.60 (h = 1.41 dx), above the solver's 0.25, so it binds only for a
 * desc.cfl above it: no clot CFL cap is needed (desc.cfl_solid, 0.1 until
 * now, is off by default; in the 2D case the old treatment failed at it
 * too). Nor does a smaller dt help: with Xu shifting the 2D case with nu_s
 * failed at CFL 0.1 and 0.05 and held at 0.25 - 0.5. Not covered: a stiff clot (E = 2000 Pa at dx = 1.25 mm) still fails
 * in the 2D channel at any CFL, with or without nu_s, by a void opening
 * next to the wall (a particle left without neighbours: the PPE gets a
 * second null space and CG diverges) or a solid particle pushed through
 * the wall (the injured pipe at E = 20, 200 and 2000 Pa holds to 0.4 s).
 *
 * Deposition against shear (desc.tau_dep, beyond the thesis; off by
 * default): with tau_dep > 0 a fluid particle above C_bp* turns solid only
 * where mu SSR < tau_dep, mu = rho nu the blood's viscosity and SSR =
 * sqrt(2 D:D) of u^n on the step's lists (sph_isph_velocity_gradient, into
 * th.ssr), at the switch (ACTION 10); a particle above C_bp* where the
 * stress is higher stays fluid, keeps its species and may turn solid later
 * where the stress is lower. The SSR of one step next to a clot is noisy
 * (on the step a particle's changes by 38 % from one step to the next, the
 * median over the front's new solids, bench/bfs_tip.c), so a particle above
 * C_bp* waits for a dip: desc.t_dep > 0 compares instead the exponential
 * mean along its path, m += (1 - exp(-dt / t_dep)) (SSR - m), updated at
 * each switch from t_clot on (th.ssr_avg; a particle's first value is its
 * SSR then). It is the deposition-versus-removal rule of
 * thrombus-growth models: bound platelets stick only where the flow's
 * stress on them is below what their bonds hold. Why here: on the step
 * (examples/bfs.c, doc/bfs_clot.md "A shear limit on new solids") the
 * thesis's rule lets the clot's front run along the wall to the outlet,
 * and the shear on the blood at the front grows as it goes
 * (bench/bfs_tip.c). tests/test_thrombus_dep.c checks the switched set
 * against the analytic shear of a channel flow.
 *
 * Earlier approaches (the species still run if desc.species, but nothing
 * switches by species): a particle that comes within act_dist of the
 * injured wall is activated for good; then SPH_THROMBUS_VISCOUS: its
 * viscosity becomes visc_factor nu (thesis: 50 or 100);
 * SPH_THROMBUS_AGGREGATION: activated particles within 2h of each other
 * are joined by springs F = k_ag (l0 - d_ij) xhat_ij [N] (thesis eq. 4.15,
 * k_ag = 0.005 N/m), and those within dx/2 of a wall anchor to it: the
 * network of the final model with k = k_ag instead of k_e dx and distance
 * instead of C_bp as the trigger. The thesis leaves l0_ag and the
 * threshold open; its literal reading, every activated pair within 2h
 * pulled to l0 = dx, was tried here: the lattice collapses on itself
 * against the PPE and the run blows up within ~100 steps even at the 2e-6 s
 * its spring limit allowed, so l0 is the distance at bonding (desc.rest)
 * as in the final model.
 *
 * Units SI; masses m_i = rho V_i [kg] (in 2D a particle stands for a slab
 * of depth dx: m_i = rho V_i dx, so that k_e dx and k_ag keep their 3D
 * meaning); concentrations as sph_species.h.
 * Memory: init allocates the species and the amplification for the
 * solver's capacity (s.cap: their mirror rows hold the mirrors' copies), the
 * flags, masses, foot points and work arrays for its fluid rows (s.n_max),
 * and attaches the per-particle ones to the solver (they follow
 * open-boundary removals and insertions); th.ssr and th.ssr_avg are
 * remapped by the step instead (not attached, so older checkpoints still
 * load; th.ssr_avg and th.t_avg are records of their own, sph_restart.h,
 * so a restart continues the path mean); free releases them.
 * Errors: status codes of the parts, with th.err (sph_status.h; the
 * solver's s.err.msg and index are carried over when the solver failed).
 *
 * History: 2026-12 first version; 2026-12 on the solver's face, dt limits
 * through sph_isph_limit_dt, th.err replaces th.msg; 2026-12 the clot
 * viscosity (desc.solid_re, th.nu_solid, th.dt_solid) in place of the
 * clot CFL cap (desc.cfl_solid now off by default); 2026-12 stages
 * (desc.t_species, desc.t_clot); 2026-12 held particles (desc.held,
 * desc.held_th); 2026-12 held solids keep the blood's viscosity;
 * 2026-12 th.ssr, deposition against shear (desc.tau_dep).
 */
#ifndef SPH_THROMBUS_H
#define SPH_THROMBUS_H

#ifndef SPH_ISPH_H
#include "sph_isph.h"
#endif
#ifndef SPH_SPECIES_H
#include "sph_species.h"
#endif
#ifndef SPH_SPRINGS_H
#include "sph_springs.h"
#endif
#if !defined(SPH_ISPH_H) || !defined(SPH_SPECIES_H) || !defined(SPH_SPRINGS_H)
#error "sph_thrombus.h needs sph_isph.h, sph_species.h and sph_springs.h"
#endif

enum {
    SPH_THROMBUS_SPRINGS = 0,     /* final model (4.3.3) */
    SPH_THROMBUS_VISCOUS = 1,     /* first approach (4.3.1) */
    SPH_THROMBUS_AGGREGATION = 2, /* second approach (4.3.2) */
    SPH_THROMBUS_NONE = 3         /* healthy run: species only */
};

/* E / k_e of the stress-free lattice bonded within 2h = 2.6 dx (h = 1.3 dx),
 * from its elastic constants; tests/test_springs.c measures 27.7 +- 0.75
 * on bonded cubes in tension. The thesis's 6.31 is for its own lattice. */
#define SPH_THROMBUS_E_OVER_KE 28.08

typedef struct sph_thrombus_desc {
    int model;            /* SPH_THROMBUS_* (0: springs) */
    const sph_species_params *sp; /* NULL: sph_species_params_default */
    int species;          /* 0: species transported (default); -1: off (a
                             springs case then switches only what the
                             caller marks in th.solid) */
    int injured_region;   /* wall region tag of the injury (< 0: none; 0 is
                             a valid tag, so give -1 for none) */
    double E;             /* [Pa] clot Young's modulus (0: 200, BFS 4.4) */
    double E_over_ke;     /* [-] (0: SPH_THROMBUS_E_OVER_KE) */
    int rest;             /* SPH_SPRINGS_REST_* (0: the distance at bonding) */
    int no_spring_dt;     /* 1: leave the springs out of the dt control (the
                             naive variant, to show it fail) */
    double act_dist;      /* [m] activation distance to the injured wall,
                             viscous / aggregation (0: dx) */
    double visc_factor;   /* [-] viscous model (0: 100) */
    double k_ag;          /* [N/m] aggregation (0: 0.005) */
    double cfl_solid;     /* [-] > 0: Umax dt / dx cap while any particle is
                             solid or activated (0 or < 0: none, the
                             solver's CFL; the solid viscosity below is what
                             holds the clot, doc/thrombus_stability.md) */
    double solid_re;      /* [-] springs model: the clot's grid Reynolds
                             number Re_s; solid particles get the viscosity
                             nu_s = max(nu, Umax dx / Re_s) (0: 3; < 0: off,
                             solids keep the fluid's nu: the old treatment;
                             Re_s >= 7 ran away, see Stability) */
    double amp_dist;      /* [m] > 0: the thrombin amplification of the
                             species parameters acts only within this
                             distance of the injured wall (at most 2h, the
                             mirrors' reach); 0: wherever its rule says */
    int amp_front;        /* with amp_dist > 0, the amplification also
                             acts within 2h of solid particles (the clot's
                             surface, where its platelets make thrombin),
                             so the amplified region moves with the clot:
                             1: of any solid; 2: of the solids bonded,
                             through bonds, to one within amp_dist of the
                             injury (no emboli, no other clot); 0: the
                             injury's neighbourhood only */
    int (*amp_mask)(void *ctx, const double x[3]); /* non-NULL: the
                             amplification acts only where it returns
                             nonzero (a region of the case, e.g. below the
                             step's edge), on top of the rules above */
    void *amp_ctx;        /* its first argument */
    double t_species;     /* [s] stages (Stages above): species transported
                             from this time on (0: from the start) */
    double t_clot;        /* [s] trigger, amplification and the switch to
                             solid from this time on (0: from the start) */
    const unsigned char *held; /* [s.n at init] 1: the particle is held
                             (Held particles above; copied at init); NULL:
                             none */
    double held_th;       /* [mol/m^3] > 0: the held particles' thrombin
                             from t_species on; 0: theirs transported as any
                             other particle's */
    double tau_dep;       /* [Pa] springs model, > 0: a fluid particle turns
                             solid only where the flow's shear stress on it,
                             mu SSR, is below this (Deposition below; not in
                             the thesis); 0: off, C_bp alone (the thesis) */
    double t_dep;         /* [s] > 0: tau_dep compares the stress averaged
                             along the particle's path over this time (an
                             exponential mean, th.ssr_avg); 0: this step's */
} sph_thrombus_desc;

typedef struct sph_thrombus {
    sph_thrombus_desc d;
    sph_species_params sp;
    sph_isph *s;              /* the solver (not owned) */
    sph_springs net;
    double (*c)[SPH_NSPECIES];/* [cap] species (fluid rows, then mirrors) */
    unsigned char *solid;     /* [n_max] 1: solid (springs) or activated */
    double (*cw)[SPH_NSPECIES];/* [n_max] work */
    double *m, *cbp;          /* [n_max] mass [kg], C_bp */
    double *amp;              /* [cap] amplification (fluid rows, then mirrors) */
    double *ssr;              /* [n_max] [1/s] shear strain rate of the last
                                 step's amplification (u^n at its start; 0
                                 where none was evaluated); follows removals */
    double *ssr_avg;          /* [n_max] [1/s] its mean over desc.t_dep (< 0:
                                 none yet); follows removals */
    double t_avg;             /* [s] the time of its last update (s.t) */
    double (*foot)[3];        /* [n_max] anchor foot points (NaN: none) */
    int *grp;                 /* [2 n_max] work: group roots, their flags */
    unsigned char *held;      /* [n_max] 1: held (desc.held; NULL: none) */
    double (*x_held)[3];      /* [n_max] [m] their positions at init */
    int n_held;               /* held particles at init */
    double nu0;               /* [m^2/s] the fluid's viscosity */
    sph_species_diffusion_desc dd;
    /* Figures of the last step. */
    int n_solid;              /* solid / activated particles */
    double occluded;          /* [-] their volume over the fluid's */
    double lo[3], hi[3];      /* [m] the solids' bounding box */
    long n_bonds, n_anchors, broken; /* broken: total since init */
    double dt_springs, dt_species;   /* [s] limits of the last step */
    double nu_solid, dt_solid;       /* [m^2/s] the solids' viscosity of the
                                        last step, [s] its viscous limit */
    sph_error err;            /* the last failure (sph_status.h) */
} sph_thrombus;

static inline void sph_thrombus_free(sph_thrombus *th)
{
    sph_springs_free(&th->net);
    free(th->c); free(th->solid); free(th->cw); free(th->m); free(th->amp);
    free(th->ssr); free(th->ssr_avg); free(th->cbp); free(th->foot); free(th->grp); free(th->held);
    free(th->x_held);
    memset(th, 0, sizeof *th);
}

static inline int sph_thrombus_init(sph_thrombus *th, const sph_thrombus_desc *d, sph_isph *s)
{
    sph_springs_desc sd;
    double cin[SPH_NSPECIES];
    unsigned char zero = 0;
    double zero3[3] = {0, 0, 0};
    size_t cap, nf;
    int i, st;
    memset(th, 0, sizeof *th);
    th->d = *d;
    th->s = s;
    if (d->sp) th->sp = *d->sp;
    else sph_species_params_default(&th->sp);
    if (!(th->d.E > 0)) th->d.E = 200.0;
    if (!(th->d.E_over_ke > 0)) th->d.E_over_ke = SPH_THROMBUS_E_OVER_KE;
    if (!(th->d.act_dist > 0)) th->d.act_dist = s->d.dx;
    if (!(th->d.visc_factor > 0)) th->d.visc_factor = 100.0;
    if (!(th->d.k_ag > 0)) th->d.k_ag = 0.005;
    if (th->d.solid_re == 0) th->d.solid_re = 3.0;
    if (th->d.model < 0 || th->d.model > SPH_THROMBUS_NONE || !(th->d.held_th >= 0) ||
        (st = sph_species_params_check(&th->sp)) != SPH_OK)
        return sph_error_set(&th->err, SPH_ERR_ARG, -1, "thrombus: init: bad desc (model %d, "
                             "held_th %g) or species parameters", th->d.model, th->d.held_th);
    if (!(th->d.tau_dep >= 0) || !(th->d.t_dep >= 0))
        return sph_error_set(&th->err, SPH_ERR_ARG, -1, "thrombus: init: tau_dep %g Pa, t_dep %g s "
                             "(>= 0; 0: off, this step's stress)", th->d.tau_dep, th->d.t_dep);
    if (th->d.amp_front < 0 || th->d.amp_front > 2)
        return sph_error_set(&th->err, SPH_ERR_ARG, -1, "thrombus: init: amp_front %d (0, 1 or 2)",
                             th->d.amp_front);
    /* amplification is kept by the injured wall's mirrors, which reach 2h:
     * a wider amp_dist would silently act as 2h */
    if (th->d.amp_dist > 2.0 * s->h * (1 + 1e-9))
        return sph_error_set(&th->err, SPH_ERR_ARG, -1, "thrombus: init: amp_dist %g m beyond the "
                             "mirrors' reach 2h = %g m (0: wherever the rule says)",
                             th->d.amp_dist, 2.0 * s->h);
    th->nu0 = s->d.nu;
    /* c and amp hold the mirrors' copies (sph_isph_mirror_copy) and have the
     * solver's capacity; the rest hold fluid rows only (the attached ones
     * follow insertions up to n_max) */
    cap = (size_t)s->cap;
    nf = (size_t)s->n_max;
    th->c = (double (*)[SPH_NSPECIES])calloc(cap, sizeof *th->c); th->solid = (unsigned char *)calloc(nf, 1);
    th->cw = (double (*)[SPH_NSPECIES])calloc(nf, sizeof *th->cw); th->m = (double *)calloc(nf, sizeof *th->m);
    th->amp = (double *)calloc(cap, sizeof *th->amp); th->cbp = (double *)calloc(nf, sizeof *th->cbp);
    th->ssr = (double *)calloc(nf, sizeof *th->ssr); th->ssr_avg = (double *)malloc(nf * sizeof *th->ssr_avg);
    th->foot = (double (*)[3])malloc(nf * sizeof *th->foot);
    th->grp = (int *)malloc(2 * nf * sizeof *th->grp);
    if (!th->c || !th->solid || !th->cw || !th->m || !th->amp || !th->ssr || !th->ssr_avg || !th->cbp ||
        !th->foot || !th->grp) {
        sph_thrombus_free(th);
        return sph_error_set(&th->err, SPH_ERR_NOMEM, -1, "thrombus: init: out of memory for "
                             "%zu rows", cap);
    }
    if (d->held) {
        th->held = (unsigned char *)calloc(nf, 1);
        th->x_held = (double (*)[3])calloc(nf, sizeof *th->x_held);
        if (!th->held || !th->x_held) {
            sph_thrombus_free(th);
            return sph_error_set(&th->err, SPH_ERR_NOMEM, -1, "thrombus: init: out of memory for "
                                 "%zu held rows", nf);
        }
        for (i = 0; i < s->n; i++) {
            th->held[i] = d->held[i] != 0;
            memcpy(th->x_held[i], s->x[i], sizeof *th->x_held);
            th->n_held += th->held[i];
        }
    }
    for (i = 0; i < (int)nf; i++) th->ssr_avg[i] = -1;
    for (i = 0; i < s->n; i++) sph_species_init(&th->sp, th->c[i]);
    sph_species_inflow(&th->sp, cin);
    if ((st = sph_isph_attach(s, th->c, sizeof *th->c, cin)) != SPH_OK ||
        (st = sph_isph_attach(s, th->solid, 1, &zero)) != SPH_OK ||
        (th->held && (st = sph_isph_attach(s, th->held, 1, &zero)) != SPH_OK) ||
        (th->held && (st = sph_isph_attach(s, th->x_held, sizeof *th->x_held, zero3)) != SPH_OK)) {
        sph_thrombus_free(th);
        return sph_error_set(&th->err, st, -1, "thrombus: init: %s", s->err.msg);
    }
    /* Solid particles are shifted like the others. Exempting them
     * from the shift was tried in examples/injury_pipe.c at
     * dx = 2.5 mm: the aggregation run then failed at t = 0.14 s (a
     * runaway of fluid particles beside the unshifted clot) instead of
     * holding to 0.4 s, and the thrombus run failed at 0.18 s instead of
     * 0.24 s. */
    memset(&sd, 0, sizeof sd);
    sd.dx = s->d.dx;
    sd.h = s->h;
    sd.k_e = th->d.model == SPH_THROMBUS_AGGREGATION ? th->d.k_ag / s->d.dx
                                                     : th->d.E / th->d.E_over_ke;
    sd.rest = th->d.rest;
    /* dx/2 inclusive: a lattice fill puts its first layer at exactly dx/2 */
    sd.anchor_dist = 0.5 * s->d.dx * (1 + 1e-9);
    sd.dom = *sph_isph_domain(s);
    st = sph_springs_init(&th->net, &sd);
    if (st != SPH_OK) {
        sph_thrombus_free(th);
        return sph_error_set(&th->err, st, -1, "thrombus: init: spring network: %s",
                             sph_status_str(st));
    }
    memset(&th->dd, 0, sizeof th->dd);
    th->dd.dom = *sph_isph_domain(s);
    th->dt_springs = th->dt_species = th->dt_solid = HUGE_VAL;
    th->nu_solid = th->nu0;
    return SPH_OK;
}

/* Activation of the earlier approaches: a particle closer than act_dist to
 * the injured wall (its mirror across that wall is at twice the distance). */
static inline void sph__thrombus_activate(sph_thrombus *th)
{
    sph_isph *s = th->s;
    int k;
    if (th->d.injured_region < 0) return;
    for (k = 0; k < s->nm; k++) {
        int i, a, region;
        double r2 = 0;
        sph_isph_mirror_info(s, k, &i, NULL, &region, NULL);
        if (region != th->d.injured_region) continue;
        for (a = 0; a < 3; a++) r2 += (s->x[i][a] - s->x[s->n + k][a]) * (s->x[i][a] - s->x[s->n + k][a]);
        if (r2 < 4.0 * th->d.act_dist * th->d.act_dist) th->solid[i] = 1;
    }
}

/* Foot points of the solids on no-slip walls within the anchor distance:
 * the mid point between a particle and its mirror (nearest wall kept). */
static inline void sph__thrombus_feet(sph_thrombus *th)
{
    sph_isph *s = th->s;
    int i, k, a;
    double best;
    for (i = 0; i < s->n; i++) th->foot[i][0] = th->foot[i][1] = th->foot[i][2] = NAN;
    for (k = 0; k < s->nm; k++) {
        double r2 = 0, f[3];
        int cond;
        sph_isph_mirror_info(s, k, &i, &cond, NULL, f);
        if (!th->solid[i] || cond != SPH_MESH_ADHERENCE) continue;
        for (a = 0; a < 3; a++) r2 += 4.0 * (s->x[i][a] - f[a]) * (s->x[i][a] - f[a]);
        best = HUGE_VAL;
        if (th->foot[i][0] == th->foot[i][0])
            for (best = 0, a = 0; a < 3; a++)
                best += 4.0 * (s->x[i][a] - th->foot[i][a]) * (s->x[i][a] - th->foot[i][a]);
        if (r2 < best)
            for (a = 0; a < 3; a++) th->foot[i][a] = f[a];
    }
}

/* Lowers dt to a limit of the model through sph_isph_limit_dt: before
 * sph_isph_begin the cap of the step to come (last step's figures), after
 * it this step's dt (new bonds, a higher amplification). A fixed dt above
 * it is refused. */
static inline int sph__thrombus_cap_dt(sph_thrombus *th, double lim, const char *what)
{
    sph_isph *s = th->s;
    if (!(lim > 0) || !(lim < HUGE_VAL) || (s->begun && !(s->dt > lim))) return SPH_OK;
    if (s->d.dt_fixed > 0 && s->d.dt_fixed > lim)
        return sph_error_set(&th->err, SPH_ERR_UNSTABLE, -1, "thrombus: step %ld (t = %g s): "
                             "fixed dt %g s above the %s limit %g s", s->step, s->t,
                             s->d.dt_fixed, what, lim);
    sph_isph_limit_dt(s, lim, what);
    return SPH_OK;
}

/* The stages (desc.t_species, desc.t_clot) at the step's start time. */
static inline int sph__thrombus_species_on(const sph_thrombus *th)
{
    return th->d.species >= 0 && th->s->t >= th->d.t_species * (1 - 1e-12);
}
static inline int sph__thrombus_clot_on(const sph_thrombus *th)
{
    return th->s->t >= th->d.t_clot * (1 - 1e-12);
}

/* Species: mirrors, amplification, diffusion and sources over dt. */
static inline int sph__thrombus_species(sph_thrombus *th)
{
    sph_isph *s = th->s;
    int i, k, st, n = s->n;
    sph_error err;
    double amax = 1;
    const int64_t *nbs;
    const int *nb;
    /* zero flux everywhere, thrombin at C_w on the injured wall
     * (sph_species_mirror's two conditions) */
    sph_isph_mirror_copy(s, sizeof *th->c, th->c);
    if (th->d.injured_region >= 0 && sph__thrombus_clot_on(th))
        sph_isph_mirror_dirichlet(s, th->d.injured_region, &th->c[0][SPH_TH], SPH_NSPECIES,
                                  th->sp.c_wall_th);
    for (i = 0; i < n + s->nm; i++) th->amp[i] = 1.0;
    if (th->sp.amp_mode != SPH_SPECIES_AMP_NONE && sph__thrombus_clot_on(th)) {
        st = sph_isph_velocity_gradient(s);
        if (st != SPH_OK) return st;
        for (i = 0; i < n; i++) {
            th->ssr[i] = sph_species_ssr((const double (*)[3])s->G[i]);
            th->amp[i] = sph_species_amplification(&th->sp, th->ssr[i]);
            if (th->amp[i] > amax) amax = th->amp[i];
        }
        if (th->d.amp_dist > 0) { /* keep it only next to the injury */
            double r2max = 4.0 * th->d.amp_dist * th->d.amp_dist;
            for (i = 0; i < n; i++) th->cbp[i] = 0; /* work: 1 = near the injury */
            for (k = 0; k < s->nm; k++) {
                int a, j, region;
                double r2 = 0;
                sph_isph_mirror_info(s, k, &j, NULL, &region, NULL);
                if (region != th->d.injured_region) continue;
                for (a = 0; a < 3; a++) r2 += (s->x[j][a] - s->x[n + k][a]) * (s->x[j][a] - s->x[n + k][a]);
                if (r2 < r2max) th->cbp[j] = 1;
            }
            if (th->d.amp_front) { /* the clot's surface: a solid and its fluid neighbours */
                const int64_t *fs;
                const int *fl;
                int64_t q;
                int *root = th->grp, *hurt = th->grp + n;
                sph_isph_neighbours(s, &fs, &fl);
                if (th->d.amp_front == 2) { /* groups through bonds; those with a solid at the injury */
                    if (sph_springs_groups(&th->net, n, root, NULL) != SPH_OK)
                        return sph_error_set(&th->err, SPH_ERR_ARG, -1, "thrombus: a bond beyond the "
                                             "%d particles at step %ld", n, s->step);
                    for (i = 0; i < n; i++) hurt[i] = 0;
                    for (i = 0; i < n; i++)
                        if (th->solid[i] && th->cbp[i] == 1) hurt[root[i]] = 1;
                }
                for (i = 0; i < n; i++) {
                    if (!th->solid[i] || (th->d.amp_front == 2 && !hurt[root[i]])) continue;
                    th->cbp[i] = 1;
                    for (q = fs[i]; q < fs[i + 1]; q++)
                        if (fl[q] < n) th->cbp[fl[q]] = 1;
                }
            }
            for (i = 0, amax = 1; i < n; i++) {
                if (th->cbp[i] == 0) th->amp[i] = 1.0;
                if (th->amp[i] > amax) amax = th->amp[i];
            }
        }
        if (th->d.amp_mask)
            for (i = 0, amax = 1; i < n; i++) {
                if (th->amp[i] != 1.0 && !th->d.amp_mask(th->d.amp_ctx, s->x[i])) th->amp[i] = 1.0;
                if (th->amp[i] > amax) amax = th->amp[i];
            }
        sph_isph_mirror_copy(s, sizeof *th->amp, th->amp);
    }
    th->dt_species = sph_species_diffusion_dt(&th->sp, &th->dd, amax);
    st = sph__thrombus_cap_dt(th, th->dt_species, "species diffusion");
    if (st != SPH_OK) return st;
    sph_isph_neighbours(s, &nbs, &nb);
    st = sph_species_transport_step(&th->sp, &th->dd, n, (const double (*)[3])s->x, s->V,
                                    th->amp, th->c, nbs, nb, s->dt, th->cw, &err);
    if (st != SPH_OK)
        return sph_error_set(&th->err, st, err.index, "thrombus: species at step %ld (t = %g s): "
                             "%.180s", s->step, s->t, err.msg);
    return SPH_OK;
}

/* The clot's viscosity (springs model, desc.solid_re = Re_s > 0): solid
 * particles get nu_s = max(nu, Umax dx / Re_s), Umax the largest speed of
 * u^n, the others (and held solids: Held particles above) the fluid's
 * nu; the Morris viscous term pairs them with (nu_i + nu_j), so the
 * fluid's first layer on the clot sees about half of it. nu_s's viscous
 * limit 0.1 h^2 / nu_s goes into th.dt_solid (and the dt control). Why:
 * doc/thrombus_stability.md and "Stability" at the top. */
static inline int sph__thrombus_solid_viscosity(sph_thrombus *th)
{
    sph_isph *s = th->s;
    int i, n = s->n, any = 0;
    double u2 = 0, nus;
    for (i = 0; i < n; i++) {
        double v = s->u[i][0] * s->u[i][0] + s->u[i][1] * s->u[i][1] + s->u[i][2] * s->u[i][2];
        if (v > u2) u2 = v;
        any |= th->solid[i] && !(th->held && th->held[i]);
    }
    nus = sqrt(u2) * s->d.dx / th->d.solid_re;
    if (nus < th->nu0) nus = th->nu0;
    for (i = 0; i < n; i++) s->nuv[i] = th->solid[i] && !(th->held && th->held[i]) ? nus : th->nu0;
    th->nu_solid = nus;
    th->dt_solid = any && nus > 0 ? 0.1 * s->h * s->h / nus : HUGE_VAL;
    return SPH_OK;
}

/* Held particles (desc.held) after the step: back to their positions at
 * init, u = 0, thrombin at held_th if the species stage was on (sp_on, at
 * the step's start). */
static inline void sph__thrombus_hold(sph_thrombus *th, int sp_on)
{
    sph_isph *s = th->s;
    int i;
    for (i = 0; th->held && i < s->n; i++) {
        if (!th->held[i]) continue;
        memcpy(s->x[i], th->x_held[i], sizeof *th->x_held);
        s->u[i][0] = s->u[i][1] = s->u[i][2] = 0;
        if (sp_on && th->d.held_th > 0) th->c[i][SPH_TH] = th->d.held_th;
    }
}

/* Remaps the network after the solver's removals / insertions. */
static inline int sph__thrombus_remap(sph_thrombus *th)
{
    int i, st;
    if (!th->s->remapped) return SPH_OK;
    /* th.ssr and ssr_avg are not attached (a checkpoint keeps the arrays it
     * had, so older ones still load): remapped through two work columns,
     * inserted rows 0 and -1 (none yet) */
    for (i = 0; i < th->s->n; i++) th->cw[i][0] = 0, th->cw[i][1] = -1;
    for (i = 0; i < th->s->n_old; i++)
        if (th->s->new_of_old[i] >= 0) {
            th->cw[th->s->new_of_old[i]][0] = th->ssr[i];
            th->cw[th->s->new_of_old[i]][1] = th->ssr_avg[i];
        }
    for (i = 0; i < th->s->n; i++) th->ssr[i] = th->cw[i][0], th->ssr_avg[i] = th->cw[i][1];
    st = sph_springs_remap(&th->net, th->s->n_old, th->s->new_of_old);
    sph_isph_remap_reset(th->s);
    return st;
}

static inline int sph_thrombus_step(sph_thrombus *th)
{
    sph_isph *s = th->s;
    int i, a, st, n, sp_on = sph__thrombus_species_on(th);
    double (*f)[3];
    const int64_t *nbs;
    const int *nb;
    sph_error_clear(&th->err);
    /* the step's caps from the last step's figures */
    st = sph__thrombus_cap_dt(th, th->dt_species, "species diffusion");
    if (st == SPH_OK && !th->d.no_spring_dt) st = sph__thrombus_cap_dt(th, th->dt_springs, "spring");
    if (st == SPH_OK) st = sph__thrombus_cap_dt(th, th->dt_solid, "solid viscosity");
    if (st == SPH_OK && th->n_solid > 0 && th->d.cfl_solid > 0 && s->umax > 0)
        st = sph__thrombus_cap_dt(th, th->d.cfl_solid * s->d.dx / s->umax, "CFL solid");
    if (st != SPH_OK) return st;
    for (a = 0; a < 2; a++) { /* a stage starts on a step's start */
        double ts = a ? th->d.t_clot : th->d.t_species;
        if (ts > s->t * (1 + 1e-12) && !(s->d.dt_fixed > 0)) sph_isph_limit_dt(s, ts - s->t, "stage");
    }
    st = sph_isph_begin(s);
    if (st == SPH_OK) st = sph__thrombus_remap(th);
    if (st != SPH_OK) return sph_error_set(&th->err, st, s->err.index, "thrombus: %s", s->err.msg);
    n = s->n;
    f = sph_isph_force(s);
    sph_isph_neighbours(s, &nbs, &nb);
    sph_isph_masses(s, th->m);
    /* ACTIONS 10-11 (of the previous step's positions and species). */
    if ((th->d.model == SPH_THROMBUS_VISCOUS || th->d.model == SPH_THROMBUS_AGGREGATION) &&
        sph__thrombus_clot_on(th))
        sph__thrombus_activate(th);
    if (th->d.model == SPH_THROMBUS_SPRINGS || th->d.model == SPH_THROMBUS_AGGREGATION) {
        int64_t r;
        for (i = 0; i < n; i++) th->cbp[i] = th->c[i][SPH_BP];
        if (th->d.model == SPH_THROMBUS_SPRINGS && th->d.species >= 0 && sph__thrombus_clot_on(th) &&
            th->d.tau_dep > 0) { /* Deposition against shear: no new solid where mu SSR >= tau_dep */
            double mu = s->d.rho * th->nu0, w = 1.0;
            if ((st = sph_isph_velocity_gradient(s)) != SPH_OK)
                return sph_error_set(&th->err, st, s->err.index, "thrombus: %s", s->err.msg);
            if (th->d.t_dep > 0) w = s->t > th->t_avg ? 1.0 - exp(-(s->t - th->t_avg) / th->d.t_dep) : 0.0;
            th->t_avg = s->t;
            for (i = 0; i < n; i++) {
                double *m = th->ssr_avg + i;
                th->ssr[i] = sph_species_ssr((const double (*)[3])s->G[i]);
                *m = *m < 0 ? th->ssr[i] : *m + w * (th->ssr[i] - *m);
                if (!th->solid[i] && !(mu * (th->d.t_dep > 0 ? *m : th->ssr[i]) < th->d.tau_dep))
                    th->cbp[i] = 0;
            }
        }
        if (th->d.model == SPH_THROMBUS_SPRINGS && th->d.species >= 0 && sph__thrombus_clot_on(th) &&
            sph_springs_switch(n, th->cbp, th->sp.c_bp_star, th->solid) < 0)
            return sph_error_set(&th->err, SPH_ERR_NAN, -1, "thrombus: NaN C_bp at step %ld "
                                 "(t = %g s)", s->step, s->t);
        r = sph_springs_bond_new_solids(&th->net, n, (const double (*)[3])s->x, th->solid,
                                        nbs, nb);
        if (r >= 0) {
            sph__thrombus_feet(th);
            r = sph_springs_anchor_new(&th->net, n, (const double (*)[3])s->x, th->solid,
                                       (const double (*)[3])th->foot);
        }
        if (r >= 0) r = sph_springs_break(&th->net, n, (const double (*)[3])s->x);
        if (r < 0)
            return sph_error_set(&th->err, (int)r, -1, "thrombus: spring network at step %ld "
                                 "(t = %g s): %s", s->step, s->t, sph_status_str((int)r));
        th->broken += (long)r;
    }
    /* ACTION 3 and the earlier models' terms. */
    if (th->d.model == SPH_THROMBUS_SPRINGS || th->d.model == SPH_THROMBUS_AGGREGATION) {
        st = sph_springs_force(&th->net, n, (const double (*)[3])s->x, th->m, 1, f);
        if (st == SPH_OK && !th->d.no_spring_dt)
            st = sph_springs_dt_limit(&th->net, n, (const double (*)[3])s->x, th->m, &th->dt_springs);
        if (st != SPH_OK)
            return sph_error_set(&th->err, st, -1, "thrombus: spring forces at step %ld (t = %g "
                                 "s): %s", s->step, s->t, sph_status_str(st));
        if (st == SPH_OK && th->d.model == SPH_THROMBUS_SPRINGS && th->d.solid_re > 0)
            st = sph__thrombus_solid_viscosity(th);
    } else if (th->d.model == SPH_THROMBUS_VISCOUS) {
        for (i = 0; i < n; i++)
            s->nuv[i] = th->solid[i] && !(th->held && th->held[i]) ? th->d.visc_factor * th->nu0 : th->nu0;
    }
    if (!th->d.no_spring_dt && (st = sph__thrombus_cap_dt(th, th->dt_springs, "spring")) != SPH_OK)
        return st;
    if ((st = sph__thrombus_cap_dt(th, th->dt_solid, "solid viscosity")) != SPH_OK) return st;
    /* ACTIONS 1-2, over the dt the springs left. */
    if (sph__thrombus_species_on(th)) {
        st = sph__thrombus_species(th);
        if (st != SPH_OK) return st;
    }
    /* ACTIONS 4-7. */
    st = sph_isph_finish(s);
    if (st == SPH_OK) st = sph__thrombus_remap(th);
    if (st != SPH_OK) return sph_error_set(&th->err, st, s->err.index, "thrombus: %s", s->err.msg);
    sph__thrombus_hold(th, sp_on);
    /* Figures. */
    th->n_solid = 0;
    for (a = 0; a < 3; a++) { th->lo[a] = HUGE_VAL; th->hi[a] = -HUGE_VAL; }
    for (i = 0; i < s->n; i++) {
        if (!th->solid[i]) continue;
        th->n_solid++;
        for (a = 0; a < 3; a++) {
            th->lo[a] = fmin(th->lo[a], s->x[i][a]);
            th->hi[a] = fmax(th->hi[a], s->x[i][a]);
        }
    }
    th->occluded = s->n ? (double)th->n_solid / s->n : 0.0;
    th->n_bonds = (long)th->net.nbond;
    th->n_anchors = (long)th->net.nanchor;
    return SPH_OK;
}

#endif /* SPH_THROMBUS_H */
