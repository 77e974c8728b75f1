/* sph_run_clot.h - a clot case's history on sph_run: the clot watch of
 * sph_clot.h as history.csv on its own clock, its window and stop rule in
 * every checkpoint, and one call a loop iteration for the step's sample,
 * the row, the stop rule and the clot at the outlet (issue 13's history;
 * examples/bfs.c). A case keeps only its probes and its physics.
 *
 * Needs sph_run.h and sph_clot.h (and what they need) beside it: the case
 * layer (5). Prints only through sph_run's CSV rows, never exits, keeps no
 * globals, allocates nothing (the watch's bins are sph_clot_watch_init's).
 *
 * Use: (the calls in a case; examples/bfs.c is the whole program)
 *     #include "sph/sph_run.h"
 *     #include "sph/sph_clot.h"
 *     sph_run r = {0};
 *     sph_clot_desc cd = {0};
 *     sph_clot_watch w;
 *     int ch = -1;
 *     cd.dx = 5e-4; cd.x_step = 20e-3;       // [m]; cd.dom: the solver's domain
 *     if (sph_clot_watch_init(&w, &cd, 0.1, 10e-3, 0.1175, 3.0) == SPH_OK)  // after sph_run_init
 *         ch = sph_run_clot_history(&r, &w, 0.05);          // history.csv every 0.05 s
 *     // do { if (sph_run_clot_step(&r, &w, ch, t_clot, 0.0975)) return sph_run_end(&r, "failed");
 *     //      ... } while (sph_run_go(&r) && sph_run_stepped(&r, sph_thrombus_step(&th), th.err.msg));
 *     (void)ch;
 *
 * Order: sph_run_clot_history where the case registers its CSVs (a
 * checkpoint knows its files by their order: a restart must register the
 * same files in the same order) and after sph_run_init (r.s and r.th are
 * read by sph_run_clot_step). The checkpoint holds "case.wf_sum",
 * "case.wf_cnt" (the wall layer's bins) and "case.watch" (w.p: the
 * window's count, the last reattachment, fluxes, recirculating volume and
 * the stop rule's samples), so a run in parts writes the same rows as one
 * run (tests/test_case.c). The window's dt-weighted flux sums are not
 * saved: a restart's first row averages the steps since the restart.
 *
 * History: 2026-12 first version (examples/bfs.c's history rows).
 */
#ifndef SPH_RUN_CLOT_H
#define SPH_RUN_CLOT_H

#ifndef SPH_RUN_H
#include "sph_run.h"
#endif
#ifndef SPH_CLOT_H
#include "sph_clot.h"
#endif
#if !defined(SPH_RUN_H) || !defined(SPH_CLOT_H)
#error "sph_run_clot.h needs sph_run.h and sph_clot.h (and what they need)"
#endif

/* history.csv ("t," SPH_CLOT_WATCH_HEADER) on a clock of interval [s],
 * the watch's state in every checkpoint, its bins freed with the run's
 * arrays (w from sph_clot_watch_init). The CSV's id, or -1 (c.status set:
 * a capacity or file error, said). */
static inline int sph_run_clot_history(sph_run *r, sph_clot_watch *w, double interval)
{
    int id;
    sph_run_keep(r, w->wf.sum), sph_run_keep(r, w->wf.cnt);
    id = sph_run_csv(r, "history.csv", "t," SPH_CLOT_WATCH_HEADER "\n", interval);
    if (id < 0 || sph_run_state(r, "wf_sum", w->wf.sum, (size_t)w->wf.nbin * sizeof *w->wf.sum) ||
        sph_run_state(r, "wf_cnt", w->wf.cnt, (size_t)w->wf.nbin * sizeof *w->wf.cnt) ||
        sph_run_state(r, "watch", &w->p, sizeof w->p))
        return -1;
    return id;
}

/* Once a loop iteration, before sph_run_go: the last step into the
 * window (from the first step on); at a row's time, at t_end or at a halt,
 * the row's figures (the clot from r.th's solids and bonds: r.th must be
 * set, SPH_ERR_ARG otherwise). At a row's time: the row; from t_rule [s] on (the thrombus
 * stage's start) the step clot's length into the stop rule (met: r.halt =
 * 1); a step clot longer than len_out [m] ends the run as well (r.halt =
 * 2: a clot at the outlet keeps its length without converging). SPH_OK,
 * or the measurement's status (c.status set, the reason said). */
static inline int sph_run_clot_step(sph_run *r, sph_clot_watch *w, int id, double t_rule, double len_out)
{
    const sph_isph *s = r->s;
    const double (*X)[3] = (const double (*)[3])s->x, (*U)[3] = (const double (*)[3])s->u;
    const sph_thrombus *th = r->th;
    char row[1024];
    sph_error err;
    int due;
    if (!th) return sph_case_fail(r->c, SPH_ERR_ARG, "the clot's history: no thrombus model (r.th)");
    if (s->t > 0) sph_clot_watch_step(w, s->n, X, U, s->V, s->dt);
    if (!((due = sph_run_due(r, id)) || s->t >= r->t_end || r->halt)) return SPH_OK;
    if (sph_clot_watch_row(w, s->n, X, U, s->V, th->solid, &th->net, due, &err))
        return sph_case_fail(r->c, err.status, "%s", err.msg);
    if (!due) return SPH_OK;
    if (sph_clot_watch_text(w, th->broken, row, sizeof row) > 0)
        sph_run_row(r, id, "%.6g,%s\n", s->t, row);
    if (s->t >= t_rule && sph_clot_stop_add(&w->p.stop, s->t, w->cm.length_step)) r->halt = 1;
    if (w->cm.length_step > len_out) r->halt = 2;
    return SPH_OK;
}

#endif /* SPH_RUN_CLOT_H */
