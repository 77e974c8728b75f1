/* sph_run.h - a case on the ISPH solver: the solver parameters every case
 * shares (range and help declared once, rows of the case's own table), the
 * solver's init with its messages and the walls file, one call per loop
 * iteration (the frame due now, the run's end, the step's dt cap at the
 * next output time, the step, its failure message or the progress line),
 * the loop's wall clock and CG figures, and the case's arrays freed at the
 * end. What is left to a case is its geometry, its physics and its own
 * outputs.
 *
 * Needs sph_case.h, sph_isph.h and sph_restart.h (and what they need) beside
 * it: the case layer (5), on top of sph_case.h, which stays solver-free (a
 * case on another solver uses it alone). Like sph_case.h it prints (through it)
 * and never exits; it keeps no globals and allocates only what it says.
 *
 * Use: a complete program (a decaying Taylor-Green box)
 *     #include "sph/sph_run.h"                 // first: sph_case.h sets _POSIX_C_SOURCE
 *     int main(int argc, char **argv)
 *     {
 *         const double L = 1e-3, U = 1e-3, k = 2 * SPH_KERNEL_PI / L;  // [m], [m/s], [1/m]
 *         sph_isph_desc d = {0};
 *         sph_isph s;
 *         sph_case cs;
 *         sph_run r = {0};                       // unbound parameters stay 0: not used
 *         sph_vtk_field f[2];
 *         int i, nx;
 *         sph_case_param P[] = {
 *             SPH_CASE_INT("nx", &nx, 16, 8, 400, "particles across [-]"),
 *             SPH_RUN_T_END(&r.t_end, 0.02, 10), SPH_RUN_NU(&d.nu, 1e-6),
 *             SPH_RUN_TOL(&d.ppe_tol, 1e-8), SPH_RUN_FRAMES(&r.frames, 2),   // tol= and coarse=
 *         };
 *         if (sph_case_args(&cs, "vortex", argc, argv, P, 6)) return cs.status;
 *         if (sph_run_start(&r, &cs, NULL)) return cs.status;   // out/vortex/, frame clock
 *         d.dim = 2; d.dx = L / nx; d.hi[0] = d.hi[1] = L; d.periodic[0] = d.periodic[1] = 1;
 *         if (sph_run_init(&r, &s, &d, nx * nx, NULL)) return sph_run_end(&r, "no run");
 *         for (i = 0; i < nx * nx; i++) {        // a lattice, the vortices' u
 *             double *x = s.x[i];
 *             x[0] = (i % nx + 0.5) * d.dx; x[1] = (i / nx + 0.5) * d.dx;
 *             s.u[i][0] = U * sin(k * x[0]) * cos(k * x[1]); s.u[i][1] = -U * cos(k * x[0]) * sin(k * x[1]);
 *         }
 *         f[0] = sph_vtk_vector("velocity", s.u[0]);
 *         f[1] = sph_vtk_column("pressure", s.psi, 1, s.d.rho);        // p = rho psi [Pa]
 *         sph_run_fields(&r, 2, f);
 *         do {
 *             // the case's own outputs at s.t (CSV rows on its clocks) go here
 *         } while (sph_run_step(&r));            // frame, t_end?, dt cap, step, progress
 *         return sph_run_end(&r, "Umax / exact %.4f, wall time %.2f s",
 *                            s.umax / (U * exp(-2 * k * k * d.nu * s.t)), sph_run_wall(&r));
 *     }
 * A case with its own step (a model, or species between sph_isph_begin and
 * sph_isph_finish) splits the call around it:
 *     do { ... } while (sph_run_go(&r) && sph_run_stepped(&r, sph_thrombus_step(&th), th.err.msg));
 *
 * Parameters: SPH_RUN_T_END, _NU, _RHO, _TOL, _CFL, _MIRRORS, _MAX_N,
 * _FRAMES, _H_DX, _ETA2, _SHIFT, _COARSE are rows for the case's sph_case_param
 * table with the name, range and help of every case, bound to the
 * variable given (a desc field: &d.nu, &d.ppe_tol; or the run's: &r.t_end,
 * &r.frames, &r.mirrors, &r.max_n, &r.shift) and the case's default. A
 * case whose range differs writes its own row under the same name.
 * SPH_RUN_TOL brings SPH_RUN_COARSE with it: coarse= sets the same desc's
 * ppe_coarse (0: the two-level PPE at 3 h, the default; -1: Jacobi alone;
 * else the aggregate side in h). The run's fields are used as follows (0
 * when the case has no such row, so the sph_run starts zeroed):
 *   t_end    [s] the run's end (sph_case_start);
 *   frames   a frame clock of interval t_end / frames (0: no frames);
 *   mirrors  [-] desc.mirror_cap = ceil(mirrors n) when the desc has none,
 *            and unless given, at least twice the particles of a 2h layer
 *            on the walls (a coarse dx needs more than mirrors x n),
 *            and "raise mirrors="
 *            after a capacity failure;
 *   shift    the choice xu|lind|none into desc.shift (xu leaves it);
 *   max_n    [-] for the case's sph_case_check_size.
 *
 * Checkpoints (SPH_RUN_RESTART(&r): the rows restart=, checkpoint=,
 * t_stop=; r.th: the case's thrombus model, saved and loaded with the
 * solver): one file holds the solver's state (sph_restart.h) and the run's:
 * the case's name and parameters, the frames written and their times, each
 * output clock's next time, each stream CSV's length, the CG figures and
 * the case's variables of sph_run_state.
 *   checkpoint=DT writes <out>/checkpoint.bin (sph_ckpt_save_mem: .tmp and
 *     rename, only the latest kept) at the first step end at or past each
 *     k DT, and at the end; it lands on no time of its own (no dt cap), so
 *     it leaves the run as it is.
 *   t_stop=T stops at the first step end at or past T with a checkpoint,
 *     the clocks staying t_end's: the run in parts is the run in one.
 *   restart=FILE is read whole at sph_run_start and refused (exit status
 *     2, before anything is written) when the file is not a checkpoint, is
 *     cut, corrupt or of another version (sph_restart.h's reason), is of
 *     another case or of other parameters (named); mirrors, max_n, tol,
 *     cfl and coarse may differ (a failed step asks for that: noted). t_end
 *     may be raised (a longer run) when every output clock keeps its
 *     interval (a case whose intervals are t_end / k is refused, named):
 *     the run goes on as one started with the new t_end, except that the
 *     rows and frame the old t_end wrote stay (bit for bit the same when
 *     the old t_end was on every clock's interval); a checkpoint older
 *     than this rule keeps its t_end. The case then
 *     builds and attaches as for a fresh run; the first sph_run_go loads
 *     the state (a misfit there, e.g. other attached arrays: exit status
 *     1). The folder keeps the earlier frames (listed again in the .pvd at
 *     their times; later ones removed), numbering and clocks go on. A
 *     stream CSV is cut back to its length at the checkpoint and continued
 *     (rows a lost part of the run wrote after it go; no header again; a
 *     missing file starts anew with its header), so that it is the
 *     uninterrupted run's; tables
 *     are written at the end as ever. The loop body's first pass, before
 *     the load, writes nothing (sph_run_due, sph_run_frame_due 0,
 *     sph_run_row a no-op): the checkpointed run wrote the rows at its time.
 *   Branches: a case that sets r.branch = "a|b" (parameters that act only
 *     from r.branch_t on, e.g. a model's switched on at that time) before
 *     sph_run_start lets a restart from a checkpoint at t <= branch_t
 *     change them (noted): a sweep over them continues one earlier state
 *     (a copy of its folder each, out= the copy); from a later checkpoint
 *     they must be the run's (refused, named).
 *   Last good state: before each step sph_run_go copies the state to
 *     memory (sph_restart_snapshot_*: always on; injury_pipe dx=2.5e-3,
 *     t_end=0.004 took 8.4 s with it and without, medians of 5; its cost is
 *     the memory of one more copy of the saved arrays); a failed step
 *     writes it to checkpoint_failed.bin, loads it back and writes
 *     last_good.vtu (the frame's fields), names the step and both files,
 *     exit status 1 ("last good frame kept" names the last regular frame).
 *
 * Walls: the case builds them into r.mesh (3D triangles) or r.mesh2d (2D
 * segments) after sph_run_start; sph_run_init hands them to the solver
 * (unless the desc already has walls) and writes walls.vtu for 3D walls;
 * sph_run_end frees them. Moving walls (r.walls_series = 1, set by the
 * case): each frame also writes walls_NNNN.vtu (N the frame's number) of
 * r.mesh as it is when sph_run_go writes the frame (the case keeps the
 * mesh at s.t: it moves the walls at the end of its step, or in the loop
 * body) with each triangle's velocity as cell data "wall_velocity" [m/s]
 * (mesh.vel), listed with the frame's time in walls.pvd (a series of its
 * own: ParaView opens both .pvd files and plays them together; a
 * restart lists the earlier walls files again at their frames' times).
 *
 * Files: sph_run_start adds walls.vtu, walls_NNNN.vtu, walls.pvd, checkpoint.bin, checkpoint_failed.bin
 * and last_good.vtu to the case's outputs (the files its
 * start removes from an earlier run). Frames hold s.n points at s.x with
 * the fields of sph_run_field / _fields (pointers into arrays that stay
 * put: the solver's, and the case's attached ones; a column of a table or
 * a scaled field through sph_vtk_column, flags through sph_vtk_flags).
 * sph_run_csv opens a stream CSV with its own clock (rows whole, as
 * sph_case.h writes them), sph_run_table a table written whole at the end;
 * sph_run_row appends to either, sph_run_end closes them before the
 * summary, so a failed close fails the run.
 *
 * The loop: sph_run_go writes the frame due at s.t, returns 0 at t_end,
 * once the case set r.halt (its stop rule: the end as at t_end) or
 * once c.status is set, else caps the coming step's dt at the next output
 * time (sph_isph_limit_dt, "output time") and returns 1; sph_run_stepped
 * takes the step's status and message: a failure is reported (exit status
 * 1, "raise mirrors=" where the case has mirrors: sph_run_check, also for
 * a model's init) and returns 0, else the CG iterations are counted
 * (r.cg_sum, r.cg_max) and the progress line printed. sph_run_step is both
 * around sph_isph_step. The case's own outputs go in the loop body before
 * the call, so they see the state at t = 0, after every step and at t_end;
 * an output tied to the frame's number asks sph_run_frame_due first. The
 * loop lands on t_end and on every output time (sph_case_dt_cap).
 *
 * Memory: sph_run_alloc (calloc, "out of memory" through sph_case_fail)
 * and sph_run_keep (an array the case got elsewhere, e.g. a fill's) hold
 * up to SPH_RUN_MAX_ARRAYS arrays; sph_run_end frees them, the walls and
 * the solver (the case frees its models). Nothing else is allocated.
 *
 * Face accessors (public fields of sph_isph read, nothing written):
 * sph_run_inlet_area (the velocity inlets' area, s.op's ports). Also
 * sph_run_attach: sph_isph_attach with its failure reported.
 *
 * The calls, in order: sph_case_args (the case's table with these rows),
 *   sph_run_start, the walls into r.mesh / r.mesh2d, sph_run_init,
 *   sph_run_alloc / _keep / _attach, sph_run_field(s), sph_run_csv, then
 *   sph_run_state, the loop (sph_run_step, or sph_run_go and sph_run_stepped;
 *   sph_run_due, sph_run_row, sph_run_frame_due), sph_run_table,
 *   sph_run_wall, sph_run_end.
 *
 * Configuration macros:
 *   SPH_RUN_MAX_FIELDS  fields a frame can hold (default 16)
 *   SPH_RUN_MAX_ARRAYS  arrays the run frees at the end (default 16)
 *   SPH_RUN_MAX_CSV     CSVs and tables of a run (default 4)
 *   SPH_RUN_MAX_STATE   case variables in a checkpoint (default 8)
 *
 * History: 2026-12 first version (what the examples repeated: the loop's
 * tail, the solver's init and its messages, the shared parameters, walls,
 * CSVs on clocks, the wall clock, the arrays freed at the end);
 * 2026-12 checkpoints, restart=, t_stop=, the last good state on failure;
 * 2026-12 r.halt (a case's stop rule); 2026-12 the moving walls as a
 * series (r.walls_series, walls_NNNN.vtu, walls.pvd).
 */
#ifndef SPH_RUN_H
#define SPH_RUN_H

#ifndef SPH_CASE_H
#include "sph_case.h"
#endif
#ifndef SPH_ISPH_H
#include "sph_isph.h"
#endif
#ifndef SPH_RESTART_H
#include "sph_restart.h"
#endif
#if !defined(SPH_CASE_H) || !defined(SPH_ISPH_H) || !defined(SPH_RESTART_H)
#error "sph_run.h needs sph_case.h, sph_isph.h and sph_restart.h (and what they need)"
#endif

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef SPH_RUN_MAX_FIELDS
#define SPH_RUN_MAX_FIELDS 16
#endif
#ifndef SPH_RUN_MAX_ARRAYS
#define SPH_RUN_MAX_ARRAYS 16
#endif
#ifndef SPH_RUN_MAX_CSV
#define SPH_RUN_MAX_CSV 4
#endif
#ifndef SPH_RUN_MAX_STATE
#define SPH_RUN_MAX_STATE 8
#endif

/* The shared rows: name, range and help here, variable and default the case's. */
#define SPH_RUN_T_END(var, def, hi) SPH_CASE_REAL("t_end", var, def, 0, hi, SPH_CASE_OPEN_LO, "simulated time [s]")
#define SPH_RUN_NU(var, def) SPH_CASE_REAL("nu", var, def, 0, 1, SPH_CASE_OPEN_LO, "kinematic viscosity [m^2/s]")
#define SPH_RUN_RHO(var, def) SPH_CASE_REAL("rho", var, def, 0, 1e5, SPH_CASE_OPEN_LO, "density [kg/m^3]")
/* SPH_RUN_TOL is two rows: tol= and coarse= (SPH_RUN_COARSE on the same desc's ppe_coarse; var: a
 * sph_isph_desc's &d.ppe_tol), so that every case with the PPE's tolerance can switch its preconditioner. */
#define SPH_RUN_TOL(var, def) \
    SPH_CASE_REAL("tol", var, def, 0, 1e-2, SPH_CASE_OPEN_LO, "PPE relative residual [-]"), \
    SPH_RUN_COARSE((double *)((char *)(var) - offsetof(sph_isph_desc, ppe_tol) + offsetof(sph_isph_desc, ppe_coarse)))
#define SPH_RUN_COARSE(var) \
    SPH_CASE_REAL("coarse", var, 0, -1, 100, 0, \
                  "PPE preconditioner: the two-level's aggregate side (0: 3; -1: Jacobi alone) [h]")
#define SPH_RUN_CFL(var, def) SPH_CASE_REAL("cfl", var, def, 0, 1, SPH_CASE_OPEN_LO, "Umax dt / dx [-]")
#define SPH_RUN_MIRRORS(var, def) \
    SPH_CASE_REAL("mirrors", var, def, 0.5, 50, 0, "mirror capacity per fluid particle [-]")
#define SPH_RUN_MAX_N(var, def) SPH_CASE_REAL("max_n", var, def, 1, 1e9, 0, "largest particle count to run [-]")
#define SPH_RUN_FRAMES(var, def) SPH_CASE_INT("frames", var, def, 0, 1000, "VTK frames after the initial one [-]")
#define SPH_RUN_H_DX(var, def) \
    SPH_CASE_REAL("h_dx", var, def, 1.1, 2.0, SPH_CASE_AUTO, "smoothing length / spacing [-] (0: 1.3 in 2D, 1.41 in 3D)")
#define SPH_RUN_ETA2(var) \
    SPH_CASE_REAL("eta2", var, 0.01, 0, 1, SPH_CASE_OPEN_LO, "eta^2 / h^2 of the Laplacian [-]")
#define SPH_RUN_SHIFT(var) \
    SPH_CASE_CHOICE("shift", var, 0, "xu|lind|none", "particle shifting: Xu, Lind (Fickian), none")
/* Three rows: restart=, checkpoint=, t_stop= (r: the sph_run). */
#define SPH_RUN_RESTART(r) \
    SPH_CASE_TEXT("restart", (r)->restart, sizeof (r)->restart, \
                  "continue from this checkpoint (of a run with the same parameters) [file]"), \
    SPH_CASE_REAL("checkpoint", &(r)->checkpoint, 0, 0, 1e9, 0, \
                  "checkpoint interval, out/<case>/checkpoint.bin [s] (0: none)"), \
    SPH_CASE_REAL("t_stop", &(r)->t_stop, 0, 0, 1e9, 0, \
                  "stop here with a checkpoint, t_end's clocks kept (a run in parts) [s] (0: t_end)")

typedef struct sph_run {
    /* the shared parameters the case binds (0: not a parameter of the case) */
    double t_end;     /* [s] */
    int frames;       /* frames after the initial one */
    double mirrors;   /* [-] mirror capacity per fluid particle */
    double max_n;     /* [-] largest particle count to run */
    int shift;        /* 0 xu, 1 lind, 2 none */
    char restart[1024]; /* a checkpoint to continue from ("": none) */
    double checkpoint;  /* [s] checkpoint interval (0: none) */
    double t_stop;      /* [s] stop there (0: at t_end) */
    sph_thrombus *th;   /* the case's thrombus model (NULL: none), saved and loaded with the solver */
    int halt;           /* set by the case (a stop rule met): the next sph_run_go ends the run as
                           t_end does (the checkpoint of checkpoint= / t_stop= written) */
    const char *branch; /* set by the case before sph_run_start: parameters ("a|b") that act only from
                           branch_t [s] on; a restart from a checkpoint at t <= branch_t may change them
                           (a sweep branching from one earlier state), a later one may not (NULL: none) */
    double branch_t;
    int walls_series;  /* set by the case: the walls move, each frame writes walls_NNNN.vtu (above) */
    /* the case's walls, built into one of them after sph_run_start */
    sph_mesh mesh;     /* 3D triangles */
    sph_mesh2d mesh2d; /* 2D segments */
    /* set by the calls */
    sph_case *c;
    sph_isph *s;      /* after sph_run_init */
    int clock;        /* the frame clock (-1: none) */
    int nf;
    sph_vtk_field f[SPH_RUN_MAX_FIELDS];
    int narr;
    void *arr[SPH_RUN_MAX_ARRAYS];
    int ncsv;
    sph_case_csv csv[SPH_RUN_MAX_CSV];
    int csv_clock[SPH_RUN_MAX_CSV]; /* -1: every step */
    int looping, stopped;
    double t0, wall;  /* [s] clock at the loop's start, its length once stopped */
    long cg_sum;      /* CG iterations over the steps taken */
    int cg_max;       /* the most of one step */
    /* checkpoints */
    int pending;      /* restart: rd holds the checked file, loaded by the first sph_run_go */
    sph_ckpt_reader rd;
    sph_ckpt_writer last;       /* the state before the coming step (in memory) */
    long last_step;             /* its step */
    double last_t;              /* [s] its time */
    long ck_next;               /* the next checkpoint is due at ck_next * checkpoint */
    long csv_len0[SPH_RUN_MAX_CSV]; /* restart: each stream CSV's bytes at the checkpoint */
    int ncsv0;
    int nstate;
    const char *state_name[SPH_RUN_MAX_STATE];
    void *state[SPH_RUN_MAX_STATE];
    size_t state_size[SPH_RUN_MAX_STATE];
    double t_end0, frame_every0; /* restart: the checkpoint's run's t_end, frame interval [s] */
    int nevery0;                /* restart: its clocks' intervals [s] (-1: not recorded, an older file) */
    double every0[SPH_CASE_MAX_CLOCKS];
    char params[4096];          /* the run's parameters as text: those a restart must repeat */
    char params_free[512];      /* those it may change (sph__run_free) */
    char params_branch[512];    /* r.branch's (as the checkpoint's time allows) */
    double frame_t[SPH_CASE_MAX_FRAMES];
    sph_vtk_series wall_ser;    /* walls.pvd (walls_series) */
    sph_vtk_frame *wall_frames; /* [SPH_CASE_MAX_FRAMES], allocated at the first walls frame */
} sph_run;

/* Rows a restart may change: the run's control, and the capacities and
 * tolerances a failed step asks to change ("raise mirrors="); t_end and
 * frames (4) when every clock keeps its interval (a longer run). */
static inline int sph__run_free(const char *name)
{
    static const char *const f[] = {"restart", "checkpoint", "t_stop", "mirrors", "max_n", "tol", "cfl", "coarse"};
    int k;
    if (!strcmp(name, "t_end") || !strcmp(name, "frames")) return 4;
    for (k = 0; k < 8; k++)
        if (!strcmp(name, f[k])) return k < 3 ? 2 : 1;
    return 0;
}

/* 1 when name is one of the "a|b" list br. */
static inline int sph__run_listed(const char *br, const char *name)
{
    size_t n = strlen(name);
    while (br && *br) {
        size_t a = strcspn(br, "|");
        if (a == n && !strncmp(br, name, n)) return 1;
        br += a + (br[a] == '|');
    }
    return 0;
}

/* The parameters as "name=value " each: those that must match for a
 * restart (free 0), those it may change (free 1), r.branch's (free 3). */
static inline void sph__run_params(const sph_run *r, const sph_case *c, char *buf, size_t len, int free)
{
    size_t m = 0;
    int k;
    buf[0] = 0;
    for (k = 0; k < c->np && m + 1 < len; k++) {
        const sph_case_param *q = &c->p[k];
        int w;
        if ((sph__run_listed(r->branch, q->name) ? 3 : sph__run_free(q->name)) != free) continue;
        if (q->kind == SPH_CASE_KTEXT)
            w = snprintf(buf + m, len - m, "%s=%s ", q->name, q->text ? q->text : "");
        else w = snprintf(buf + m, len - m, "%s=%.17g ", q->name, q->real ? *q->real : (double)*q->integer);
        if (w < 0) break;
        m += (size_t)w;
    }
}

/* Reads restart= at sph_run_start: the whole file checked (sph_ckpt_open_read),
 * then the case's name, its parameters and the run's records; refused (exit
 * status 2) with the reason, before anything is written. */
static inline int sph__run_read_restart(sph_run *r, sph_case *c)
{
    char name[64], *mine = r->params, theirs[sizeof r->params];
    const sph_ckpt_rec *rc;
    const char *why = NULL;
    double v2[2] = {0, 0}, fe;
    int64_t len[SPH_RUN_MAX_CSV];
    int k;
    if (sph_ckpt_open_read(&r->rd, r->restart) != SPH_OK)
        return sph_case_refuse(c, "restart", "%s", r->rd.err.msg);
    memset(name, 0, sizeof name);
    memset(theirs, 0, sizeof theirs);
    rc = sph_ckpt_find(&r->rd, "run.case");
    if (!rc || rc->type != SPH_CKPT_CHAR || rc->count == 0 || rc->count >= sizeof name ||
        sph_ckpt_read(&r->rd, rc, name) != SPH_OK)
        why = "not a checkpoint of a case's run (no record 'run.case')";
    else if (strcmp(name, c->name)) {
        sph_ckpt_close_read(&r->rd);
        return sph_case_refuse(c, "restart", "%s is a checkpoint of the case %s, not of %s", r->restart, name,
                               c->name);
    } else if (!(rc = sph_ckpt_find(&r->rd, "run.params")) || rc->type != SPH_CKPT_CHAR ||
               rc->count >= sizeof theirs || sph_ckpt_read(&r->rd, rc, theirs) != SPH_OK)
        why = "no record 'run.params'";
    else if (!sph_ckpt_expect(&r->rd, "run.frame_t", SPH_CKPT_F64, 8, -1) ||
             !sph_ckpt_expect(&r->rd, "run.clock_next", SPH_CKPT_I64, 8, -1) ||
             !sph_ckpt_expect(&r->rd, "run.cg", SPH_CKPT_I64, 8, 2) ||
             !(rc = sph_ckpt_expect(&r->rd, "run.csv_len", SPH_CKPT_I64, 8, -1)))
        why = r->rd.err.msg;
    else if (rc->count > SPH_RUN_MAX_CSV || sph_ckpt_find(&r->rd, "run.frame_t")->count > SPH_CASE_MAX_FRAMES)
        why = "more CSVs or frames than this build holds";
    if (why) {
        sph_case_refuse(c, "restart", "%.300s: %.300s", r->restart, why);
        sph_ckpt_close_read(&r->rd);
        return 2;
    }
    r->nevery0 = -1; /* t_end, frames: records of their own; in an older file, rows of run.params */
    r->t_end0 = r->t_end;
    r->frame_every0 = r->frames > 0 ? r->t_end / r->frames : 0;
    if ((rc = sph_ckpt_find(&r->rd, "run.clock_every")) && rc->type == SPH_CKPT_F64 &&
        rc->count <= SPH_CASE_MAX_CLOCKS && sph_ckpt_read(&r->rd, rc, r->every0) == SPH_OK &&
        (rc = sph_ckpt_find(&r->rd, "run.t_end")) && rc->type == SPH_CKPT_F64 && rc->count == 2 &&
        sph_ckpt_read(&r->rd, rc, v2) == SPH_OK) {
        r->nevery0 = (int)sph_ckpt_find(&r->rd, "run.clock_every")->count;
        r->t_end0 = v2[0];
        r->frame_every0 = v2[1];
    } else
        for (k = 0; k < 2; k++) { /* the rows cut out of theirs, their values kept */
            const char *row = k ? "frames=" : "t_end=";
            char *q = theirs;
            size_t a;
            while ((q = strstr(q, row)) && q != theirs && q[-1] != ' ') q++;
            if (!q) continue;
            v2[k] = strtod(q + strlen(row), NULL);
            a = strcspn(q, " ");
            memmove(q, q + a + (q[a] == ' '), strlen(q + a + (q[a] == ' ')) + 1);
            if (k == 0) r->t_end0 = v2[0];
            else r->frame_every0 = v2[1] > 0 ? r->t_end0 / v2[1] : 0;
        }
    if (strcmp(mine, theirs)) { /* the first parameter that differs */
        size_t a = 0, b;
        while (mine[a] && mine[a] == theirs[a]) a++;
        while (a > 0 && mine[a - 1] != ' ') a--;
        b = strcspn(mine + a, " ");
        k = (int)strcspn(theirs + a, " ");
        sph_case_refuse(c, "restart", "%s was written by a run with %.*s, this one has %.*s (a restart "
                        "continues the same run: give the same parameters)", r->restart, k, theirs + a,
                        (int)b, mine + a);
        sph_ckpt_close_read(&r->rd);
        return 2;
    }
    fe = r->frames > 0 ? r->t_end / r->frames : 0;
    if (r->t_end != r->t_end0 || fabs(fe - r->frame_every0) > 1e-12 * fe) { /* the clocks keep their intervals */
        double t = HUGE_VAL;
        if ((rc = sph_ckpt_find(&r->rd, "isph.t")) && rc->type == SPH_CKPT_F64 && rc->count == 1)
            sph_ckpt_read(&r->rd, rc, &t);
        why = fabs(fe - r->frame_every0) > 1e-12 * fe ? "the frame interval t_end / frames would change"
            : r->nevery0 < 0 ? "the checkpoint's version keeps t_end"
            : !(r->t_end > t) ? "not past the checkpoint's time" : NULL;
        if (why) {
            sph_case_refuse(c, "restart", "%s was written by a run with t_end=%.9g, this one has t_end=%.9g: "
                            "%s (t = %.9g s there)", r->restart, r->t_end0, r->t_end, why, t);
            sph_ckpt_close_read(&r->rd);
            return 2;
        }
    }
    memset(theirs, 0, sizeof theirs);
    if (r->params_branch[0]) { /* a branch: only from a checkpoint at or before branch_t */
        double t = HUGE_VAL;
        rc = sph_ckpt_find(&r->rd, "run.params_branch");
        if (rc && rc->type == SPH_CKPT_CHAR && rc->count < sizeof theirs) sph_ckpt_read(&r->rd, rc, theirs);
        if ((rc = sph_ckpt_find(&r->rd, "isph.t")) && rc->type == SPH_CKPT_F64 && rc->count == 1)
            sph_ckpt_read(&r->rd, rc, &t);
        if (strcmp(theirs, r->params_branch) && !(t <= r->branch_t * (1 + 1e-12))) {
            sph_case_refuse(c, "restart", "%s is at t = %.9g s, past %g s: %s must be its run's (%s)",
                            r->restart, t, r->branch_t, r->branch, theirs);
            sph_ckpt_close_read(&r->rd);
            return 2;
        }
        if (strcmp(theirs, r->params_branch))
            fprintf(stderr, "%s: restart: a branch at t = %.9g s: %s (the checkpoint's run: %s)\n", c->name, t,
                    r->params_branch, theirs);
        memset(theirs, 0, sizeof theirs);
    }
    if ((rc = sph_ckpt_find(&r->rd, "run.params_free")) && rc->type == SPH_CKPT_CHAR &&
        rc->count < sizeof theirs && sph_ckpt_read(&r->rd, rc, theirs) == SPH_OK &&
        strcmp(theirs, r->params_free)) { /* the rows that differ, each named (matched by name: a
                                             checkpoint of an older build may lack a row, e.g. coarse=) */
        const char *y = r->params_free;
        while (*y) {
            int b = (int)strcspn(y, " "), nb = (int)strcspn(y, "="), a = 0;
            const char *x = theirs;
            while (*x) {
                a = (int)strcspn(x, " ");
                if ((int)strcspn(x, "=") == nb && !strncmp(x, y, (size_t)nb)) break;
                x += a + (x[a] == ' ');
            }
            if (!*x)
                fprintf(stderr, "%s: restart: the checkpoint's run had no %.*s row, this one has %.*s: it goes "
                        "on differently from the checkpoint's\n", c->name, nb, y, b, y);
            else if (a != b || strncmp(x, y, (size_t)a))
                fprintf(stderr, "%s: restart: the checkpoint's run had %.*s, this one has %.*s: it goes on "
                        "differently from the checkpoint's\n", c->name, a, x, b, y);
            y += b + (y[b] == ' ');
        }
    }
    rc = sph_ckpt_find(&r->rd, "run.csv_len");
    r->ncsv0 = (int)rc->count;
    sph_ckpt_read(&r->rd, rc, len);
    for (k = 0; k < r->ncsv0; k++) r->csv_len0[k] = (long)len[k];
    r->pending = 1;
    return 0;
}


/* Binds the run to the case after sph_case_args and starts it: the output
 * folder (sph_case_start with t_end, outputs and walls.vtu), the frame
 * clock. 0, or nonzero with c.status set. */
static inline int sph_run_start(sph_run *r, sph_case *c, const char *outputs)
{
    char pats[512];
    r->c = c;
    r->s = NULL;
    r->nf = r->narr = r->ncsv = r->looping = r->stopped = 0;
    sph_mesh_init(&r->mesh);
    sph_mesh2d_init(&r->mesh2d);
    r->t0 = r->wall = 0;
    r->cg_sum = 0;
    r->cg_max = 0;
    r->pending = r->nstate = r->ncsv0 = 0;
    r->ck_next = 1;
    memset(&r->rd, 0, sizeof r->rd);
    memset(&r->last, 0, sizeof r->last);
    sph__run_params(r, c, r->params, sizeof r->params, 0);
    sph__run_params(r, c, r->params_free, sizeof r->params_free, 1);
    sph__run_params(r, c, r->params_branch, sizeof r->params_branch, 3);
    if (r->restart[0] && sph__run_read_restart(r, c)) return c->status;
    snprintf(pats, sizeof pats, "%s%swalls.vtu|walls_[0-9][0-9][0-9][0-9]*.vtu|walls.pvd|checkpoint.bin|checkpoint_failed.bin|last_good.vtu",
             outputs ? outputs : "", outputs ? "|" : "");
    if (r->pending) { /* frames 0 .. nf-1 kept and listed again at their times */
        const sph_ckpt_rec *rc = sph_ckpt_find(&r->rd, "run.frame_t");
        int k, nf = (int)rc->count;
        char pvd[1400];
        c->resume = 1;
        c->resume_frames = nf;
        if (sph_case_start(c, r->t_end, pats)) return 1;
        if (sph_ckpt_read(&r->rd, rc, r->frame_t) != SPH_OK)
            return sph_case_fail(c, SPH_ERR_IO, "restart: %s", r->rd.err.msg), 1;
        for (k = 0; k < nf; k++) {
            snprintf(c->frames[k].file, sizeof c->frames[k].file, "frame_%04d.vtu", k);
            c->frames[k].time = r->frame_t[k];
        }
        c->ser.n = c->frame = nf;
        c->frame_t = nf ? r->frame_t[nf - 1] : 0;
        snprintf(pvd, sizeof pvd, "%s/%s.pvd", c->dir, c->name);
        if (nf && sph_vtk_series_write(&c->ser, pvd) != SPH_OK)
            return sph_case_fail(c, SPH_ERR_IO, "cannot write %s", pvd), 1;
    } else if (sph_case_start(c, r->t_end, pats))
        return 1;
    r->clock = r->frames > 0 ? sph_case_every(c, r->t_end / r->frames) : -1;
    return 0;
}

/* A case's own variable of size bytes at p (a sum over the steps, a time
 * recorded once) saved in every checkpoint under name and given back by a
 * restart (its value from before the loop is replaced). At most
 * SPH_RUN_MAX_STATE; SPH_ERR_CAPACITY with c.status = 1. */
static inline int sph_run_state(sph_run *r, const char *name, void *p, size_t size)
{
    if (r->nstate >= SPH_RUN_MAX_STATE || strlen(name) > 30)
        return sph_case_fail(r->c, SPH_ERR_CAPACITY, "%s: more than SPH_RUN_MAX_STATE variables or "
                             "too long a name", name);
    r->state_name[r->nstate] = name;
    r->state[r->nstate] = p;
    r->state_size[r->nstate++] = size;
    return SPH_OK;
}

/* The run's records ("run.*", "case.*") and the solver's (and the
 * thrombus model's) into w, opened in memory. */
static inline int sph__run_snapshot(sph_run *r)
{
    sph_case *c = r->c;
    sph_ckpt_writer *w = &r->last;
    int64_t v[SPH_CASE_MAX_CLOCKS > SPH_RUN_MAX_CSV ? SPH_CASE_MAX_CLOCKS : SPH_RUN_MAX_CSV];
    char name[SPH_CKPT_NAME];
    double t2[2];
    int k, st = sph_ckpt_open_mem(w);
    sph_ckpt_put_str(w, "run.case", c->name);
    sph_ckpt_put_str(w, "run.params", r->params);
    sph_ckpt_put_str(w, "run.params_free", r->params_free);
    sph_ckpt_put_str(w, "run.params_branch", r->params_branch);
    for (k = 0; k < c->frame && k < SPH_CASE_MAX_FRAMES; k++) r->frame_t[k] = c->frames[k].time;
    sph_ckpt_put(w, "run.frame_t", SPH_CKPT_F64, 8, (size_t)k, r->frame_t);
    for (k = 0; k < c->nclock; k++) v[k] = c->next[k];
    sph_ckpt_put(w, "run.clock_next", SPH_CKPT_I64, 8, (size_t)c->nclock, v);
    sph_ckpt_put(w, "run.clock_every", SPH_CKPT_F64, 8, (size_t)c->nclock, c->every);
    t2[0] = r->t_end;
    t2[1] = r->frames > 0 ? r->t_end / r->frames : 0;
    sph_ckpt_put(w, "run.t_end", SPH_CKPT_F64, 8, 2, t2); /* and the frame interval */
    for (k = 0; k < r->ncsv; k++) v[k] = r->csv[k].fd >= 0 ? (int64_t)lseek(r->csv[k].fd, 0, SEEK_END) : -1;
    sph_ckpt_put(w, "run.csv_len", SPH_CKPT_I64, 8, (size_t)r->ncsv, v);
    v[0] = r->cg_sum;
    v[1] = r->cg_max;
    sph_ckpt_put(w, "run.cg", SPH_CKPT_I64, 8, 2, v);
    for (k = 0; k < r->nstate; k++) {
        snprintf(name, sizeof name, "case.%s", r->state_name[k]);
        sph_ckpt_put(w, name, SPH_CKPT_BYTES, r->state_size[k], 1, r->state[k]);
    }
    if (st == SPH_OK) st = w->failed ? w->err.status : sph_restart_put(w, r->s, r->th);
    st = sph_ckpt_close_mem(w, st == SPH_OK);
    r->last_step = r->s->step;
    r->last_t = r->s->t;
    if (st != SPH_OK) sph_case_fail(c, st, "the state before step %ld: %s", r->s->step, w->err.msg);
    return st;
}

/* The restart's load (the first sph_run_go): the solver's state (and the
 * model's), the output clocks, the CG figures, the case's variables. */
static inline int sph__run_load(sph_run *r)
{
    sph_case *c = r->c;
    sph_ckpt_reader *rd = &r->rd;
    const sph_ckpt_rec *rc;
    int64_t v[SPH_CASE_MAX_CLOCKS];
    char name[SPH_CKPT_NAME];
    int k, st = sph_restart_get(rd, r->s, r->th);
    r->pending = 0;
    if (st == SPH_OK) {
        rc = sph_ckpt_find(rd, "run.clock_next");
        if (rc->count != (uint64_t)c->nclock)
            st = sph_error_set(&rd->err, SPH_ERR_ARG, -1, "the checkpoint's run had %ld output clocks, "
                               "this one %d", (long)rc->count, c->nclock);
        else if ((st = sph_ckpt_read(rd, rc, v)) == SPH_OK)
            for (k = 0; k < c->nclock; k++) c->next[k] = (long)v[k];
        for (k = 0; st == SPH_OK && r->nevery0 >= 0 && k < c->nclock; k++) {
            if (k >= r->nevery0 || fabs(c->every[k] - r->every0[k]) > 1e-12 * c->every[k])
                st = sph_error_set(&rd->err, SPH_ERR_ARG, -1, "t_end=%g (the checkpoint's run: %g): output "
                                   "clock %d's interval follows t_end (%g s, then %g s): give the same t_end",
                                   r->t_end, r->t_end0, k, k < r->nevery0 ? r->every0[k] : 0.0, c->every[k]);
            else if (c->next[k] < 0 && r->t_end != r->t_end0) /* done at the old t_end: on from there */
                for (c->next[k] = 0; sph__case_reached(c, r->s->t, sph__case_time(c, k));) c->next[k]++;
        }
    }
    if (st == SPH_OK && (st = sph_ckpt_read(rd, sph_ckpt_find(rd, "run.cg"), v)) == SPH_OK) {
        r->cg_sum = (long)v[0];
        r->cg_max = (int)v[1];
    }
    for (k = 0; st == SPH_OK && k < r->nstate; k++) {
        snprintf(name, sizeof name, "case.%s", r->state_name[k]);
        rc = sph_ckpt_expect(rd, name, SPH_CKPT_BYTES, r->state_size[k], 1);
        st = rc ? sph_ckpt_read(rd, rc, r->state[k]) : rd->err.status;
    }
    if (st != SPH_OK) sph_case_fail(c, st, "restart: %s: %s", r->restart, rd->err.msg);
    else
        fprintf(stderr, "%s: continued from %s at step %ld, t = %.9g s%s\n", c->name, r->restart, r->s->step,
                r->s->t, r->t_end != r->t_end0 ? " (t_end raised)" : "");
    sph_ckpt_close_read(rd);
    while (r->checkpoint > 0 && r->s->t >= r->ck_next * r->checkpoint - 1e-9 * c->t_end) r->ck_next++;
    return st;
}

/* 0 when st is SPH_OK; else the failure of a solver call (or a model's:
 * its init) with its message reported, "raise mirrors=" after a capacity
 * failure where the case has mirrors, and 1 (c.status = 1). */
static inline int sph_run_check(sph_run *r, int st, const char *msg)
{
    if (st == SPH_OK) return 0;
    sph_case_solver_failed(r->c, st, msg, r->mirrors > 0 ? "mirrors=" : NULL);
    return 1;
}

/* The solver on d for n particles: desc.mirror_cap and desc.shift from the
 * run's parameters (above), the run's walls (r.mesh, r.mesh2d, when built
 * and the desc has none), sph_isph_init, x0 (n rows [m], NULL: the case
 * fills s.x) copied into s.x, and walls.vtu written for 3D walls. 0, or 1
 * with the failure reported (c.status = 1; also at once when c.status is
 * already set). */
static inline int sph_run_init(sph_run *r, sph_isph *s, sph_isph_desc *d, int n, double (*x0)[3])
{
    if (r->c->status) return 1; /* an earlier call of the case failed (an allocation, a fill) */
    if (r->mirrors > 0 && d->mirror_cap == 0) d->mirror_cap = (int)ceil(r->mirrors * n);
    if (!d->mesh && !d->mesh2d && r->mesh.nt > 0) d->mesh = &r->mesh;
    if (!d->mesh && !d->mesh2d && r->mesh2d.ns > 0) d->mesh2d = &r->mesh2d;
    if (r->mirrors > 0 && !sph_case_given(r->c, "mirrors") && (d->mesh || d->mesh2d) && d->dx > 0) {
        /* At a coarse dx the walls' layer of 2h holds more mirrors than
         * mirrors x n: the floor is twice that layer's particle count. */
        double h = (d->h_dx > 0 ? d->h_dx : SPH_ISPH_H_DX(d->dim ? d->dim : 3)) * d->dx, est;
        if (d->mesh) est = 2 * sph_mesh_total_area(d->mesh) * 2 * h / (d->dx * d->dx * d->dx);
        else {
            int k;
            for (est = 0, k = 0; k < d->mesh2d->ns; k++) {
                const double *a = d->mesh2d->x[d->mesh2d->seg[k][0]], *b = d->mesh2d->x[d->mesh2d->seg[k][1]];
                est += hypot(b[0] - a[0], b[1] - a[1]);
            }
            est *= 2 * 2 * h / (d->dx * d->dx);
        }
        if (est > d->mirror_cap && est < 1e9) d->mirror_cap = (int)ceil(est);
    }
    if (r->shift) d->shift = r->shift == 2 ? SPH_ISPH_SHIFT_NONE : SPH_ISPH_SHIFT_LIND;
    if (sph_run_check(r, sph_isph_init(s, d, n), s->err.msg)) return 1;
    r->s = s;
    if (x0) memcpy(s->x, x0, (size_t)n * sizeof *x0);
    if (d->mesh && sph_case_walls(r->c, "walls.vtu", d->mesh->nn, (const double (*)[3])d->mesh->x,
                                  d->mesh->nt, (const int (*)[3])d->mesh->tri))
        return 1;
    return 0;
}

/* Takes p (an array the case got elsewhere, e.g. a fill's; NULL: nothing)
 * into the run's list, freed by sph_run_end; returns p. A full list frees
 * p, sets "out of memory" (c.status = 1) and returns NULL. */
static inline void *sph_run_keep(sph_run *r, void *p)
{
    if (!p || r->narr < SPH_RUN_MAX_ARRAYS) return p ? r->arr[r->narr++] = p : NULL;
    free(p);
    sph_case_fail(r->c, SPH_ERR_NOMEM, "out of memory: more than SPH_RUN_MAX_ARRAYS arrays");
    return NULL;
}

/* n zeroed elements of size bytes, freed by sph_run_end; NULL (with
 * "out of memory", c.status = 1) when calloc fails. */
static inline void *sph_run_alloc(sph_run *r, size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size);
    if (!p && !r->c->status) sph_case_fail(r->c, SPH_ERR_NOMEM, "out of memory");
    return sph_run_keep(r, p);
}

/* sph_isph_attach (arr: the case's per-particle rows of elem bytes, which
 * then follow the open boundaries' removals and insertions; inflow: a new
 * particle's row) with its failure reported. 0, or 1 (c.status set; also
 * when an earlier call of the case failed, so one test covers them). */
static inline int sph_run_attach(sph_run *r, void *arr, size_t elem, const void *inflow)
{
    int st;
    if (r->c->status) return 1;
    if ((st = sph_isph_attach(r->s, arr, elem, inflow)) == SPH_OK) return 0;
    sph_case_solver_failed(r->c, st, r->s->err.msg, NULL);
    return 1;
}

/* [m^2] the summed area of the solver's velocity inlets (open boundaries;
 * 0: none): a face accessor over s.op's ports, for a case's flow rate. */
static inline double sph_run_inlet_area(const sph_isph *s)
{
    double a = 0;
    int k;
    for (k = 0; s->open && k < s->op.nport; k++)
        if (s->op.port[k].cond == SPH_MESH_INLET) a += s->op.port[k].area;
    return a;
}

/* Adds fields to every frame (copied; at most SPH_RUN_MAX_FIELDS). 0, or
 * SPH_ERR_CAPACITY with c.status = 1. */
static inline int sph_run_fields(sph_run *r, int nf, const sph_vtk_field *f)
{
    if (nf < 0 || r->nf + nf > SPH_RUN_MAX_FIELDS)
        return sph_case_fail(r->c, SPH_ERR_CAPACITY, "%d frame fields, more than SPH_RUN_MAX_FIELDS",
                             r->nf + nf);
    memcpy(r->f + r->nf, f, (size_t)nf * sizeof *f);
    r->nf += nf;
    return SPH_OK;
}

static inline int sph__run_open(sph_run *r, const char *file, const char *header, int atomic, double interval)
{
    int k = r->ncsv;
    sph_case_csv w; /* opened here, then copied: the struct holds a descriptor or a FILE * and names */
    if (k >= SPH_RUN_MAX_CSV)
        return sph_case_fail(r->c, SPH_ERR_CAPACITY, "%s: more than SPH_RUN_MAX_CSV files", file), -1;
    if (r->pending && !atomic) { /* a restart: the file continues from the checkpoint's length */
        struct stat sb;
        long len = k < r->ncsv0 ? r->csv_len0[k] : -1;
        w.f = NULL;
        sph_case_path(r->c, file, w.path, sizeof w.path);
        snprintf(w.tmp, sizeof w.tmp, "%s.tmp", w.path);
        if (len < 0)
            return sph_case_fail(r->c, SPH_ERR_ARG, "restart: %s: not a stream CSV of the checkpoint's run",
                                 file), -1;
        errno = 0;
        w.fd = open(w.path, O_WRONLY | O_APPEND);
        if (w.fd < 0 && errno == ENOENT) { /* gone: a new one, its rows from the restart on */
            fprintf(stderr, "%s: %s not found: a new one, its rows from the restart on\n", r->c->name,
                    w.path);
            if (sph_case_csv_open(r->c, &w, file, header, 0)) return sph_case_csv_close(r->c, &w), -1;
        } else if (w.fd < 0 || fstat(w.fd, &sb) != 0 || (long)sb.st_size < len || ftruncate(w.fd, len) != 0) {
            sph_case_fail(r->c, SPH_ERR_IO, "restart: %s: %s", w.path, w.fd < 0 || errno ? strerror(errno) :
                          "shorter than the checkpoint's run had written it: not that run's file");
            return sph_case_csv_close(r->c, &w), -1;
        }
    } else if (sph_case_csv_open(r->c, &w, file, header, atomic)) {
        sph_case_csv_close(r->c, &w);
        return -1;
    }
    r->csv[k] = w;
    r->csv_clock[k] = interval > 0 ? sph_case_every(r->c, interval) : -1;
    if (interval > 0 && r->csv_clock[k] < 0)
        return sph_case_fail(r->c, SPH_ERR_CAPACITY, "%s: more than SPH_CASE_MAX_CLOCKS", file), -1;
    return r->ncsv++;
}

/* A stream CSV (sph_case_csv_open, rows whole) with its header line and
 * its own clock of the given interval [s] (<= 0: a row every step);
 * returns its id for sph_run_due and sph_run_row, or -1 (c.status set).
 * sph_run_end closes it. */
static inline int sph_run_csv(sph_run *r, const char *file, const char *header, double interval)
{
    return sph__run_open(r, file, header, 0, interval);
}

/* A table written whole (sph_case_csv_open atomic: <file>.tmp, renamed
 * over <file> by sph_run_end, so a failed run leaves the earlier file):
 * its header, then the rows of sph_run_row. Its id, or -1 (c.status). */
static inline int sph_run_table(sph_run *r, const char *file, const char *header)
{
    return sph__run_open(r, file, header, 1, 0);
}

/* 1 (once per output time) when CSV id's row is due at s.t. */
static inline int sph_run_due(sph_run *r, int id)
{
    if (id < 0 || id >= r->ncsv || r->c->status || r->pending) return 0;
    return r->csv_clock[id] < 0 || sph_case_due(r->c, r->csv_clock[id], r->s->t);
}

/* Appends one row to CSV id, printf-style (the format ends with '\n'). */
static inline int sph_run_row(sph_run *r, int id, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static inline int sph_run_row(sph_run *r, int id, const char *fmt, ...)
{
    char row[8192];
    int m;
    va_list ap;
    if (id < 0 || id >= r->ncsv) return SPH_ERR_ARG;
    if (r->pending) return SPH_OK; /* a restart's first pass: the checkpointed run wrote these rows */
    va_start(ap, fmt);
    m = vsnprintf(row, sizeof row, fmt, ap);
    va_end(ap);
    if (m < 0 || (size_t)m >= sizeof row)
        return sph_case_fail(r->c, SPH_ERR_IO, "%s: a row longer than %d bytes", r->csv[id].path, (int)sizeof row);
    return sph_case_csv_row(r->c, &r->csv[id], "%s", row);
}

/* Adds one field to every frame (at most SPH_RUN_MAX_FIELDS). */
static inline int sph_run_field(sph_run *r, sph_vtk_field f)
{
    return sph_run_fields(r, 1, &f);
}

/* The thrombus model's fields: its seven species (pt th fg fi rp ap bp,
 * sph_species.h's units), the solid flags, and the last step's shear strain
 * rate ssr [1/s] and thrombin amplification amp [-], ten fields. */
static inline int sph_run_thrombus_fields(sph_run *r, sph_thrombus *th)
{
    static const char *const name[SPH_NSPECIES] = {"pt", "th", "fg", "fi", "rp", "ap", "bp"};
    int k, st = SPH_OK;
    for (k = 0; k < SPH_NSPECIES && st == SPH_OK; k++)
        st = sph_run_field(r, sph_vtk_column(name[k], th->c[0] + k, SPH_NSPECIES, 1));
    if (st == SPH_OK) st = sph_run_field(r, sph_vtk_flags("solid", th->solid));
    if (st == SPH_OK) st = sph_run_field(r, sph_vtk_scalar("ssr", th->ssr));
    return st == SPH_OK ? sph_run_field(r, sph_vtk_scalar("amp", th->amp)) : st;
}

static inline int sph__run_stop(sph_run *r)
{
    if (!r->stopped) r->wall = sph_case_clock() - r->t0;
    r->stopped = 1;
    return 0;
}

/* 1 when a frame is due at s.t (the next sph_run_go writes it, numbered
 * c.frame). */
static inline int sph_run_frame_due(const sph_run *r)
{
    return !r->c->status && !r->pending && sph_case_is_due(r->c, r->clock, r->s->t);
}

/* The walls of frame k (just written) at time t [s]: walls_NNNN.vtu of
 * r.mesh with mesh.vel as "wall_velocity", added to walls.pvd (frames
 * before k that the series lacks, a restart's, listed first at their
 * times). 0, or the status with c.status set. */
static inline int sph_run_walls_frame(sph_run *r, int k, double t)
{
    sph_case *c = r->c;
    char name[64], path[1400], pvd[1400];
    sph_vtk_field f = sph_vtk_vector("wall_velocity", r->mesh.nt ? r->mesh.vel[0] : NULL);
    int st;
    if (!r->wall_frames) {
        r->wall_frames = (sph_vtk_frame *)malloc(SPH_CASE_MAX_FRAMES * sizeof *r->wall_frames);
        if (!r->wall_frames) return sph_case_fail(c, SPH_ERR_NOMEM, "walls series: out of memory");
        sph_vtk_series_init(&r->wall_ser, r->wall_frames, SPH_CASE_MAX_FRAMES);
    }
    for (; r->wall_ser.n < k && r->wall_ser.n < c->ser.n; r->wall_ser.n++) {
        snprintf(r->wall_frames[r->wall_ser.n].file, sizeof r->wall_frames[0].file, "walls_%04d.vtu",
                 r->wall_ser.n);
        r->wall_frames[r->wall_ser.n].time = c->frames[r->wall_ser.n].time;
    }
    snprintf(name, sizeof name, "walls_%04d.vtu", k);
    st = sph_vtk_write_triangles(sph_case_path(c, name, path, sizeof path), r->mesh.nn,
                                 (const double (*)[3])r->mesh.x, r->mesh.nt, (const int (*)[3])r->mesh.tri, 1, &f);
    if (st != SPH_OK) return sph_case_fail(c, st, "cannot write %s: %s", path, sph_status_str(st));
    st = sph_vtk_series_add(&r->wall_ser, sph_case_path(c, "walls.pvd", pvd, sizeof pvd), name, t);
    if (st != SPH_OK) return sph_case_fail(c, st, "cannot write %s: %s", pvd, sph_status_str(st));
    return SPH_OK;
}

/* Before a step: the frame due at s.t; 0 at t_end or after a failure
 * (c.status); else this step's dt capped at the next output time, 1. */
static inline int sph_run_go(sph_run *r)
{
    sph_case *c = r->c;
    sph_isph *s = r->s;
    char path[1400];
    sph_error e;
    int done, due = 0;
    if (!r->looping) {
        r->t0 = sph_case_clock();
        r->looping = 1;
        if (r->pending && !c->status && sph__run_load(r)) return sph__run_stop(r);
    }
    if (r->stopped) return 0;
    if (!c->status && sph_case_due(c, r->clock, s->t))
        if (sph_case_frame(c, s->t, s->n, (const double (*)[3])s->x, r->nf, r->f) == SPH_OK &&
            r->walls_series && r->mesh.nt > 0)
            sph_run_walls_frame(r, c->frame - 1, s->t);
    if (c->status) return sph__run_stop(r);
    done = sph_case_done(c, s->t) || r->halt || (r->t_stop > 0 && s->t >= r->t_stop - 1e-9 * c->t_end);
    if (r->checkpoint > 0 && s->t >= r->ck_next * r->checkpoint - 1e-9 * c->t_end) {
        due = 1;
        while (s->t >= r->ck_next * r->checkpoint - 1e-9 * c->t_end) r->ck_next++;
    }
    if (sph__run_snapshot(r) != SPH_OK) return sph__run_stop(r);
    if ((due || (done && (r->checkpoint > 0 || r->t_stop > 0))) &&
        sph_ckpt_save_mem(&r->last, sph_case_path(c, "checkpoint.bin", path, sizeof path), &e) != SPH_OK) {
        sph_case_fail(c, e.status, "%s", e.msg);
        return sph__run_stop(r);
    }
    if (done && !r->halt && !sph_case_done(c, s->t))
        fprintf(stderr, "%s: stopped at t = %.9g s (t_stop), step %ld: restart=%s continues\n", c->name, s->t,
                s->step, path);
    if (done) return sph__run_stop(r);
    sph_isph_limit_dt(s, sph_case_dt_cap(c, s->t, s->dt), "output time");
    return 1;
}

/* After a failed step: the state it started from into checkpoint_failed.bin
 * and, loaded back, into last_good.vtu (the frame's fields); both named. */
static inline void sph__run_failed(sph_run *r)
{
    sph_case *c = r->c;
    char ck[1400], vtu[1400];
    sph_error e;
    sph_ckpt_reader rd;
    int st;
    if (!r->last.done) return;
    sph_case_path(c, "checkpoint_failed.bin", ck, sizeof ck);
    if (sph_ckpt_save_mem(&r->last, ck, &e) != SPH_OK) {
        fprintf(stderr, "%s: the last good state not written: %s\n", c->name, e.msg);
        return;
    }
    r->s->begun = 0; /* the failed step is abandoned (a case's own step may fail between begin and finish) */
    st = sph_ckpt_open_read(&rd, ck);
    if (st == SPH_OK) st = sph_restart_get(&rd, r->s, r->th);
    sph_ckpt_close_read(&rd);
    sph_case_path(c, "last_good.vtu", vtu, sizeof vtu);
    if (st == SPH_OK)
        st = sph_vtk_write_points(vtu, r->s->n, (const double (*)[3])r->s->x, r->nf, r->f);
    fprintf(stderr, "%s: step %ld (from t = %.9g s) failed; the state before it: %s (restart= continues "
            "from it)%s%s\n", c->name, r->last_step, r->last_t, ck,
            st == SPH_OK ? ", its frame " : "", st == SPH_OK ? vtu : "");
}

/* After a step with status st and message msg: a failure reported (0);
 * else the CG figures and the progress line (1). */
static inline int sph_run_stepped(sph_run *r, int st, const char *msg)
{
    sph_isph *s = r->s;
    if (sph_run_check(r, st, msg)) {
        sph__run_failed(r);
        return sph__run_stop(r);
    }
    r->cg_sum += s->ppe_iter;
    if (s->ppe_iter > r->cg_max) r->cg_max = s->ppe_iter;
    sph_case_progress(r->c, s->step, s->t, s->dt, s->ppe_iter);
    return 1;
}

/* One iteration on the plain solver: sph_run_go, sph_isph_step,
 * sph_run_stepped. 1 to go on. */
static inline int sph_run_step(sph_run *r)
{
    return sph_run_go(r) && sph_run_stepped(r, sph_isph_step(r->s), r->s->err.msg);
}

/* [s] the loop's wall time: from the first sph_run_go to its stop (so far,
 * while it runs; 0 before). */
static inline double sph_run_wall(const sph_run *r)
{
    return !r->looping ? 0 : r->stopped ? r->wall : sph_case_clock() - r->t0;
}

/* Ends the run: the summary printf-style (sph_case_end: "(ok)" or
 * "(failed)"), then the run's arrays and the solver freed. Returns the
 * exit status. */
static inline int sph_run_end(sph_run *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static inline int sph_run_end(sph_run *r, const char *fmt, ...)
{
    char line[1024];
    int st, k;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    for (k = 0; k < r->ncsv; k++) sph_case_csv_close(r->c, &r->csv[k]);
    r->ncsv = 0;
    st = sph_case_end(r->c, SPH_OK, "%s", line);
    if (r->pending) sph_ckpt_close_read(&r->rd);
    r->pending = 0;
    sph_ckpt_free_mem(&r->last);
    for (k = 0; k < r->narr; k++) free(r->arr[k]);
    r->narr = 0;
    if (r->s) sph_isph_free(r->s);
    r->s = NULL;
    sph_mesh_free(&r->mesh);
    sph_mesh2d_free(&r->mesh2d);
    free(r->wall_frames);
    r->wall_frames = NULL;
    return st;
}

#endif /* SPH_RUN_H */
