/* sph_case.h - the driver layer every example stands on: named, typed,
 * range-checked key=value parameters with --help, the output folder, VTU
 * frames with their .pvd series, CSV files that never hold a cut row, the
 * run's output times, a progress line and the summary.
 *
 * Needs sph_status.h and sph_vtk.h beside it; libc, libm and POSIX (mkdir,
 * open/write/fsync, opendir, fnmatch). Layer 5 (above the numeric headers,
 * but it needs none of them: not the solver either). Unlike the numeric
 * headers this one is a front end and prints: errors and progress on
 * stderr, the summary on stdout. It never exits; every call that can fail
 * returns an int status and leaves the exit status in c.status.
 *
 * Use: a complete program (a toy case: the speed of 8 particles decays)
 *     #include "sph/sph_case.h"                 // first: it sets _POSIX_C_SOURCE
 *     #include <math.h>
 *     enum { N = 8 };
 *     int main(int argc, char **argv)
 *     {
 *         double x[N][3] = {{0}}, u[N], t = 0, dt, t_end = 0, tau = 0;
 *         int steps = 0, fr, i;
 *         long step = 0;
 *         sph_case_param P[] = {
 *             SPH_CASE_REAL("t_end", &t_end, 1.0, 0, 1e3, SPH_CASE_OPEN_LO, "simulated time [s]"),
 *             SPH_CASE_REAL("tau", &tau, 0.5, 0, 1e3, SPH_CASE_OPEN_LO, "decay time [s]"),
 *             SPH_CASE_INT("steps", &steps, 100, 1, 1000000, "steps to t_end [-]"),
 *         };
 *         sph_case cs; sph_vtk_field f[1];
 *         if (sph_case_args(&cs, "decay", argc, argv, P, 3)) return cs.status;
 *         if (sph_case_start(&cs, t_end, NULL)) return cs.status;  // out/decay/
 *         fr = sph_case_every(&cs, t_end / 10);            // a clock: 11 frame times
 *         for (i = 0; i < N; i++) { x[i][0] = 1e-3 * i; u[i] = 1; }  // [m], [m/s]
 *         f[0] = sph_vtk_scalar("speed", u);
 *         for (;;) {
 *             if (sph_case_due(&cs, fr, t) &&
 *                 sph_case_frame(&cs, t, N, (const double (*)[3])x, 1, f)) break;
 *             if (sph_case_done(&cs, t)) break;
 *             dt = fmin(t_end / steps, sph_case_dt_cap(&cs, t, t_end / steps));  // [s]
 *             for (i = 0; i < N; i++) u[i] /= 1 + dt / tau;  // the "solver": implicit Euler
 *             t += dt;
 *             sph_case_progress(&cs, ++step, t, dt, 0);
 *         }
 *         return sph_case_end(&cs, SPH_OK, "u(t_end) / exact = %.4f", u[0] / exp(-t_end / tau));
 *     }
 * A case on the solver (sph_isph.h) lets it take the step, capped the same
 * way; sph_run.h does that loop's tail in one call (and holds the solver
 * parameters every case shares), so that this header stays solver-free.
 *
 * Parameters: one table, each entry bound to the case's variable (double
 * for SPH_CASE_REAL, int for the others), with its default, range and help
 * (unit in brackets). sph_case_args stores every default, then the command
 * line's key=value pairs by name. Refused, naming the parameter, its range
 * and why (exit status 2): an unknown name, a value given twice, a value
 * that is not a finite number, a non-integer for SPH_CASE_INT ("8.9" is not
 * rounded), a value out of range, a name not among a choice's, a flag other
 * than 0 or 1, a text (SPH_CASE_TEXT: a file name) longer than its buffer.
 * Ranges are closed [lo, hi] unless SPH_CASE_OPEN_LO makes the
 * low end open (lo, hi]; SPH_CASE_AUTO also admits 0, meaning "the case
 * picks" - the case then calls sph_case_resolved (or sph_case_auto) with
 * what it picked, and sph_case_start prints it. A case refuses a parameter that does not apply,
 * or a combination, with sph_case_refuse (also by name). Built in: out=
 * (output folder, default out/<case>) and --help / -h (exit status 0).
 *
 * Output folder: sph_case_start creates it with its parents, then removes
 * what an earlier run of this case left there - frame_NNNN.vtu, <case>.pvd,
 * any *.tmp (from a kill during a write) and the files matching the case's
 * own '|'-separated fnmatch patterns - so the folder holds this run only.
 * Nothing else in the folder is touched. A continued run (a restart: c.resume
 * set before sph_case_start) keeps frames 0 .. c.resume_frames - 1 and the
 * case's own files (its caller lists the kept frames again, continues its
 * CSVs) and removes only the later frames and *.tmp.
 *
 * Files: VTU frames and the .pvd go through sph_vtk.h (tmp + rename). A
 * stream CSV (sph_case_csv_open with atomic 0: time series, probes) writes
 * each row with one write(2) of the whole formatted line, so a SIGKILL
 * never leaves half a row, and a write cut short (full disk, file size
 * limit) is truncated back to the row's start before the error returns; a rewritten CSV (atomic 1: profiles,
 * slices) goes to <file>.tmp and is renamed over <file> only when complete,
 * so a failed write leaves the previous file intact. Every write is
 * checked; a failure names the file, sets c.status = 1 and returns
 * SPH_ERR_IO, and the case stops. With c.fsync set (SPH_CASE_FSYNC=1 in
 * the environment) files are fsync'ed before they are renamed or closed.
 *
 * Time: t [s] from 0 to t_end. A clock (sph_case_every, interval [s], 0:
 * only at t = 0) is due at k * interval and always at t_end; t counts as
 * reaching an output time within 1e-9 t_end. sph_case_dt_cap gives the
 * largest dt that does not step past the next output time or t_end, half
 * of the remaining interval when it is between 1 and 2 of the solver's
 * steps (no sliver step after a full one); the case passes it to the
 * solver's sph_isph_limit_dt before each step.
 *
 * The calls, in the order a case makes them:
 *   sph_case_args, sph_case_only, sph_case_refuse, sph_case_check_size,
 *   sph_case_resolved, sph_case_auto
 *                            parameters, refusals, automatic values;
 *   sph_case_start           folder, cleaning, the parameter line;
 *   sph_case_phase, sph_case_phase_end
 *                            "<case>: geometry ... done in 2.1 s", or why not;
 *   sph_case_every, sph_case_due, sph_case_is_due, sph_case_done,
 *   sph_case_dt_cap
 *                            output clocks and the run's end;
 *   sph_case_frame, sph_case_walls, sph_case_csv_open / _row / _close,
 *   sph_case_table           output files (errors name the file);
 *   sph_case_progress        the progress line;
 *   sph_case_fail, sph_case_solver_failed, sph_case_end
 *                            failures, the summary, the exit status.
 *
 * OpenMP threads wait passively: built with -fopenmp, sph_case_args
 * restarts the program once with OMP_WAIT_POLICY=passive when the user set
 * no policy (libgomp reads it only at start-up). Its default spins at every
 * barrier, and on a machine whose other core is busy the spinning thread
 * holds the core the working one needs: the Poiseuille example at ny = 40
 * took 222 s on 2 threads against 24 s on 1, and 15.5 s passive (README).
 * OMP_WAIT_POLICY=active (or any value) set by the user is kept.
 *
 * Configuration macros:
 *   SPH_CASE_MAX_FRAMES  frames a .pvd series can hold (default 1001)
 *   SPH_CASE_MAX_CLOCKS  output clocks per case (default 8)
 *
 * History: 2026-12 first version (positional parameters, progress line);
 * 2026-12 parameter table by name with kinds and ranges, out=, cleaning
 * of stale output, frame writer, checked row-whole CSV, output-time dt cap;
 * 2026-12 sph_case_phase_end, sph_case_is_due, sph_case_auto;
 * 2026-12 passive OpenMP waiting.
 */
#ifndef SPH_CASE_H
#define SPH_CASE_H
#if !defined(_POSIX_C_SOURCE) || _POSIX_C_SOURCE < 200112L
#undef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200112L /* clock_gettime, fsync; include this header first */
#endif

#ifndef SPH_VTK_H
#include "sph_vtk.h"
#endif
#if !defined(SPH_VTK_H) || !defined(SPH_STATUS_H)
#error "sph_case.h needs sph_vtk.h and sph_status.h (copy them beside this header)"
#endif

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#ifndef SPH_CASE_MAX_FRAMES
#define SPH_CASE_MAX_FRAMES 1001
#endif
#ifndef SPH_CASE_MAX_CLOCKS
#define SPH_CASE_MAX_CLOCKS 8
#endif

enum { SPH_CASE_KREAL = 1, SPH_CASE_KINT, SPH_CASE_KCHOICE, SPH_CASE_KFLAG, SPH_CASE_KTEXT };
enum { SPH_CASE_OPEN_LO = 1, /* range (lo, hi] instead of [lo, hi] */
       SPH_CASE_AUTO = 2 };  /* 0 also accepted: the case resolves it */

typedef struct sph_case_param {
    const char *name;    /* key on the command line */
    int kind;            /* SPH_CASE_K* */
    double *real;        /* SPH_CASE_KREAL: the case's variable */
    int *integer;        /* the other kinds: the case's variable */
    double def;          /* default (a choice: index into choices) */
    double lo, hi;       /* range (integers and reals) */
    int flags;           /* SPH_CASE_OPEN_LO, SPH_CASE_AUTO */
    const char *choices; /* SPH_CASE_KCHOICE: "a|b|c", stored as 0, 1, 2 */
    const char *help;    /* one line, unit in brackets */
    int given;           /* out: 1 when set on the command line */
    double resolved;     /* out: what an automatic 0 became (sph_case_resolved) */
    int is_resolved;
    char *text;          /* SPH_CASE_KTEXT: the case's buffer of text_cap bytes ("" by default) */
    size_t text_cap;
} sph_case_param;

#define SPH_CASE_REAL(name, var, def, lo, hi, flags, help) \
    {name, SPH_CASE_KREAL, var, NULL, def, lo, hi, flags, NULL, help, 0, 0, 0, NULL, 0}
#define SPH_CASE_INT(name, var, def, lo, hi, help) \
    {name, SPH_CASE_KINT, NULL, var, def, lo, hi, 0, NULL, help, 0, 0, 0, NULL, 0}
#define SPH_CASE_CHOICE(name, var, def, choices, help) \
    {name, SPH_CASE_KCHOICE, NULL, var, def, 0, 0, 0, choices, help, 0, 0, 0, NULL, 0}
#define SPH_CASE_FLAG(name, var, def, help) \
    {name, SPH_CASE_KFLAG, NULL, var, def, 0, 1, 0, NULL, help, 0, 0, 0, NULL, 0}
#define SPH_CASE_TEXT(name, buf, cap, help) \
    {name, SPH_CASE_KTEXT, NULL, NULL, 0, 0, 0, 0, NULL, help, 0, 0, 0, buf, cap}

typedef struct sph_case {
    const char *name;        /* case name: default folder out/<name> */
    char dir[1024];          /* output folder */
    sph_case_param *p;       /* the case's table */
    int np;
    int status;              /* exit status: 0, 1 run failed, 2 bad arguments */
    int fsync;               /* 1: fsync files before rename / close */
    char reason[512];        /* first failure, for the summary */
    double t_end;            /* [s] */
    int nclock;
    double every[SPH_CASE_MAX_CLOCKS]; /* [s] interval of each clock */
    long next[SPH_CASE_MAX_CLOCKS];    /* index k of each clock's next time */
    int frame;               /* frames written (the next frame's number) */
    double frame_t;          /* [s] time of the last frame written */
    int resume;              /* set before sph_case_start: a continued run (below) */
    int resume_frames;       /* its frames kept, frame_0000 .. frame_<resume_frames - 1> */
    sph_vtk_series ser;
    sph_vtk_frame *frames;   /* [SPH_CASE_MAX_FRAMES], allocated by start */
    double t_start, t_last;  /* wall clock [s] */
    double phase_t;          /* wall clock of the current setup phase [s] */
    int progress_open;       /* a progress line without its newline */
} sph_case;

/* A stream or rewritten CSV file (sph_case_csv_open). */
typedef struct sph_case_csv {
    int fd;                  /* stream file (atomic 0), or -1 */
    FILE *f;                 /* rewritten file's .tmp (atomic 1), or NULL */
    char path[1100], tmp[1110];
} sph_case_csv;

/* Wall-clock seconds (monotonic). */
static inline double sph_case_clock(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Builds "<dir>/<file>" into buf; returns buf. */
static inline char *sph_case_path(const sph_case *c, const char *file, char *buf, size_t len)
{
    snprintf(buf, len, "%s/%s", c->dir, file);
    return buf;
}

static inline void sph__case_eol(sph_case *c)
{
    if (c->progress_open) fputc('\n', stderr);
    c->progress_open = 0;
}

/* Records a run failure (the first reason is kept for the summary), prints
 * it on stderr, sets c.status = 1; returns st (SPH_ERR_IO when st is 0). */
static inline int sph_case_fail(sph_case *c, int st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static inline int sph_case_fail(sph_case *c, int st, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    sph__case_eol(c);
    fprintf(stderr, "%s: %s\n", c->name, msg);
    if (!c->reason[0]) snprintf(c->reason, sizeof c->reason, "%s", msg);
    c->status = 1;
    return st ? st : SPH_ERR_IO;
}

static inline sph_case_param *sph__case_find(const sph_case *c, const char *name)
{
    int k;
    for (k = 0; k < c->np; k++)
        if (!strcmp(c->p[k].name, name)) return &c->p[k];
    return NULL;
}

/* The range as text: "[lo, hi]", "(lo, hi]", "0 or (lo, hi]", "a|b|c", "0 or 1". */
static inline void sph__case_range(const sph_case_param *q, char *buf, size_t len)
{
    if (q->kind == SPH_CASE_KCHOICE) snprintf(buf, len, "%s", q->choices);
    else if (q->kind == SPH_CASE_KFLAG) snprintf(buf, len, "0 or 1");
    else if (q->kind == SPH_CASE_KTEXT)
        snprintf(buf, len, "text below %lu bytes", (unsigned long)q->text_cap);
    else
        snprintf(buf, len, "%s%c%g, %g]", q->flags & SPH_CASE_AUTO ? "0 (automatic) or " : "",
                 q->flags & SPH_CASE_OPEN_LO ? '(' : '[', q->lo, q->hi);
}

/* Refuses a parameter by name (does not apply, bad combination): prints
 * "<case>: <name>: <why>", sets c.status = 2; returns 2. */
static inline int sph_case_refuse(sph_case *c, const char *name, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static inline int sph_case_refuse(sph_case *c, const char *name, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(stderr, "%s: %s: %s (try --help)\n", c->name, name, msg);
    c->status = 2;
    return 2;
}

/* Refuses the parameter when it was given but does not apply (applies is 0),
 * naming where it applies ("model=thrombus"); 0 or exit status 2. */
static inline int sph_case_only(sph_case *c, const char *name, int applies, const char *where)
{
    const sph_case_param *q = sph__case_find(c, name);
    if (applies || !q || !q->given) return 0;
    return sph_case_refuse(c, name, "applies with %s only", where);
}

/* Refuses a run whose estimated particle count n_est exceeds n_max, before
 * anything is allocated (a slip in a length would otherwise allocate
 * gigabytes in silence), naming the parameters that set the count and the
 * one that caps it. 0 or exit status 2. */
static inline int sph_case_check_size(sph_case *c, double n_est, double n_max, const char *set_by,
                                      const char *cap_name)
{
    if (n_est <= n_max) return 0;
    fprintf(stderr, "%s: %s: about %.3g particles, more than %s=%.3g (raise %s= to run it)\n", c->name, set_by,
            n_est, cap_name, n_max, cap_name);
    return c->status = 2;
}

/* 1 when the parameter was given on the command line. */
static inline int sph_case_given(const sph_case *c, const char *name)
{
    const sph_case_param *q = sph__case_find(c, name);
    return q ? q->given : 0;
}

/* An SPH_CASE_AUTO parameter left at 0 becomes value (stored in its
 * variable and printed by sph_case_start as "name=value (auto)"). */
static inline void sph_case_resolved(sph_case *c, const char *name, double value)
{
    sph_case_param *q = sph__case_find(c, name);
    if (!q) return;
    q->resolved = value;
    q->is_resolved = 1;
    if (q->real) *q->real = value;
    else if (q->integer) *q->integer = (int)value;
}

/* sph_case_resolved when the parameter is at 0 ("the case picks"); a value
 * given on the command line stays. */
static inline void sph_case_auto(sph_case *c, const char *name, double value)
{
    sph_case_param *q = sph__case_find(c, name);
    if (q && (q->real ? *q->real : (double)*q->integer) == 0) sph_case_resolved(c, name, value);
}

static inline void sph__case_help(const sph_case *c)
{
    int k;
    char r[160], d[64];
    printf("usage: %s [name=value ...]   (SI units; each name at most once)\n", c->name);
    for (k = 0; k < c->np; k++) {
        const sph_case_param *q = &c->p[k];
        sph__case_range(q, r, sizeof r);
        if (q->kind == SPH_CASE_KCHOICE) {
            const char *s = q->choices;
            int i;
            for (i = 0; i < (int)q->def && strchr(s, '|'); i++) s = strchr(s, '|') + 1;
            snprintf(d, sizeof d, "%.*s", (int)strcspn(s, "|"), s);
        } else if (q->kind == SPH_CASE_KTEXT) snprintf(d, sizeof d, "none");
        else snprintf(d, sizeof d, "%g", q->def);
        printf("  %-11s %s\n  %-11s default %s, range %s\n", q->name, q->help, "", d, r);
    }
    printf("  %-11s output folder (default out/%s; this case's earlier output there is removed)\n",
           "out", c->name);
}

/* Parses a value into q; 0 or the refusal's exit status 2. */
static inline int sph__case_set(sph_case *c, sph_case_param *q, const char *v)
{
    char r[160], *end;
    double x;
    sph__case_range(q, r, sizeof r);
    if (q->kind == SPH_CASE_KCHOICE) {
        const char *s = q->choices;
        size_t len = strlen(v);
        int i;
        for (i = 0; *s; i++) {
            size_t m = strcspn(s, "|");
            if (m == len && !strncmp(s, v, len)) { *q->integer = i; return 0; }
            s += m + (s[m] == '|');
        }
        return sph_case_refuse(c, q->name, "'%s' is not one of %s", v, r);
    }
    if (q->kind == SPH_CASE_KTEXT) {
        if (!q->text || strlen(v) >= q->text_cap) return sph_case_refuse(c, q->name, "longer than %s", r);
        memcpy(q->text, v, strlen(v) + 1);
        return 0;
    }
    errno = 0;
    x = strtod(v, &end);
    if (end == v || *end || errno || !isfinite(x))
        return sph_case_refuse(c, q->name, "'%s' is not a finite number (range %s)", v, r);
    if (q->kind != SPH_CASE_KREAL && x != floor(x))
        return sph_case_refuse(c, q->name, "'%s' is not an integer (range %s)", v, r);
    if (!((q->flags & SPH_CASE_AUTO) && x == 0) &&
        !(x <= q->hi && ((q->flags & SPH_CASE_OPEN_LO) ? x > q->lo : x >= q->lo)))
        return sph_case_refuse(c, q->name, "%s is out of range %s", v, r);
    if (q->real) *q->real = x;
    else *q->integer = (int)x;
    return 0;
}

/* Parses argv into the table p[0..np) (defaults first). Returns 0 to go
 * on; otherwise stop with c.status: 0 after --help, 2 on a refusal. */
static inline int sph_case_args(sph_case *c, const char *name, int argc, char **argv,
                                sph_case_param *p, int np)
{
    int i, k, out_given = 0;
#if defined(_OPENMP) && defined(__linux__)
    if (argc > 0 && !getenv("OMP_WAIT_POLICY") && setenv("OMP_WAIT_POLICY", "passive", 1) == 0)
        execv("/proc/self/exe", argv); /* returns only if it failed: run on as started */
#endif
    memset(c, 0, sizeof *c);
    c->name = name;
    c->p = p;
    c->np = np;
    c->t_start = c->t_last = sph_case_clock();
    c->fsync = getenv("SPH_CASE_FSYNC") && !strcmp(getenv("SPH_CASE_FSYNC"), "1");
    snprintf(c->dir, sizeof c->dir, "out/%s", name);
    for (k = 0; k < np; k++) {
        p[k].given = p[k].is_resolved = 0;
        if (p[k].real) *p[k].real = p[k].def;
        else if (p[k].integer) *p[k].integer = (int)p[k].def;
        else if (p[k].text && p[k].text_cap) p[k].text[0] = 0;
    }
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            sph__case_help(c);
            c->status = 0;
            return 1;
        }
    for (i = 1; i < argc; i++) {
        const char *eq = strchr(argv[i], '=');
        size_t len = eq ? (size_t)(eq - argv[i]) : 0;
        sph_case_param *q = NULL;
        if (!eq || !len) return sph_case_refuse(c, argv[i], "not name=value");
        if (len == 3 && !strncmp(argv[i], "out", 3)) {
            if (out_given++) return sph_case_refuse(c, "out", "given twice");
            if (!eq[1] || strlen(eq + 1) >= sizeof c->dir - 300)
                return sph_case_refuse(c, "out", "empty or too long a folder name");
            snprintf(c->dir, sizeof c->dir, "%s", eq + 1);
            continue;
        }
        for (k = 0; k < np; k++)
            if (strlen(p[k].name) == len && !strncmp(p[k].name, argv[i], len)) q = &p[k];
        if (!q) {
            fprintf(stderr, "%s: %.*s: unknown parameter (try --help)\n", name, (int)len, argv[i]);
            return c->status = 2;
        }
        if (q->given++) return sph_case_refuse(c, q->name, "given twice");
        if (sph__case_set(c, q, eq + 1)) return 2;
    }
    return 0;
}

/* mkdir -p; 0 or errno. */
static inline int sph__case_mkdirs(const char *dir)
{
    char b[1024];
    size_t i, n = strlen(dir);
    if (n >= sizeof b) return ENAMETOOLONG;
    memcpy(b, dir, n + 1);
    for (i = 1; i <= n; i++)
        if (b[i] == '/' || b[i] == 0) {
            char ch = b[i];
            struct stat st;
            b[i] = 0;
            if (mkdir(b, 0777) != 0 && errno != EEXIST) return errno;
            if (stat(b, &st) != 0 || !S_ISDIR(st.st_mode)) return ENOTDIR;
            b[i] = ch;
        }
    return 0;
}

static inline int sph__case_match(const char *pats, const char *file)
{
    char pat[256];
    while (*pats) {
        size_t m = strcspn(pats, "|");
        if (m < sizeof pat) {
            memcpy(pat, pats, m);
            pat[m] = 0;
            if (m && fnmatch(pat, file, 0) == 0) return 1;
        }
        pats += m + (pats[m] == '|');
    }
    return 0;
}

/* Starts the run: t_end [s]; creates the output folder, removes this
 * case's earlier output there (frames, <case>.pvd, *.tmp and the files
 * matching outputs, '|'-separated fnmatch patterns, may be NULL), prints
 * the parameters on stderr (automatic ones as resolved). 0, or nonzero
 * with c.status = 1 and the reason on stderr. */
static inline int sph_case_start(sph_case *c, double t_end, const char *outputs)
{
    char own[512], path[1400];
    DIR *dp;
    struct dirent *de;
    int k, e;
    c->t_end = t_end;
    if ((e = sph__case_mkdirs(c->dir)) != 0)
        return sph_case_fail(c, SPH_ERR_IO, "cannot create the output folder %s: %s", c->dir, strerror(e)), 1;
    snprintf(own, sizeof own, "frame_[0-9][0-9][0-9][0-9]*.vtu|%s.pvd|*.tmp|%s", c->name, outputs ? outputs : "");
    if (c->resume) snprintf(own, sizeof own, "frame_[0-9][0-9][0-9][0-9]*.vtu|*.tmp");
    if (!(dp = opendir(c->dir)))
        return sph_case_fail(c, SPH_ERR_IO, "cannot read the output folder %s: %s", c->dir, strerror(errno)), 1;
    while ((de = readdir(dp)) != NULL)
        if (sph__case_match(own, de->d_name) &&
            !(c->resume && fnmatch("frame_[0-9][0-9][0-9][0-9]*.vtu", de->d_name, 0) == 0 &&
              atoi(de->d_name + 6) < c->resume_frames) &&
            unlink(sph_case_path(c, de->d_name, path, sizeof path)) != 0 && errno != ENOENT) {
            closedir(dp);
            return sph_case_fail(c, SPH_ERR_IO, "cannot remove the earlier %s: %s", path, strerror(errno)), 1;
        }
    closedir(dp);
    c->frames = (sph_vtk_frame *)malloc(SPH_CASE_MAX_FRAMES * sizeof *c->frames);
    if (!c->frames) return sph_case_fail(c, SPH_ERR_NOMEM, "out of memory"), 1;
    sph_vtk_series_init(&c->ser, c->frames, SPH_CASE_MAX_FRAMES);
    fprintf(stderr, "%s:", c->name);
    for (k = 0; k < c->np; k++) {
        const sph_case_param *q = &c->p[k];
        const char *s = q->choices;
        int i;
        if (q->is_resolved) fprintf(stderr, " %s=%g (auto)", q->name, q->resolved);
        else if (q->kind == SPH_CASE_KTEXT) {
            if (q->text && q->text[0]) fprintf(stderr, " %s=%s", q->name, q->text);
        }
        else if (q->kind == SPH_CASE_KCHOICE) {
            for (i = 0; i < *q->integer && strchr(s, '|'); i++) s = strchr(s, '|') + 1;
            fprintf(stderr, " %s=%.*s", q->name, (int)strcspn(s, "|"), s);
        } else fprintf(stderr, " %s=%g", q->name, q->real ? *q->real : (double)*q->integer);
    }
    fprintf(stderr, " out=%s", c->dir);
#ifdef _OPENMP
    fprintf(stderr, " (OpenMP, OMP_WAIT_POLICY=%s)", getenv("OMP_WAIT_POLICY") ? getenv("OMP_WAIT_POLICY") : "");
#endif
    fprintf(stderr, "\n");
    return 0;
}

/* A setup phase that may take a while: prints "<case>: <what> ..." now and
 * "done in X s" at the next call (what = NULL ends the last phase). */
static inline void sph_case_phase(sph_case *c, const char *what)
{
    double now = sph_case_clock();
    if (c->phase_t > 0) fprintf(stderr, " done in %.1f s\n", now - c->phase_t);
    c->phase_t = 0;
    if (what) {
        fprintf(stderr, "%s: %s ...", c->name, what);
        fflush(stderr);
        c->phase_t = now;
    }
}

/* Ends the phase begun by sph_case_phase when st is SPH_OK (0); otherwise
 * reports "<what>: <status>", sets c.status = 1 and returns 1 (the case
 * then ends: "geometry: domain error"). */
static inline int sph_case_phase_end(sph_case *c, int st, const char *what)
{
    if (st == SPH_OK) {
        sph_case_phase(c, NULL);
        return 0;
    }
    if (c->phase_t > 0) fputc('\n', stderr);
    c->phase_t = 0;
    sph_case_fail(c, st, "%s: %s", what, sph_status_str(st));
    return 1;
}

/* A new output clock with the given interval [s] (0: only t = 0 and
 * t_end); returns its id for sph_case_due, or -1 when all are used. */
static inline int sph_case_every(sph_case *c, double interval)
{
    if (c->nclock >= SPH_CASE_MAX_CLOCKS) return -1;
    c->every[c->nclock] = interval > 0 ? interval : 0;
    c->next[c->nclock] = 0;
    return c->nclock++;
}

static inline double sph__case_time(const sph_case *c, int k)
{
    double t = c->every[k] > 0 ? (double)c->next[k] * c->every[k] : (c->next[k] ? c->t_end : 0);
    return t < c->t_end ? t : c->t_end;
}

static inline int sph__case_reached(const sph_case *c, double t, double target)
{
    return t >= target - 1e-9 * c->t_end;
}

/* 1 when t [s] is t_end (within 1e-9 t_end). */
static inline int sph_case_done(const sph_case *c, double t)
{
    return sph__case_reached(c, t, c->t_end);
}

/* 1 (once) when t has reached clock k's next output time or t_end, then
 * moves the clock on past t. A clock with no interval is due at 0 and at
 * t_end only; an unknown k is never due. */
static inline int sph_case_is_due(const sph_case *c, int k, double t);
static inline int sph_case_due(sph_case *c, int k, double t)
{
    if (!sph_case_is_due(c, k, t)) return 0;
    if (sph_case_done(c, t)) c->next[k] = -1; /* t_end: due once, then never */
    else
        while (sph__case_reached(c, t, sph__case_time(c, k))) c->next[k]++;
    return 1;
}

/* 1 when clock k is due at t, as sph_case_due, but the clock is not moved
 * on (an output tied to another's number, e.g. a slice per frame). */
static inline int sph_case_is_due(const sph_case *c, int k, double t)
{
    return k >= 0 && k < c->nclock && c->next[k] >= 0 && sph__case_reached(c, t, sph__case_time(c, k));
}

/* The largest dt [s] from t that lands on the next output time of any
 * clock or on t_end; half the remaining interval when it lies between dt
 * and 2 dt (dt: the solver's dt of the coming step, 0: unknown), so the
 * interval ends in two equal steps, not a full one and a sliver. */
static inline double sph_case_dt_cap(const sph_case *c, double t, double dt)
{
    double next = c->t_end, rem;
    int k;
    for (k = 0; k < c->nclock; k++)
        if (c->next[k] >= 0 && !sph__case_reached(c, t, sph__case_time(c, k)) && sph__case_time(c, k) < next)
            next = sph__case_time(c, k);
    rem = next - t;
    if (dt > 0 && rem > dt && rem < 2 * dt) rem *= 0.5;
    return rem;
}

/* Writes frame_NNNN.vtu (N = c.frame, then incremented) of the n points x
 * with nf fields, at time t [s], and adds it to <case>.pvd. 0, or the
 * status with the file named on stderr and c.status = 1. */
static inline int sph_case_frame(sph_case *c, double t, int n, const double (*x)[3], int nf,
                                 const sph_vtk_field *f)
{
    char name[64], path[1400], pvd[1400];
    int st;
    snprintf(name, sizeof name, "frame_%04d.vtu", c->frame);
    snprintf(pvd, sizeof pvd, "%s/%s.pvd", c->dir, c->name);
    st = sph_vtk_write_points(sph_case_path(c, name, path, sizeof path), n, x, nf, f);
    if (st != SPH_OK) return sph_case_fail(c, st, "cannot write %s: %s", path, sph_status_str(st));
    st = sph_vtk_series_add(&c->ser, pvd, name, t);
    if (st != SPH_OK) return sph_case_fail(c, st, "cannot write %s: %s", pvd, sph_status_str(st));
    c->frame++;
    c->frame_t = t;
    return SPH_OK;
}

/* Writes a triangle wall file (sph_vtk_write_triangles) into the folder. */
static inline int sph_case_walls(sph_case *c, const char *file, int nv, const double (*x)[3],
                                 int nt, const int (*tri)[3])
{
    char path[1400];
    int st = sph_vtk_write_triangles(sph_case_path(c, file, path, sizeof path), nv, x, nt, tri, 0, NULL);
    return st == SPH_OK ? SPH_OK : sph_case_fail(c, st, "cannot write %s: %s", path, sph_status_str(st));
}

/* A solver call failed with st and the solver's message: reports it (with
 * "raise <cap_param>" after SPH_ERR_CAPACITY when the case has a parameter
 * for the capacity, e.g. "mirrors="); returns the exit status 1. */
static inline int sph_case_solver_failed(sph_case *c, int st, const char *msg, const char *cap_param)
{
    sph_case_fail(c, st, "%s: %s%s%s", sph_status_str(st), msg ? msg : "",
                  st == SPH_ERR_CAPACITY && cap_param ? "; if a capacity ran out, raise " : "",
                  st == SPH_ERR_CAPACITY && cap_param ? cap_param : "");
    return c->status;
}

static inline int sph__case_io(sph_case *c, sph_case_csv *w, const char *what)
{
    int e = errno;
    return sph_case_fail(c, SPH_ERR_IO, "cannot %s %s: %s", what, w->path, e ? strerror(e) : "write error");
}

/* Opens <folder>/<file> and writes header (one line, with its '\n').
 * atomic 0: a stream, every row on disk when sph_case_csv_row returns;
 * atomic 1: written to <file>.tmp, renamed by sph_case_csv_close. */
static inline int sph_case_csv_open(sph_case *c, sph_case_csv *w, const char *file,
                                    const char *header, int atomic);

/* Appends one row, printf-style (the format ends with '\n'): formatted
 * whole, then written at once. 0 or SPH_ERR_IO (file named on stderr). */
static inline int sph_case_csv_row(sph_case *c, sph_case_csv *w, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static inline int sph_case_csv_row(sph_case *c, sph_case_csv *w, const char *fmt, ...)
{
    char row[8192];
    size_t len, done = 0;
    off_t start;
    int m;
    va_list ap;
    va_start(ap, fmt);
    m = vsnprintf(row, sizeof row, fmt, ap);
    va_end(ap);
    if (m < 0 || (size_t)m >= sizeof row) {
        errno = EOVERFLOW;
        return sph__case_io(c, w, "format a row of");
    }
    len = (size_t)m;
    errno = 0;
    if (w->f) return fwrite(row, 1, len, w->f) == len ? SPH_OK : sph__case_io(c, w, "write");
    if (w->fd < 0) return sph__case_io(c, w, "write (not open)");
    start = lseek(w->fd, 0, SEEK_END);
    while (done < len) { /* one write for a regular file; the loop is for EINTR */
        ssize_t k = write(w->fd, row + done, len - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) { /* disk full or file too large: cut the partial row off again */
            int e = errno;
            if (done > 0 && start >= 0 && ftruncate(w->fd, start) != 0) e = errno;
            errno = e;
            return sph__case_io(c, w, "write");
        }
        done += (size_t)k;
    }
    return SPH_OK;
}

static inline int sph_case_csv_open(sph_case *c, sph_case_csv *w, const char *file,
                                    const char *header, int atomic)
{
    w->fd = -1;
    w->f = NULL;
    sph_case_path(c, file, w->path, sizeof w->path);
    snprintf(w->tmp, sizeof w->tmp, "%s.tmp", w->path);
    errno = 0;
    if (atomic) w->f = fopen(w->tmp, "w");
    else w->fd = open(w->path, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND, 0666);
    if (!w->f && w->fd < 0) return sph__case_io(c, w, "open");
    return header ? sph_case_csv_row(c, w, "%s", header) : SPH_OK;
}

/* Closes w (a rewritten file: flush, fsync when asked, rename over the
 * old one; on any failure the .tmp is removed and the old file stays).
 * Safe on a closed w. 0 or SPH_ERR_IO. */
static inline int sph_case_csv_close(sph_case *c, sph_case_csv *w)
{
    int ok = 1;
    errno = 0;
    if (w->f) {
        ok = !ferror(w->f) && fflush(w->f) == 0 && (!c->fsync || fsync(fileno(w->f)) == 0);
        ok = fclose(w->f) == 0 && ok;
        w->f = NULL;
        if (ok) ok = rename(w->tmp, w->path) == 0;
        if (!ok) {
            int e = errno;
            remove(w->tmp);
            errno = e;
        }
    } else if (w->fd >= 0) {
        ok = (!c->fsync || fsync(w->fd) == 0);
        ok = close(w->fd) == 0 && ok;
        w->fd = -1;
    }
    return ok ? SPH_OK : sph__case_io(c, w, "write");
}

/* A column of a table: the value of row i is v[i * stride]. */
typedef struct sph_case_col {
    const double *v;
    int stride;              /* doubles between rows (0: 1) */
} sph_case_col;

/* Writes <folder>/<file> whole and atomically (tmp + rename): head (one or
 * more lines, each with its '\n'), then for each i < n with keep[i] (keep
 * NULL: every i) one row of the ncol columns, each printed with fmt (e.g.
 * "%.6g"), comma-separated. 0 or SPH_ERR_IO (file named on stderr). */
static inline int sph_case_table(sph_case *c, const char *file, const char *head, int n,
                                 const unsigned char *keep, int ncol, const sph_case_col *col,
                                 const char *fmt)
{
    sph_case_csv w;
    char row[4096];
    int i, k, st = sph_case_csv_open(c, &w, file, head, 1);
    for (i = 0; i < n && st == SPH_OK; i++) {
        size_t m = 0;
        if (keep && !keep[i]) continue;
        for (k = 0; k < ncol && m < sizeof row - 2; k++) {
            if (k) row[m++] = ',';
            m += (size_t)snprintf(row + m, sizeof row - 1 - m, fmt,
                                  col[k].v[(size_t)i * (size_t)(col[k].stride ? col[k].stride : 1)]);
        }
        if (m >= sizeof row - 2) m = sizeof row - 2;
        row[m++] = '\n';
        row[m] = 0;
        st = sph_case_csv_row(c, &w, "%s", row);
    }
    return sph_case_csv_close(c, &w) != SPH_OK ? SPH_ERR_IO : st;
}

/* One progress line on stderr (rewritten in place, at most once a second
 * and at t_end): step, t [s], dt [s], CG iterations, elapsed and ETA [s]. */
static inline void sph_case_progress(sph_case *c, long step, double t, double dt, int iters)
{
    double now = sph_case_clock(), el = now - c->t_start;
    double eta = t > 0 ? el * (c->t_end - t) / t : 0;
    if (now - c->t_last < 1.0 && !sph_case_done(c, t)) return;
    c->t_last = now;
    fprintf(stderr, "\r%s: step %ld  t %.4g s  dt %.3g s  CG %d  elapsed %.0f s  ETA %.0f s   ",
            c->name, step, t, dt, iters, el, eta > 0 ? eta : 0);
    c->progress_open = 1;
    if (sph_case_done(c, t)) sph__case_eol(c);
}

/* Ends the run: st (the run's status; any earlier failure counts too) and
 * the summary printf-style, printed on stdout as "<case>: <summary> (ok)"
 * or "(failed)" (a summary ending in ')' gets ", ok)" inside it); a failure also gets its reason and the last good frame on
 * stderr. Frees what sph_case_start allocated. Returns the exit status. */
static inline int sph_case_end(sph_case *c, int st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static inline int sph_case_end(sph_case *c, int st, const char *fmt, ...)
{
    char line[1024];
    size_t m;
    va_list ap;
    if (st != SPH_OK && !c->status)
        sph_case_fail(c, st, "%s", sph_status_str(st));
    sph__case_eol(c);
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    m = strlen(line);
    if (m > 0 && line[m - 1] == ')') /* "(..., ok)": into the closing parenthesis */
        printf("%s: %.*s, %s)\n", c->name, (int)(m - 1), line, c->status ? "failed" : "ok");
    else
        printf("%s: %s (%s)\n", c->name, line, c->status ? "failed" : "ok");
    if (fflush(stdout) != 0 && !c->status) c->status = 1;
    if (c->status) {
        if (c->frame > 0)
            fprintf(stderr, "%s: failed: %s; last good frame kept: %s/frame_%04d.vtu (t = %.6g s)\n",
                    c->name, c->reason, c->dir, c->frame - 1, c->frame_t);
        else
            fprintf(stderr, "%s: failed: %s; no frame written\n", c->name, c->reason);
    }
    free(c->frames);
    c->frames = NULL;
    return c->status;
}

#endif /* SPH_CASE_H */
