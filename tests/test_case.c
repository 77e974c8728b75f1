/* test_case.c - sph_case.h and the example drivers built on it:
 *   - argument handling of the examples (out/bin/<example>, built by
 *     the Makefile before this test): a table of bad command lines, each
 *     must exit with status 2 and a message "<case>: <parameter>" naming
 *     the parameter; --help lists every parameter with default and range;
 *     values that must be accepted (model=viscous) are; the aneurysm
 *     case one step each of the small sac and the giant: the automatic dx,
 *     L, ds and neck printed with "(auto)", the summary, history.csv;
 *   - CSV streams: a child writing rows is SIGKILLed at a random moment,
 *     the file's last line must be whole (and the naive stdio writer, the
 *     same rows through fprintf, is shown to leave a cut line);
 *   - write failures: /dev/full, and a file size limit (RLIMIT_FSIZE, a
 *     full disk in miniature) for a stream and for an atomic rewrite: the
 *     error is returned and names the file, the stream keeps whole rows
 *     only, the atomic file keeps its old content and leaves no .tmp; a
 *     frame or wall file in a missing folder is an error naming it;
 *   - the output folder: created with its parents; the case's own earlier
 *     frames, .pvd, *.tmp and named outputs removed, other files kept;
 *   - time control: sph_case_dt_cap and sph_case_due against the output
 *     times enumerated independently (k * interval and t_end), for a table
 *     of t_end, intervals and solver dt, with no step below half the
 *     smaller of dt and the interval; and a real Poiseuille run with
 *     t_end=1e-4 ends at 1e-4 (its last error.csv row and its summary);
 *   - sph_run.h: the shared parameter rows refused by name out of their
 *     ranges (and absent where a case has no such row); a run on the solver
 *     whose frames, stream CSV and every-step CSV land on the output times
 *     enumerated independently and on t_end, with sph_run_frame_due
 *     announcing each frame and the table written whole at the end; the
 *     failure message ("raise mirrors=" only where the case has mirrors,
 *     and from a pipe too coarse for its mirror capacity);
 *     an allocation failure reported; sph_case_auto;
 *   - restart (sph_run.h's restart=, checkpoint=, t_stop=): taylor_green
 *     and injury_pipe (the thrombus model's state) run to t_end, and again
 *     stopped at t_stop then continued from its checkpoint: every file
 *     (checkpoint, frames, .pvd, CSVs) and the summary byte for byte the
 *     same; a CSV that a later, lost part of the run had lengthened is cut
 *     back to the checkpoint (a naive append is shown to repeat rows); a
 *     foreign, truncated, corrupt file, another case's checkpoint and other
 *     parameters refused with the reason, before anything is written; a
 *     failed step leaves checkpoint_failed.bin and last_good.vtu, and the
 *     run continued from it with a larger capacity ends as a fresh one.
 */
#define _POSIX_C_SOURCE 200112L
#include "sph/sph_run.h"
#include "tests/check.h"
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#define DIR "out/test_case"

static char cap_buf[8192];
static int cap_fd = -1;

/* stderr into a file until capture_end, which returns what was written. */
static void capture_begin(void)
{
    int fd = open(DIR "/stderr.txt", O_WRONLY | O_CREAT | O_TRUNC, 0666);
    fflush(stderr);
    cap_fd = dup(2);
    dup2(fd, 2);
    close(fd);
}

static const char *capture_end(void)
{
    FILE *f;
    size_t n = 0;
    fflush(stderr);
    dup2(cap_fd, 2);
    close(cap_fd);
    cap_buf[0] = 0;
    if ((f = fopen(DIR "/stderr.txt", "r"))) {
        n = fread(cap_buf, 1, sizeof cap_buf - 1, f);
        fclose(f);
    }
    cap_buf[n] = 0;
    return cap_buf;
}

static long slurp(const char *path, char *buf, long cap)
{
    FILE *f = fopen(path, "rb");
    long n = 0;
    if (!f) return -1;
    n = (long)fread(buf, 1, (size_t)cap - 1, f);
    buf[n] = 0;
    fclose(f);
    return n;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* ---- the examples' command lines ----------------------------------------- */

typedef struct { const char *exe, *args, *param; } bad_line;

static const bad_line BAD[] = {
    {"poiseuille", "h_dx=1.05", "h_dx"}, {"poiseuille", "h_dx=-2", "h_dx"},
    {"poiseuille", "h_dx=0.3", "h_dx"}, {"poiseuille", "g=0", "g"},
    {"poiseuille", "shift=7", "shift"}, {"poiseuille", "shift=1", "shift"},
    {"poiseuille", "nx=8.9", "nx"}, {"poiseuille", "tol=0", "tol"},
    {"poiseuille", "eta2=-1", "eta2"}, {"poiseuille", "t_end=-1", "t_end"},
    {"poiseuille", "ny=20 ny=30", "ny"}, {"poiseuille", "foo=1", "foo"},
    {"poiseuille", "ny=abc", "ny"}, {"poiseuille", "dim=4", "dim"},
    {"poiseuille", "lap_raw=2", "lap_raw"}, {"poiseuille", "mirrors=2", "mirrors"},
    {"poiseuille", "frames=-1", "frames"}, {"poiseuille", "nu=nan", "nu"},
    {"poiseuille", "ny", "ny"}, {"poiseuille", "out=a out=b", "out"},
    {"taylor_green", "cfl=0", "cfl"}, {"taylor_green", "cfl=-1", "cfl"},
    {"taylor_green", "tol=0", "tol"}, {"taylor_green", "shift_coef=-1", "shift_coef"},
    {"taylor_green", "shift=none shift_coef=1", "shift_coef"}, {"taylor_green", "shift=7", "shift"},
    {"taylor_green", "nx=8.9", "nx"}, {"taylor_green", "re=0", "re"},
    {"taylor_green", "t_end=0", "t_end"}, {"taylor_green", "h_dx=1.05", "h_dx"},
    {"pipe_tracer", "rho=0", "rho"}, {"pipe_tracer", "d2=1", "d2"},
    {"pipe_tracer", "dx=1e-4 d2=0.05", "dx"}, {"pipe_tracer", "px=0.5", "px"},
    {"pipe_tracer", "dx=1e-3", "dx"}, /* 7.5 across d1: the flow drained the pipe and blew up */
    {"pipe_tracer", "cfl=0", "cfl"}, {"pipe_tracer", "u_mean=0", "u_mean"},
    {"pipe_tracer", "fill=0.5", "fill"}, {"pipe_tracer", "tol=-1", "tol"},
    {"injury_pipe", "rho=-1", "rho"}, {"injury_pipe", "E=0", "E"},
    {"injury_pipe", "model=viscous E=5", "E"}, {"injury_pipe", "act_dist=-1", "act_dist"},
    {"injury_pipe", "model=thrombus act_dist=0.001", "act_dist"}, {"injury_pipe", "model=7", "model"},
    {"injury_pipe", "model=1", "model"}, {"injury_pipe", "model=viscous amp=10", "amp"},
    {"injury_pipe", "dx=1e-5", "dx"}, {"injury_pipe", "t_end=0", "t_end"},
    /* the shared rows of sph_run.h: each case's range kept */
    {"injury_pipe", "mirrors=0.4", "mirrors"}, {"pipe_tracer", "mirrors=51", "mirrors"},
    {"pipe_tracer", "max_n=0", "max_n"}, {"injury_pipe", "max_n=2e9", "max_n"},
    {"taylor_green", "frames=1001", "frames"}, {"injury_pipe", "frames=2.5", "frames"},
    {"pipe_tracer", "nu=2", "nu"}, {"injury_pipe", "nu=0", "nu"}, {"poiseuille", "nu=0", "nu"},
    {"pipe_tracer", "rho=2e5", "rho"}, {"taylor_green", "t_end=1001", "t_end"},
    {"injury_pipe", "t_end=101", "t_end"}, {"poiseuille", "t_end=2e6", "t_end"},
    {"taylor_green", "tol=0.1", "tol"}, {"pipe_tracer", "cfl=1.5", "cfl"},
    {"poiseuille", "h_dx=2.1", "h_dx"}, {"taylor_green", "eta2=0", "eta2"},
    {"taylor_green", "shift=fick", "shift"}, {"poiseuille", "dim=3 mirrors=0.1", "mirrors"},
    {"injury_pipe", "tol=1e-6", "tol"}, {"injury_pipe", "cfl=0.2", "cfl"}, /* rows it has not */
    {"taylor_green", "mirrors=2", "mirrors"}, {"poiseuille", "rho=1000", "rho"},
    /* sph_run.h's restart rows */
    {"taylor_green", "checkpoint=-1", "checkpoint"}, {"injury_pipe", "t_stop=-0.1", "t_stop"},
    {"poiseuille", "checkpoint=abc", "checkpoint"}, {"pipe_tracer", "restart=a restart=b", "restart"},
    {"bfs", "inflow=foo", "inflow"}, {"bfs", "dx=5e-3", "dx"}, {"bfs", "dim=4", "dim"},
    {"bfs", "dim=2 dx=1e-3", "dx"}, /* 2.5 across the 2D step: the PPE diverged at step 3 */
    {"bfs", "ramp=-1", "ramp"}, {"bfs", "dim=2 amp_dist=0.01", "amp_dist"}, {"bfs", "dx=1e-4 max_n=1e5", "dx"},
    {"laa", "rhythm=af", "rhythm"}, {"laa", "dx=1e-5", "dx"}, {"laa", "dx=2e-4 max_n=1e5", "dx"},
    {"laa", "nfiles=1", "nfiles"}, {"laa", "cycle=0", "cycle"}, {"laa", "alpha=-1", "alpha"},
    {"laa", "drop=0.95", "drop"}, {"laa", "thrombus=1", "thrombus"}, /* with sinus */
    {"laa", "rhythm=fibrillation thrombus=1 phi=0", "phi"},
    {"aneurysm", "sac=medium", "sac"}, {"aneurysm", "dx=1e-3", "dx"}, /* 5.2 across D, under 8 */
    {"aneurysm", "sac=giant diverter=1", "diverter"}, {"aneurysm", "th0=1e-9", "th0"}, /* giant's rows */
    {"aneurysm", "amp_a=10", "amp_a"}, {"aneurysm", "ssr_t=5", "ssr_t"}, {"aneurysm", "amp_n=1", "amp_n"},
    {"aneurysm", "rw=1e-4", "rw"}, {"aneurysm", "c_fd=1", "c_fd"}, /* the diverter's rows without it */
    {"aneurysm", "diverter=1 dx=5e-4", "dx"}, /* over the wire's diameter */
    {"aneurysm", "diverter=1 geometry=my.stl", "geometry"}, {"aneurysm", "neck=6e-3", "neck"}, /* > ds */
    {"aneurysm", "dx=2e-5 max_n=1e5", "dx"}, {"aneurysm", "E=0", "E"}, {"aneurysm", "diverter=1 pitch=0", "pitch"},
    {"aneurysm", "sac=giant t_flow=-1", "t_flow"}, {"aneurysm", "D=0", "D"},
};

static void examples_args(void)
{
    const char *ex[] = {"poiseuille", "taylor_green", "pipe_tracer", "injury_pipe", "bfs", "aneurysm", "laa"};
    char cmd[512], want[96], out[16384];
    int k, rc;
    for (k = 0; k < (int)(sizeof BAD / sizeof BAD[0]); k++) {
        snprintf(cmd, sizeof cmd, "out/bin/%s %s out=" DIR "/bad >" DIR "/o.txt 2>" DIR "/e.txt",
                 BAD[k].exe, BAD[k].args);
        if (strstr(BAD[k].args, "out=")) /* the out= twice line */
            snprintf(cmd, sizeof cmd, "out/bin/%s %s >" DIR "/o.txt 2>" DIR "/e.txt", BAD[k].exe, BAD[k].args);
        rc = system(cmd);
        snprintf(want, sizeof want, "%s: %s", BAD[k].exe, BAD[k].param);
        slurp(DIR "/e.txt", out, sizeof out);
        if (!(WIFEXITED(rc) && WEXITSTATUS(rc) == 2 && strstr(out, want)))
            printf("refusal: %s %s -> exit %d, stderr '%s' (want '%s')\n", BAD[k].exe, BAD[k].args,
                   WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out, want);
        CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 2);
        CHECK(strstr(out, want) != NULL);
        CHECK(!exists(DIR "/bad")); /* refused before anything is written */
    }
    /* h_dx=0 (and the default) is the solver's rule, 1.3 in 2D and 1.41 in 3D (sph_isph.h) */
    rc = system("out/bin/poiseuille h_dx=0 ny=8 t_end=1e-4 frames=0 out=" DIR "/hdx >" DIR "/o.txt 2>" DIR "/e.txt");
    slurp(DIR "/e.txt", out, sizeof out);
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0 && strstr(out, " h_dx=1.3 (auto) ") != NULL);
    rc = system("out/bin/poiseuille dim=3 ny=8 nx=8 t_end=1e-4 frames=0 out=" DIR "/hdx >" DIR "/o.txt 2>" DIR
                "/e.txt");
    slurp(DIR "/e.txt", out, sizeof out);
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0 && strstr(out, " h_dx=1.41 (auto) ") != NULL);
    /* model=viscous is accepted: the run then stops at the size check (dx) */
    rc = system("out/bin/injury_pipe model=viscous dx=1e-5 >" DIR "/o.txt 2>" DIR "/e.txt");
    slurp(DIR "/e.txt", out, sizeof out);
    CHECK(strstr(out, "injury_pipe: dx") != NULL && strstr(out, "model") == NULL);
    for (k = 0; k < 7; k++) {
        snprintf(cmd, sizeof cmd, "out/bin/%s --help >" DIR "/o.txt 2>" DIR "/e.txt", ex[k]);
        rc = system(cmd);
        CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
        slurp(DIR "/o.txt", out, sizeof out);
        CHECK(strstr(out, "usage: ") && strstr(out, "default") && strstr(out, "range") && strstr(out, "out "));
    }
    slurp(DIR "/o.txt", out, sizeof out); /* laa's help */
    CHECK(strstr(out, "sinus|fibrillation") != NULL);
    rc = system("out/bin/bfs --help >" DIR "/o.txt 2>" DIR "/e.txt");
    slurp(DIR "/o.txt", out, sizeof out);
    CHECK(strstr(out, "parabolic|flat") != NULL);
    rc = system("out/bin/injury_pipe --help >" DIR "/o.txt 2>" DIR "/e.txt");
    slurp(DIR "/o.txt", out, sizeof out);
    CHECK(strstr(out, "thrombus|viscous|aggregation|none") != NULL);
    rc = system("out/bin/aneurysm --help >" DIR "/o.txt 2>" DIR "/e.txt");
    slurp(DIR "/o.txt", out, sizeof out);
    CHECK(strstr(out, "giant|small") != NULL && strstr(out, "t_species") != NULL);
}

/* ---- CSV rows after SIGKILL ---------------------------------------------- */

/* Writes rows of varying length until killed; naive: through stdio. After
 * the first 100 rows it writes one byte to ready, so that the kill lands
 * in the middle of the stream, however busy the machine (a kill before the
 * file has its header would test nothing). */
static void writer(const char *file, int naive, int ready)
{
    sph_case cs;
    sph_case_csv w;
    char *argv[2] = {(char *)"w", (char *)"out=" DIR "/kill"};
    long i;
    FILE *f = NULL;
    if (sph_case_args(&cs, "writer", 2, argv, NULL, 0) || sph_case_start(&cs, 1, NULL)) _exit(3);
    if (naive) f = fopen(DIR "/kill/naive.csv", "w");
    else if (sph_case_csv_open(&cs, &w, file, "i,a,b,c\n", 0)) _exit(4);
    for (i = 0;; i++) {
        double a = 1.0 / (double)(i + 1);
        if (naive) fprintf(f, "%ld,%.17g,%.*f,end\n", i, a, (int)(i % 23), a);
        else if (sph_case_csv_row(&cs, &w, "%ld,%.17g,%.*f,end\n", i, a, (int)(i % 23), a)) _exit(5);
        if (i == 100 && write(ready, "r", 1) != 1) _exit(6);
    }
}

/* 1 when the file is non-empty, ends with '\n' and every line has 4 fields
 * (the header, then rows ending in "end"). */
static int whole(const char *path)
{
    static char buf[1 << 22];
    long n = slurp(path, buf, sizeof buf), i, fields = 1;
    if (n <= 0 || buf[n - 1] != '\n') return 0;
    for (i = 0; i < n; i++) {
        if (buf[i] == ',') fields++;
        if (buf[i] == '\n') {
            if (fields != 4 || (i >= 3 && strncmp(buf + i - 3, "end", 3) && strncmp(buf + i - 1, "c", 1))) return 0;
            fields = 1;
        }
    }
    return 1;
}

static void csv_kill(void)
{
    int k, naive_cut = 0;
    srand(12345);
    for (k = 0; k < 10; k++) {
        int naive = k >= 6, st, pfd[2];
        pid_t pid;
        char r;
        if (pipe(pfd) != 0) { CHECK(0); return; }
        pid = fork();
        if (pid == 0) writer("rows.csv", naive, pfd[1]);
        {
            struct timespec ts = {0, 0};
            ts.tv_nsec = 1000000L + (long)(rand() % 50) * 1000000L; /* 1 - 50 ms past row 100 */
            CHECK(read(pfd[0], &r, 1) == 1);
            nanosleep(&ts, NULL);
        }
        close(pfd[0]);
        close(pfd[1]);
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
        CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
        if (!naive) CHECK(whole(DIR "/kill/rows.csv"));
        else naive_cut += !whole(DIR "/kill/naive.csv");
    }
    printf("SIGKILL: 6 of 6 stream files whole; naive stdio writer cut %d of 4\n", naive_cut);
    CHECK(naive_cut >= 1); /* the naive variant fails where the row-whole one holds */
}

/* ---- write failures ------------------------------------------------------- */

static void write_failures(void)
{
    sph_case cs;
    sph_case_csv w;
    char *argv[2] = {(char *)"w", (char *)"out=" DIR "/fail"};
    const char *msg;
    char buf[4096];
    int st, status;
    pid_t pid;
    double x[2][3] = {{0, 0, 0}, {1, 0, 0}};
    int tri[1][3] = {{0, 1, 0}};
    CHECK_EQ_INT(sph_case_args(&cs, "writer", 2, argv, NULL, 0), 0);
    CHECK_EQ_INT(sph_case_start(&cs, 1, NULL), 0);
    /* /dev/full: the open works, the first row fails */
    snprintf(cs.dir, sizeof cs.dir, "/dev");
    capture_begin();
    st = sph_case_csv_open(&cs, &w, "full", "a,b\n", 0);
    msg = capture_end();
    CHECK_EQ_INT(st, SPH_ERR_IO);
    CHECK_EQ_INT(cs.status, 1);
    CHECK(strstr(msg, "/dev/full") != NULL);
    sph_case_csv_close(&cs, &w);
    /* missing folder: frame and walls name their file */
    cs.status = 0; cs.reason[0] = 0;
    snprintf(cs.dir, sizeof cs.dir, DIR "/no/such/folder");
    capture_begin();
    st = sph_case_walls(&cs, "walls.vtu", 2, (const double (*)[3])x, 1, (const int (*)[3])tri);
    msg = capture_end();
    CHECK_EQ_INT(st, SPH_ERR_IO);
    CHECK(strstr(msg, DIR "/no/such/folder/walls.vtu") != NULL);
    capture_begin();
    st = sph_case_frame(&cs, 0.0, 2, (const double (*)[3])x, 0, NULL);
    msg = capture_end();
    CHECK_EQ_INT(st, SPH_ERR_IO);
    CHECK(strstr(msg, "frame_0000.vtu") != NULL);
    CHECK_EQ_INT(cs.frame, 0);
    /* a file size limit in a child: stream rows stay whole, the atomic file
     * keeps its old content */
    snprintf(cs.dir, sizeof cs.dir, DIR "/fail");
    {
        FILE *f = fopen(DIR "/fail/profile.csv", "w");
        fputs("old,content\n", f);
        fclose(f);
    }
    pid = fork();
    if (pid == 0) {
        struct rlimit rl;
        sph_case_col col[2];
        double v[4000];
        int i, code = 0, fd;
        signal(SIGXFSZ, SIG_IGN);
        rl.rlim_cur = rl.rlim_max = 20000;
        setrlimit(RLIMIT_FSIZE, &rl);
        fd = open("/dev/null", O_WRONLY); /* keep the child quiet */
        dup2(fd, 2);
        cs.status = 0;
        if (sph_case_csv_open(&cs, &w, "stream.csv", "i,a,b,c\n", 0)) _exit(10);
        for (i = 0; i < 100000; i++)
            if (sph_case_csv_row(&cs, &w, "%d,%.17g,%.*f,end\n", i, 1.0 / (i + 1), i % 23, 1.0 / (i + 1))) break;
        if (i == 100000 || cs.status != 1) code |= 1; /* the failure went unseen */
        sph_case_csv_close(&cs, &w);
        for (i = 0; i < 4000; i++) v[i] = 1.0 / (i + 3.0);
        col[0].v = v; col[0].stride = 1; col[1].v = v + 1; col[1].stride = 1;
        if (sph_case_table(&cs, "profile.csv", "a,b\n", 3999, NULL, 2, col, "%.17g") != SPH_ERR_IO) code |= 2;
        _exit(code);
    }
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    CHECK(whole(DIR "/fail/stream.csv"));
    CHECK(slurp(DIR "/fail/profile.csv", buf, sizeof buf) > 0 && !strcmp(buf, "old,content\n"));
    CHECK(!exists(DIR "/fail/profile.csv.tmp"));
    free(cs.frames);
}

/* ---- the output folder ---------------------------------------------------- */

static void folder(void)
{
    const char *stale[] = {"frame_0000.vtu", "frame_0012.vtu", "frame_12345.vtu", "clean.pvd", "frame_0003.vtu.tmp",
                           "profile.csv.tmp", "error.csv", "slice_0004.csv"};
    const char *kept[] = {"notes.txt", "frame_old.vtu", "other.pvd", "error.csv.bak", "slice_x.csv"};
    char path[512], *argv[2] = {(char *)"c", (char *)"out=" DIR "/clean/a/b"};
    sph_case cs;
    int k;
    system("rm -rf " DIR "/clean");
    CHECK_EQ_INT(sph_case_args(&cs, "clean", 2, argv, NULL, 0), 0);
    capture_begin();
    CHECK_EQ_INT(sph_case_start(&cs, 1, "error.csv|slice_[0-9]*.csv"), 0); /* creates a/b */
    capture_end();
    CHECK(exists(DIR "/clean/a/b"));
    for (k = 0; k < 8 + 5; k++) {
        FILE *f;
        snprintf(path, sizeof path, DIR "/clean/a/b/%s", k < 8 ? stale[k] : kept[k - 8]);
        f = fopen(path, "w");
        fputs("x\n", f);
        fclose(f);
    }
    free(cs.frames);
    CHECK_EQ_INT(sph_case_args(&cs, "clean", 2, argv, NULL, 0), 0);
    capture_begin();
    CHECK_EQ_INT(sph_case_start(&cs, 1, "error.csv|slice_[0-9]*.csv"), 0);
    capture_end();
    for (k = 0; k < 8 + 5; k++) {
        snprintf(path, sizeof path, DIR "/clean/a/b/%s", k < 8 ? stale[k] : kept[k - 8]);
        if (exists(path) != (k >= 8)) printf("folder: %s %s\n", path, k < 8 ? "not removed" : "removed");
        CHECK(exists(path) == (k >= 8));
    }
    free(cs.frames);
}

/* ---- time control ---------------------------------------------------------- */

typedef struct { double t_end, iv[2], dt; } time_case;

static void times(void)
{
    static const time_case T[] = {
        {1.0, {0.1, 0.01}, 0.0123}, {1.0, {0.3, 0}, 0.07}, {1e-4, {1e-6, 0}, 2e-3},
        {0.4, {0.4 / 8, 2e-3}, 7.7e-4}, {2.5, {1.0, 0}, 0.6}, {1e-4, {0, 0}, 2e-3},
        {1.0, {0.1, 0}, 0.1}, {3.0, {0.7, 0.2}, 0.0999},
    };
    int c, k, j;
    for (c = 0; c < (int)(sizeof T / sizeof T[0]); c++) {
        sph_case cs;
        double t = 0, want[2][4000], got[2][4000], minstep = HUGE_VAL, lim;
        int nw[2] = {0, 0}, ng[2] = {0, 0}, ck[2], steps = 0, bad = 0;
        memset(&cs, 0, sizeof cs);
        cs.name = "times";
        cs.t_end = T[c].t_end;
        for (k = 0; k < 2; k++) {
            ck[k] = T[c].iv[k] > 0 ? sph_case_every(&cs, T[c].iv[k]) : -1;
            /* independent list: k * interval up to t_end, and t_end */
            for (j = 0; ck[k] >= 0 && j * T[c].iv[k] < T[c].t_end * (1 - 1e-12); j++) want[k][nw[k]++] = j * T[c].iv[k];
            if (ck[k] >= 0) want[k][nw[k]++] = T[c].t_end;
        }
        for (;;) {
            double cap, step;
            for (k = 0; k < 2; k++)
                if (sph_case_due(&cs, ck[k], t) && ng[k] < 4000) got[k][ng[k]++] = t;
            if (sph_case_done(&cs, t)) break;
            cap = sph_case_dt_cap(&cs, t, T[c].dt);
            step = cap < T[c].dt ? cap : T[c].dt;
            if (step < minstep && !sph_case_done(&cs, t + step)) minstep = step;
            t += step;
            if (++steps > 100000) { bad = 1; break; }
        }
        CHECK(!bad);
        CHECK(fabs(t - T[c].t_end) <= 1e-12 * T[c].t_end); /* t_end reached, not passed */
        for (k = 0; k < 2; k++) {
            CHECK_EQ_INT(ng[k], nw[k]);
            for (j = 0; j < ng[k] && j < nw[k]; j++)
                if (fabs(got[k][j] - want[k][j]) > 1e-12 * T[c].t_end) {
                    printf("times case %d clock %d: output %d at %.17g, want %.17g\n", c, k, j, got[k][j], want[k][j]);
                    CHECK(0);
                    break;
                }
        }
        /* no sliver: every step but the last at least half of min(dt, smallest interval) */
        lim = T[c].dt;
        for (k = 0; k < 2; k++)
            if (T[c].iv[k] > 0 && T[c].iv[k] < lim) lim = T[c].iv[k];
        if (minstep < HUGE_VAL) CHECK(minstep >= 0.5 * lim * (1 - 1e-9));
    }
    /* first step of a small t_end: the cap is t_end itself */
    {
        sph_case cs;
        memset(&cs, 0, sizeof cs);
        cs.t_end = 1e-4;
        CHECK(sph_case_dt_cap(&cs, 0, 2e-3) == 1e-4);
        CHECK(sph_case_dt_cap(&cs, 0, 0) == 1e-4);
    }
}

/* A real run: Poiseuille with t_end=1e-4 ends at 1e-4. */
/* The planar step, a few steps: exit 0, the summary line, the outputs' rows. */
static void bfs_run(void)
{
    static char buf[1 << 16];
    long n;
    int rc = system("OMP_NUM_THREADS=1 out/bin/bfs dim=2 dx=5e-4 t_end=0.01 frame_dt=0.01 out=" DIR "/bfs >" DIR
                    "/bfs.txt 2>" DIR "/bfs.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    slurp(DIR "/bfs.txt", buf, sizeof buf);
    CHECK(strstr(buf, "bfs: dim 2 dx 0.5 mm parabolic t 0.01 s: reattachment ") != NULL);
    CHECK(strstr(buf, "(thesis 17 mm = 6.8 d)") != NULL && strstr(buf, "s (ok)") != NULL);
    n = slurp(DIR "/bfs/history.csv", buf, sizeof buf);
    CHECK(n > 0 && !strncmp(buf, "t,reattach_m,", 13) && strstr(buf, "\n0,") != NULL);
    n = slurp(DIR "/bfs/probes.csv", buf, sizeof buf); /* t = 0 and 0.01: five points each */
    CHECK(n > 0 && strstr(buf, "\n0.01,E,") != NULL && !strstr(buf, "nan"));
    CHECK(exists(DIR "/bfs/bfs.pvd") && !exists(DIR "/bfs/walls.vtu")); /* 2D walls: no walls.vtu */
    /* a clot that reaches the outlet ends the run there, not as a converged length: the channel at
     * rest (SSR 0) with Phi everywhere turns solid within the first history row after t_clot */
    rc = system("OMP_NUM_THREADS=1 out/bin/bfs dim=2 dx=5e-4 t_end=0.5 t_species=0 t_clot=0.01 amp_dist=1 "
                "frame_dt=0.05 out=" DIR "/bfso >" DIR "/bfso.txt 2>" DIR "/bfso.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    slurp(DIR "/bfso.txt", buf, sizeof buf);
    CHECK(strstr(buf, "bfs: dim 2 dx 0.5 mm parabolic t 0.05 s (clot at the outlet): ") != NULL);
    CHECK(strstr(buf, "step clot length 10") != NULL); /* 100 mm and more */
}

/* The aneurysm cases, one step each: the automatic values printed (the small sac's and the giant's), exit 0,
 * the summary line and history.csv's first row. */
static void aneurysm_run(void)
{
    static char buf[1 << 16];
    long n;
    int rc = system("OMP_NUM_THREADS=1 out/bin/aneurysm t_end=1e-5 frames=0 out=" DIR "/an >" DIR "/an.txt 2>" DIR
                    "/an.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    slurp(DIR "/an.err", buf, sizeof buf);
    CHECK(strstr(buf, " sac=small diverter=0 dx=0.0004 (auto) ") != NULL && strstr(buf, " L=0.0208 (auto) ") &&
          strstr(buf, " ds=0.0052 (auto) neck=0.00364 (auto) ") && strstr(buf, "AR 1.22,"));
    slurp(DIR "/an.txt", buf, sizeof buf);
    CHECK(strstr(buf, "aneurysm: sac small dx 0.4 mm, 6724 particles (0 wire), t 1e-05 s: sac occlusion 0.0000,") &&
          strstr(buf, "; no solid; wall ") && strstr(buf, "s (ok)"));
    n = slurp(DIR "/an/history.csv", buf, sizeof buf);
    CHECK(n > 0 && !strncmp(buf, "t,sac_particles,sac_solid,occlusion,", 36) && strstr(buf, "\n0,892,0,0,0,0,0,"));
    CHECK(exists(DIR "/an/geometry.stl") && exists(DIR "/an/slice.csv"));
    rc = system("OMP_NUM_THREADS=1 out/bin/aneurysm sac=giant t_end=1e-5 frames=0 out=" DIR "/an >" DIR
                "/an.txt 2>" DIR "/an.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    slurp(DIR "/an.err", buf, sizeof buf);
    CHECK(strstr(buf, " sac=giant diverter=0 dx=0.00065 (auto) ") != NULL && strstr(buf, " L=0.104 (auto) ") &&
          strstr(buf, " ds=0.026 (auto) neck=0.0104 (auto) ") && strstr(buf, "AR 2.40,"));
}

static void poiseuille_run(void)
{
    static char buf[1 << 16];
    char *last;
    long n;
    int rc = system("OMP_NUM_THREADS=1 out/bin/poiseuille t_end=1e-4 frames=2 out=" DIR "/pois >" DIR
                    "/pois.txt 2>" DIR "/pois.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    n = slurp(DIR "/pois/error.csv", buf, sizeof buf);
    CHECK(n > 2 && buf[n - 1] == '\n');
    if (n > 2) {
        buf[n - 1] = 0;
        last = strrchr(buf, '\n');
        CHECK(last && fabs(strtod(last + 1, NULL) - 1e-4) <= 1e-16);
    }
    slurp(DIR "/pois.txt", buf, sizeof buf);
    CHECK(strstr(buf, " t 0.0001 s:") != NULL && strstr(buf, ", ok)") != NULL);
    n = slurp(DIR "/pois/poiseuille.pvd", buf, sizeof buf);
    CHECK(n > 0 && strstr(buf, "frame_0002.vtu") && !strstr(buf, "frame_0003.vtu"));
    last = strstr(buf, "frame_0002.vtu") ? strrchr(buf, '=') : NULL; /* ... timestep="t" ... file="frame_0002.vtu" */
    {
        char *ts = strstr(buf, "timestep=\"");
        double tl = -1;
        while (ts) { tl = strtod(ts + 10, NULL); ts = strstr(ts + 10, "timestep=\""); }
        CHECK(fabs(tl - 1e-4) <= 1e-16); /* the last frame at t_end */
    }
    (void)last;
    /* OpenMP waits passively unless the user chose a policy (sph_case_args
     * restarts the program with OMP_WAIT_POLICY=passive); the parameter
     * line on stderr says which policy the run had */
    rc = system("env -u OMP_WAIT_POLICY OMP_NUM_THREADS=2 out/bin/poiseuille t_end=1e-4 frames=0 out=" DIR
                "/pois2 >/dev/null 2>" DIR "/pois2.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    slurp(DIR "/pois2.err", buf, sizeof buf);
    CHECK(strstr(buf, "(OpenMP, OMP_WAIT_POLICY=passive)") != NULL);
    rc = system("OMP_WAIT_POLICY=active OMP_NUM_THREADS=2 out/bin/poiseuille t_end=1e-4 frames=0 out=" DIR
                "/pois2 >/dev/null 2>" DIR "/pois2.err");
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    slurp(DIR "/pois2.err", buf, sizeof buf);
    CHECK(strstr(buf, "(OpenMP, OMP_WAIT_POLICY=active)") != NULL);
}

/* ---- sph_run.h --------------------------------------------------------------- */

/* A 2D periodic box of decaying Taylor-Green vortices on the solver: its
 * frames, a stream CSV on a clock, an every-step CSV and an end table. */
static void run_loop(void)
{
    const double L = 1e-3, U = 1e-3, k = 2 * SPH_KERNEL_PI / L, iv = 7e-4; /* [m], [m/s], [1/m], [s] */
    static char buf[1 << 17];
    sph_isph_desc d = {0};
    sph_isph s;
    sph_case cs;
    sph_run r = {0};
    char *argv[3] = {(char *)"loop", (char *)"out=" DIR "/loop", (char *)"t_end=0.005"};
    sph_case_param P[] = {
        SPH_RUN_T_END(&r.t_end, 0.01, 10), SPH_RUN_NU(&d.nu, 1e-6), SPH_RUN_FRAMES(&r.frames, 3),
    };
    int i, nx = 12, ck, ce, kt, announced = 0, rows = 0, nt;
    double t_prev = -1, minstep = HUGE_VAL;
    CHECK_EQ_INT(sph_case_args(&cs, "loop", 3, argv, P, 3), 0);
    capture_begin();
    CHECK_EQ_INT(sph_run_start(&r, &cs, "times.csv|steps.csv|end.csv"), 0);
    d.dim = 2; d.dx = L / nx; d.hi[0] = d.hi[1] = L; d.periodic[0] = d.periodic[1] = 1;
    CHECK_EQ_INT(sph_run_init(&r, &s, &d, nx * nx, NULL), 0);
    for (i = 0; i < nx * nx; i++) {
        double *x = s.x[i];
        x[0] = (i % nx + 0.5) * d.dx; x[1] = (i / nx + 0.5) * d.dx;
        s.u[i][0] = U * sin(k * x[0]) * cos(k * x[1]); s.u[i][1] = -U * cos(k * x[0]) * sin(k * x[1]);
    }
    CHECK_EQ_INT(sph_run_field(&r, sph_vtk_vector("velocity", s.u[0])), SPH_OK);
    ck = sph_run_csv(&r, "times.csv", "t\n", iv);
    ce = sph_run_csv(&r, "steps.csv", "t\n", 0);
    CHECK(ck >= 0 && ce >= 0);
    do {
        if (sph_run_due(&r, ck)) sph_run_row(&r, ck, "%.17g\n", s.t);
        if (sph_run_due(&r, ce)) sph_run_row(&r, ce, "%.17g\n", s.t);
        if (sph_run_frame_due(&r)) announced++;
        if (t_prev >= 0 && s.t - t_prev < minstep && !sph_case_done(&cs, s.t)) minstep = s.t - t_prev;
        t_prev = s.t;
        rows++;
    } while (sph_run_step(&r));
    kt = sph_run_table(&r, "end.csv", "i,u\n");
    for (i = 0; i < 3; i++) sph_run_row(&r, kt, "%d,%.17g\n", i, s.u[i][0]);
    CHECK(fabs(s.t - 0.005) <= 1e-12 * 0.005);  /* t_end reached, not passed */
    CHECK(r.cg_sum >= s.step && r.cg_max > 0);
    CHECK(sph_run_wall(&r) > 0);
    nt = (int)s.step;
    CHECK_EQ_INT(sph_run_end(&r, "loop"), 0);
    capture_end();
    /* frames: at k t_end / 3 and t_end, each announced by sph_run_frame_due */
    CHECK_EQ_INT(announced, 4);
    CHECK(slurp(DIR "/loop/loop.pvd", buf, sizeof buf) > 0);
    {
        char *ts = strstr(buf, "timestep=\"");
        int j = 0;
        for (; ts; ts = strstr(ts + 10, "timestep=\""), j++)
            if (j > 3 || fabs(strtod(ts + 10, NULL) - 0.005 * j / 3) > 1e-12 * 0.005) {
                printf("run loop: frame %d at %.17g\n", j, strtod(ts + 10, NULL));
                CHECK(0);
            }
        CHECK_EQ_INT(j, 4);
    }
    /* the clock's CSV: k iv below t_end, then t_end (enumerated here) */
    CHECK(slurp(DIR "/loop/times.csv", buf, sizeof buf) > 0);
    {
        char *line = strchr(buf, '\n');
        int j = 0, want = 0;
        while (want * iv < 0.005 * (1 - 1e-12)) want++;
        for (; line && line[1]; line = strchr(line + 1, '\n'), j++) {
            double t = strtod(line + 1, NULL), w = j < want ? j * iv : 0.005;
            if (fabs(t - w) > 1e-12 * 0.005) {
                printf("run loop: times.csv row %d at %.17g, want %.17g\n", j, t, w);
                CHECK(0);
            }
        }
        CHECK_EQ_INT(j, want + 1);
    }
    /* the every-step CSV: a row at t = 0 and after every step; the loop body ran as often */
    CHECK(slurp(DIR "/loop/steps.csv", buf, sizeof buf) > 0);
    {
        int lines = 0;
        char *c;
        for (c = buf; *c; c++) lines += *c == '\n';
        CHECK_EQ_INT(lines - 1, nt + 1);
        CHECK_EQ_INT(rows, nt + 1);
    }
    CHECK(minstep > 0 && minstep < HUGE_VAL); /* steps were taken, none of zero length */
    CHECK(slurp(DIR "/loop/end.csv", buf, sizeof buf) > 0 && !strncmp(buf, "i,u\n0,", 6));
    CHECK(!exists(DIR "/loop/end.csv.tmp"));
    CHECK(exists(DIR "/loop/frame_0003.vtu") && !exists(DIR "/loop/frame_0004.vtu"));
}

/* The failure messages, an allocation failure, sph_case_auto. */
static void run_failures(void)
{
    sph_case cs;
    sph_run r = {0};
    double a = 0, b = 0;
    volatile size_t huge = (size_t)-1 / 4; /* times 16 bytes: more than any calloc gives */
    const char *msg;
    int i;
    char *argv[3] = {(char *)"f", (char *)"out=" DIR "/runfail", (char *)"b=3"};
    sph_case_param P[] = {
        SPH_CASE_REAL("a", &a, 0, 0, 10, SPH_CASE_AUTO | SPH_CASE_OPEN_LO, "a [-]"),
        SPH_CASE_REAL("b", &b, 0, 0, 10, SPH_CASE_AUTO | SPH_CASE_OPEN_LO, "b [-]"),
        SPH_RUN_T_END(&r.t_end, 1, 10), SPH_RUN_MIRRORS(&r.mirrors, 2),
    };
    CHECK_EQ_INT(sph_case_args(&cs, "runfail", 3, argv, P, 4), 0);
    sph_case_auto(&cs, "a", 7);
    sph_case_auto(&cs, "b", 7);
    CHECK(a == 7 && b == 3); /* 0 resolved, a given value kept */
    capture_begin();
    CHECK_EQ_INT(sph_run_start(&r, &cs, NULL), 0);
    capture_end();
#if !defined(__SANITIZE_ADDRESS__) /* AddressSanitizer stops at an overflowing calloc */
    capture_begin();
    CHECK(sph_run_alloc(&r, huge, 16) == NULL); /* calloc refuses: reported */
    msg = capture_end();
    CHECK_EQ_INT(cs.status, 1);
    CHECK(strstr(msg, "runfail: out of memory") != NULL);
    cs.status = 0;
    cs.reason[0] = 0;
#endif
    (void)huge;
    /* a full list of arrays: the one too many is freed and reported, the others freed at the end */
    capture_begin();
    for (i = 0; i < SPH_RUN_MAX_ARRAYS; i++) CHECK(sph_run_alloc(&r, 8, 8) != NULL);
    CHECK(sph_run_alloc(&r, 8, 8) == NULL);
    msg = capture_end();
    CHECK_EQ_INT(cs.status, 1);
    CHECK(strstr(msg, "SPH_RUN_MAX_ARRAYS") != NULL);
    cs.status = 0;
    cs.reason[0] = 0;
    capture_begin();
    CHECK_EQ_INT(sph_run_check(&r, SPH_ERR_CAPACITY, "mirrors full"), 1);
    msg = capture_end();
    CHECK(strstr(msg, "mirrors full") && strstr(msg, "raise mirrors="));
    r.mirrors = 0; /* a case without the row: no advice to raise it */
    capture_begin();
    CHECK_EQ_INT(sph_run_check(&r, SPH_ERR_CAPACITY, "mirrors full"), 1);
    msg = capture_end();
    CHECK(strstr(msg, "mirrors full") && !strstr(msg, "raise"));
    CHECK_EQ_INT(sph_run_check(&r, SPH_OK, "fine"), 0);
    { /* end to end: a pipe too coarse for mirrors=0.5 given (240 mirrors, room for 109) stops at its
       * first step; by default the wall-layer floor gives it room (below) */
        static char buf[1 << 14];
        int rc = system("OMP_NUM_THREADS=1 out/bin/poiseuille dim=3 ny=4 nx=6 t_end=1e-4 mirrors=0.5 out=" DIR
                        "/pf >" DIR "/pf.txt 2>" DIR "/pf.err");
        CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 1);
        slurp(DIR "/pf.err", buf, sizeof buf);
        CHECK(strstr(buf, "raise mirrors=") && strstr(buf, "last good frame kept"));
        slurp(DIR "/pf.txt", buf, sizeof buf);
        CHECK(strstr(buf, "0 steps, failed)") != NULL);
        rc = system("OMP_NUM_THREADS=1 out/bin/poiseuille dim=3 ny=4 nx=6 t_end=1e-4 out=" DIR "/pf >" DIR
                    "/pf.txt 2>" DIR "/pf.err");
        CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    }
    capture_begin();
    CHECK_EQ_INT(sph_run_end(&r, "no run"), 1);
    capture_end();
}

/* ---- restart ------------------------------------------------------------- */

/* 1 when the two files hold the same bytes (and both exist). */
static int same_file(const char *a, const char *b)
{
    static char x[1 << 20], y[1 << 20];
    long n = slurp(a, x, sizeof x), m = slurp(b, y, sizeof y);
    return n >= 0 && n == m && n < (long)sizeof x - 1 && memcmp(x, y, (size_t)n) == 0;
}

/* Runs "out/bin/<cmd> out=DIR/<dir>" with stdout, stderr into DIR/<dir>.out, .err; its exit status. */
static int run_in(const char *dir, const char *cmd)
{
    char line[1024];
    int rc;
    snprintf(line, sizeof line, "OMP_NUM_THREADS=1 out/bin/%s out=" DIR "/%s >" DIR "/%s.out 2>" DIR "/%s.err",
             cmd, dir, dir, dir);
    rc = system(line);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* Every file of folder a (names given) the same in folder b. */
static int same_files(const char *a, const char *b, const char *const *names, int n)
{
    char pa[256], pb[256];
    int k, ok = 1;
    for (k = 0; k < n; k++) {
        snprintf(pa, sizeof pa, DIR "/%s/%s", a, names[k]);
        snprintf(pb, sizeof pb, DIR "/%s/%s", b, names[k]);
        if (!same_file(pa, pb)) { printf("  differs: %s %s\n", pa, pb); ok = 0; }
    }
    return ok;
}

/* The summary line (stdout) up to "wall time" (the only figure that may differ). */
static int same_summary(const char *a, const char *b)
{
    static char x[4096], y[4096];
    char pa[256], pb[256], *w;
    snprintf(pa, sizeof pa, DIR "/%s.out", a);
    snprintf(pb, sizeof pb, DIR "/%s.out", b);
    if (slurp(pa, x, sizeof x) <= 0 || slurp(pb, y, sizeof y) <= 0) return 0;
    if ((w = strstr(x, "wall time"))) *w = 0;
    if ((w = strstr(y, "wall time"))) *w = 0;
    return x[0] && !strcmp(x, y);
}

static const char *const TG_FILES[] = {
    "checkpoint.bin", "error.csv", "taylor_green.pvd", "frame_0000.vtu", "frame_0003.vtu", "frame_0005.vtu",
    "frame_0006.vtu", "frame_0008.vtu", "frame_0010.vtu"};
static const char *const IP_FILES[] = {
    "checkpoint.bin", "history.csv", "slice_thrombus.csv", "injury_pipe.pvd", "frame_0000.vtu",
    "frame_0006.vtu", "frame_0007.vtu", "frame_0008.vtu", "walls.vtu"};

static void restart_runs(void)
{
    static char buf[1 << 16], pre[1 << 16];
    const char *tg = "taylor_green nx=16 t_end=0.02 checkpoint=0.005";
    char cmd[512];
    long n, len0;
    int k, rc;
    /* Taylor-Green: whole, and stopped at t_stop = 0.011 (not an output time) then continued */
    CHECK_EQ_INT(run_in("tgA", tg), 0);
    snprintf(cmd, sizeof cmd, "%s t_stop=0.011", tg);
    CHECK_EQ_INT(run_in("tgB", cmd), 0);
    slurp(DIR "/tgB.err", buf, sizeof buf);
    CHECK(strstr(buf, "stopped at t = 0.012 s (t_stop)") != NULL); /* the first step end past 0.011 */
    CHECK(!exists(DIR "/tgB/frame_0007.vtu"));
    snprintf(cmd, sizeof cmd, "%s restart=" DIR "/tgB/checkpoint.bin", tg);
    CHECK_EQ_INT(run_in("tgB", cmd), 0);
    slurp(DIR "/tgB.err", buf, sizeof buf);
    CHECK(strstr(buf, "continued from " DIR "/tgB/checkpoint.bin at step 6, t = 0.012 s") != NULL);
    CHECK(same_files("tgA", "tgB", TG_FILES, (int)(sizeof TG_FILES / sizeof TG_FILES[0])));
    CHECK(same_summary("tgA", "tgB")); /* the KE fit continued (sph_run_state) */
    /* A part of the run lost after its checkpoint: C = the state at 0.012 kept aside; the run goes on to
     * 0.016 (its rows and frames are then in the folder), is "lost", and continues from C again. */
    snprintf(cmd, sizeof cmd, "%s t_stop=0.011", tg);
    CHECK_EQ_INT(run_in("tgC", cmd), 0);
    CHECK_EQ_INT(system("cp " DIR "/tgC/checkpoint.bin " DIR "/tgC_at_0.012.bin"), 0);
    len0 = slurp(DIR "/tgC/error.csv", buf, sizeof buf);
    snprintf(cmd, sizeof cmd, "%s t_stop=0.016 restart=" DIR "/tgC_at_0.012.bin", tg);
    CHECK_EQ_INT(run_in("tgC", cmd), 0);
    n = slurp(DIR "/tgC/error.csv", pre, sizeof pre);
    CHECK(n > len0 && exists(DIR "/tgC/frame_0008.vtu")); /* rows and frames past the checkpoint */
    snprintf(cmd, sizeof cmd, "%s restart=" DIR "/tgC_at_0.012.bin", tg);
    CHECK_EQ_INT(run_in("tgC", cmd), 0);
    CHECK(same_files("tgA", "tgC", TG_FILES, (int)(sizeof TG_FILES / sizeof TG_FILES[0])));
    { /* the naive rule, appending the continued rows to the file as found, repeats 0.014 and 0.016 */
        long m = slurp(DIR "/tgC/error.csv", buf, sizeof buf), rows = 0, back = 0;
        double t, last = -1;
        char *c;
        CHECK(m > len0 && n + (m - len0) < (long)sizeof pre);
        memcpy(pre + n, buf + len0, (size_t)(m - len0));
        pre[n + m - len0] = 0;
        for (c = strchr(pre, '\n'); c && c[1]; c = strchr(c + 1, '\n')) {
            t = strtod(c + 1, NULL);
            back += t <= last;
            last = t;
            rows++;
        }
        CHECK(rows > 10 && back >= 1); /* the naive file goes back in time; the cut one (above) is tgA's */
    }
    /* injury_pipe: the thrombus model's state too (bonds and anchors exist at 0.008 s) */
    CHECK_EQ_INT(run_in("ipA", "injury_pipe dx=5e-3 t_end=0.01 checkpoint=0.002"), 0);
    CHECK_EQ_INT(run_in("ipB", "injury_pipe dx=5e-3 t_end=0.01 checkpoint=0.002 t_stop=0.008"), 0);
    slurp(DIR "/ipB.out", buf, sizeof buf);
    CHECK(strstr(buf, " 0 bonds") == NULL && strstr(buf, " 0 anchors") == NULL);
    CHECK_EQ_INT(run_in("ipB", "injury_pipe dx=5e-3 t_end=0.01 checkpoint=0.002 restart=" DIR
                        "/ipB/checkpoint.bin"), 0);
    CHECK(same_files("ipA", "ipB", IP_FILES, (int)(sizeof IP_FILES / sizeof IP_FILES[0])));
    CHECK(same_summary("ipA", "ipB"));
    /* t_end raised at a restart (the 2D step: every clock's interval is its own, none t_end / k): the run to
     * 0.004 s continued to 0.006 s is the run to 0.006 s in one go, state and probes bit for bit; history.csv
     * keeps the row the old t_end wrote (its window mean then starts there); injury_pipe with frames raised
     * as t_end (the same frame interval) is refused at the load: its history clock is t_end / 100 */
    {
        static const char *const f[] = {"frame_0003.vtu", "probes.csv", "bfs.pvd"};
        const char *a = "bfs dim=2 dx=5e-4 probe_dt=0.002 frame_dt=0.002 checkpoint=0.002";
        char *row;
        snprintf(cmd, sizeof cmd, "%s t_end=0.006", a);
        CHECK_EQ_INT(run_in("bxA", cmd), 0);
        snprintf(cmd, sizeof cmd, "%s t_end=0.004", a);
        CHECK_EQ_INT(run_in("bxB", cmd), 0);
        snprintf(cmd, sizeof cmd, "%s t_end=0.006 restart=" DIR "/bxB/checkpoint.bin", a);
        CHECK_EQ_INT(run_in("bxB", cmd), 0);
        slurp(DIR "/bxB.err", buf, sizeof buf);
        CHECK(strstr(buf, "t = 0.004 s (t_end raised)") != NULL);
        CHECK(same_files("bxA", "bxB", f, 3));
        slurp(DIR "/bxA/history.csv", pre, sizeof pre);
        n = slurp(DIR "/bxB/history.csv", buf, sizeof buf);
        row = strstr(buf, "\n0.004,");
        CHECK(row != NULL && strstr(pre, "\n0.004,") == NULL); /* the old t_end's row, only in the raised run */
        CHECK(row && !strncmp(pre, buf, (size_t)(row - buf))); /* the rows before it the same */
        CHECK_EQ_INT(run_in("ixA", "injury_pipe dx=5e-3 t_end=0.004 checkpoint=0.002"), 0);
        rc = run_in("ixA", "injury_pipe dx=5e-3 t_end=0.006 frames=12 restart=" DIR "/ixA/checkpoint.bin");
        slurp(DIR "/ixA.err", buf, sizeof buf);
        CHECK(rc != 0 && strstr(buf, "interval follows t_end") != NULL);
        if (rc == 0 || !strstr(buf, "interval follows t_end")) printf("  injury_pipe raised t_end: %s", buf);
    }
    /* deposition against shear on the path mean (tau_dep, t_dep): a run in two parts, split at a history row
     * after t_clot, is the one-go run (the mean is in the checkpoint; restarted from scratch, the split run's
     * clot differed: 5 anchors and 38 bonds at 0.1 s against 6 and 36) */
    {
        static const char *const f[] = {"frame_0002.vtu", "probes.csv", "history.csv"};
        const char *a = "bfs dim=2 dx=5e-4 t_end=0.1 t_species=0.02 t_clot=0.03 frame_dt=0.05 probe_dt=0.005 "
                        "tau_dep=0.2 t_dep=0.05 checkpoint=0.05";
        CHECK_EQ_INT(run_in("bdA", a), 0);
        snprintf(cmd, sizeof cmd, "%s t_stop=0.05", a);
        CHECK_EQ_INT(run_in("bdB", cmd), 0);
        snprintf(cmd, sizeof cmd, "%s restart=" DIR "/bdB/checkpoint.bin", a);
        CHECK_EQ_INT(run_in("bdB", cmd), 0);
        CHECK(same_files("bdA", "bdB", f, 3));
        slurp(DIR "/bdA.out", buf, sizeof buf);
        CHECK(strstr(buf, ", 10 solid,") != NULL); /* a clot formed under the rule: the check compares one */
    }
    /* refused with the reason (exit status 2), before anything is written */
    {
        static const struct { const char *cmd, *why; } R[] = {
            {"taylor_green nx=16 t_end=0.02 restart=" DIR "/tgA/error.csv", "not a sphclot checkpoint"},
            {"taylor_green nx=16 t_end=0.02 restart=" DIR "/trunc.bin", "truncated"},
            {"taylor_green nx=16 t_end=0.02 restart=" DIR "/flip.bin", "checksum mismatch"},
            {"taylor_green nx=16 t_end=0.02 restart=" DIR "/none.bin", "cannot open"},
            {"injury_pipe dx=5e-3 t_end=0.01 restart=" DIR "/tgA/checkpoint.bin",
             "a checkpoint of the case taylor_green, not of injury_pipe"},
            {"taylor_green nx=16 t_end=0.02 re=50 restart=" DIR "/tgA/checkpoint.bin",
             "written by a run with re=100, this one has re=50"},
            {"taylor_green nx=16 t_end=0.03 restart=" DIR "/tgA/checkpoint.bin", "t_end=0.02"},
            {"taylor_green nx=16 t_end=0.03 restart=" DIR "/tgA/checkpoint.bin", "frame interval"},
            {"taylor_green nx=16 t_end=0.01 frames=5 restart=" DIR "/tgA/checkpoint.bin", "not past the checkpoint"},
        };
        FILE *f;
        n = slurp(DIR "/tgA/checkpoint.bin", buf, sizeof buf);
        CHECK(n > 1000 && n < (long)sizeof buf - 1);
        if ((f = fopen(DIR "/trunc.bin", "wb"))) { fwrite(buf, 1, (size_t)n / 2, f); fclose(f); }
        buf[n / 3] ^= 1;
        if ((f = fopen(DIR "/flip.bin", "wb"))) { fwrite(buf, 1, (size_t)n, f); fclose(f); }
        for (k = 0; k < (int)(sizeof R / sizeof R[0]); k++) {
            rc = run_in("refused", R[k].cmd);
            slurp(DIR "/refused.err", buf, sizeof buf);
            CHECK_EQ_INT(rc, 2);
            CHECK(strstr(buf, "restart: ") && strstr(buf, R[k].why));
            if (!strstr(buf, R[k].why)) printf("  %s: %s", R[k].cmd, buf);
            CHECK(!exists(DIR "/refused"));
        }
    }
    /* a failed step: the state before it and its frame; continued with the capacity it asked for, the run
     * ends as a fresh run with that capacity does */
    rc = run_in("pf", "poiseuille dim=3 ny=4 nx=6 t_end=1e-4 mirrors=0.5");
    slurp(DIR "/pf.err", buf, sizeof buf);
    CHECK_EQ_INT(rc, 1);
    CHECK(strstr(buf, "step 0 (from t = 0 s) failed; the state before it: " DIR "/pf/checkpoint_failed.bin") &&
          strstr(buf, "its frame " DIR "/pf/last_good.vtu"));
    CHECK(exists(DIR "/pf/last_good.vtu"));
    CHECK_EQ_INT(run_in("pf", "poiseuille dim=3 ny=4 nx=6 t_end=1e-4 restart=" DIR "/pf/checkpoint_failed.bin"), 0);
    slurp(DIR "/pf.err", buf, sizeof buf);
    CHECK(strstr(buf, "the checkpoint's run had mirrors=0.5") != NULL); /* a change a restart may make */
    CHECK_EQ_INT(run_in("pf2", "poiseuille dim=3 ny=4 nx=6 t_end=1e-4"), 0);
    {
        static const char *const f[] = {"error.csv", "profile.csv", "poiseuille.pvd", "frame_0010.vtu"};
        CHECK(same_files("pf", "pf2", f, 4));
        CHECK(!exists(DIR "/pf2/checkpoint.bin")); /* checkpoint=0: none */
    }
}

int main(void)
{
    system("rm -rf " DIR);
    sph__case_mkdirs(DIR);
    times();
    folder();
    write_failures();
    csv_kill();
    examples_args();
    poiseuille_run();
    bfs_run();
    aneurysm_run();
    run_loop();
    run_failures();
    restart_runs();
    return CHECK_DONE();
}
