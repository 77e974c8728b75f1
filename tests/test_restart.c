/* test_restart.c - checkpoints (sph_restart.h).
 *   - the container: a small file reads back record by record; every
 *     truncation of it (each length from 0 to one byte short) and every
 *     single-byte change (each position, a random non-zero XOR), and
 *     random multi-byte changes, are refused with a reason and without a
 *     leak (make check: ASan / UBSan); a foreign file, a newer and an
 *     older version and the other byte order are named as such; a writer
 *     killed mid-write (its .tmp closed, never renamed) leaves the
 *     previous checkpoint whole, and the next save replaces the stale
 *     .tmp; a save into a missing folder, or onto a full disk (Linux: the
 *     .tmp a link to /dev/full), reports SPH_ERR_IO and leaves the
 *     previous checkpoint whole;
 *   - the solver: a 2D channel with a parabolic velocity inlet and a
 *     zero-pressure outlet (particles inserted and removed), an attached
 *     2-species array updated between begin and finish and a per-particle
 *     viscosity that follows it; N steps uninterrupted against k steps,
 *     save, free everything, init afresh, load (saved again: the same
 *     bytes), N - k steps: every array,
 *     t, dt, dt_reason, step, the seeds and the counts bit for bit
 *     (memcmp); a restart that drops the PPE's warm start psi or the AB2
 *     history lap_old is not bit-identical (so the comparison can fail);
 *     a snapshot in memory before every step holds the last good state
 *     when a step fails (Umax past u_blowup), and a run from it is the
 *     uninterrupted one;
 *     a checkpoint with a record missing, one of the wrong size, or of a
 *     case with other attached arrays is refused and leaves the solver
 *     untouched;
 *     the same channel with backflow at its outlet (its seeds on the
 *     pressure port, sph_open.h): restarted bit for bit;
 *   - the thrombus model: a periodic 2D channel with an injured wall,
 *     species on, a block of particles marked solid at the start (bonds
 *     and wall anchors form); the same N / k comparison of the solver, the
 *     species, the solid flags, the bonds and anchors; a restart that
 *     drops the network is not bit-identical.
 */
#if defined(__linux__) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* symlink(), for the full-disk case */
#endif
#include "sph/sph_restart.h"
#include "tests/check.h"
#if defined(__linux__)
#include <unistd.h>
#endif

/* out: a path of the temporary folder (TMPDIR, or /tmp), the process id
 * in it where there is one (runs of other builds or checkouts at once) */
static char *dir_file(char *out, size_t size, const char *name)
{
    const char *d = getenv("TMPDIR");
#if defined(__linux__)
    long id = (long)getpid();
#else
    long id = 0;
#endif
    snprintf(out, size, "%s/sph_restart_test_%ld_%s", d && d[0] ? d : "/tmp", id, name);
    return out;
}

static long file_read(const char *p, unsigned char **b)
{
    FILE *f = fopen(p, "rb");
    long n;
    if (!f) return -1;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    *b = (unsigned char *)malloc((size_t)n + 1);
    if (fread(*b, 1, (size_t)n, f) != (size_t)n) n = -1;
    fclose(f);
    return n;
}

static void file_write(const char *p, const unsigned char *b, long n)
{
    FILE *f = fopen(p, "wb");
    if (!f) return;
    if (n > 0) fwrite(b, 1, (size_t)n, f);
    fclose(f);
}

/* ------------------------------------------------------------------ */
/* The container                                                        */

static int write_small(const char *p)
{
    sph_ckpt_writer w;
    double a[5] = {1.5, -2.25, 1e300, 0.0, 3.0};
    int32_t b[3] = {7, -8, 9};
    unsigned char rows[2][6] = {{1, 2, 3, 4, 5, 6}, {9, 8, 7, 6, 5, 4}};
    int st = sph_ckpt_open_write(&w, p);
    if (st != SPH_OK) return st;
    sph_ckpt_put(&w, "a", SPH_CKPT_F64, 8, 5, a);
    sph_ckpt_put(&w, "b.ints", SPH_CKPT_I32, 4, 3, b);
    sph_ckpt_put_str(&w, "text", "CFL");
    sph_ckpt_put(&w, "rows", SPH_CKPT_BYTES, 6, 2, rows);
    sph_ckpt_put(&w, "empty", SPH_CKPT_F64, 8, 0, NULL);
    sph_ckpt_put_i64(&w, "n", -42);
    return sph_ckpt_close_write(&w, 1);
}

static void container(void)
{
    char p[512], cut[600], other[600];
    unsigned char *good = NULL, *bad;
    long size, k, ntrunc = 0, nflip = 0, named = 0;
    sph_ckpt_reader r;
    sph_ckpt_writer w;
    const sph_ckpt_rec *rc;
    double a[5];
    int64_t n = 0;
    int st, i;
    dir_file(p, sizeof p, "small.ckpt");
    snprintf(cut, sizeof cut, "%s.cut", p);
    CHECK_EQ_INT(write_small(p), SPH_OK);
    size = file_read(p, &good);
    CHECK(size > 100);
    /* reads back */
    CHECK_EQ_INT(sph_ckpt_open_read(&r, p), SPH_OK);
    CHECK_EQ_INT(r.nrec, 6);
    rc = sph_ckpt_expect(&r, "a", SPH_CKPT_F64, 8, 5);
    CHECK(rc && sph_ckpt_read(&r, rc, a) == SPH_OK && a[1] == -2.25 && a[2] == 1e300);
    CHECK(sph_ckpt_get_i64(&r, "n", &n) == SPH_OK && n == -42);
    CHECK(sph_ckpt_expect(&r, "a", SPH_CKPT_F64, 8, 4) == NULL);      /* mis-sized */
    printf("  (expected) %s\n", r.err.msg);
    CHECK(sph_ckpt_expect(&r, "nothing", SPH_CKPT_F64, 8, 1) == NULL); /* missing */
    printf("  (expected) %s\n", r.err.msg);
    CHECK(strstr(r.err.msg, "no record 'nothing'") != NULL);
    sph_ckpt_close_read(&r);
    /* every truncation */
    bad = (unsigned char *)malloc((size_t)size);
    for (k = 0; k < size; k++) {
        file_write(cut, good, k);
        st = sph_ckpt_open_read(&r, cut);
        ntrunc += st == SPH_ERR_PARSE && r.err.msg[0] && r.nrec == 0 && !r.rec && !r.f;
        named += k >= 24 && strstr(r.err.msg, "truncated") != NULL;
        if (k == 60 || k == size - 3) printf("  (expected, %ld of %ld bytes) %s\n", k, size, r.err.msg);
    }
    printf("  truncations refused: %ld of %ld (%ld of the %ld past the header say 'truncated')\n",
           ntrunc, size, named, size - 24);
    CHECK_EQ_INT(ntrunc, size);
    CHECK_EQ_INT(named, size - 24);
    /* every single-byte change, then random multi-byte ones */
    check_rnd_seed(12345);
    for (k = 0; k < size; k++) {
        memcpy(bad, good, (size_t)size);
        bad[k] ^= (unsigned char)(1 + (int)(255 * check_rnd()));
        file_write(cut, bad, size);
        st = sph_ckpt_open_read(&r, cut);
        nflip += st != SPH_OK && r.err.msg[0] && !r.rec && !r.f;
        if (st == SPH_OK) sph_ckpt_close_read(&r);
    }
    for (i = 0; i < 300; i++) {
        int m = 2 + (int)(6 * check_rnd()), j;
        memcpy(bad, good, (size_t)size);
        for (j = 0; j < m; j++)
            bad[(long)(size * check_rnd())] ^= (unsigned char)(1 + (int)(255 * check_rnd()));
        file_write(cut, bad, size);
        st = sph_ckpt_open_read(&r, cut);
        nflip += st != SPH_OK && r.err.msg[0];
        if (st == SPH_OK) sph_ckpt_close_read(&r);
    }
    printf("  byte changes refused: %ld of %ld\n", nflip, size + 300);
    CHECK_EQ_INT(nflip, size + 300);
    /* named reasons: foreign, versions, byte order, checksum */
    file_write(cut, (const unsigned char *)"x,y\n1,2\n", 8);
    CHECK_EQ_INT(sph_ckpt_open_read(&r, cut), SPH_ERR_PARSE);
    printf("  (expected) %s\n", r.err.msg);
    CHECK(strstr(r.err.msg, "not a sphclot checkpoint") != NULL);
    memcpy(bad, good, (size_t)size); bad[8] = 2;
    file_write(cut, bad, size);
    CHECK_EQ_INT(sph_ckpt_open_read(&r, cut), SPH_ERR_PARSE);
    printf("  (expected) %s\n", r.err.msg);
    CHECK(strstr(r.err.msg, "newer") != NULL);
    memcpy(bad, good, (size_t)size); bad[8] = 0;
    file_write(cut, bad, size);
    CHECK_EQ_INT(sph_ckpt_open_read(&r, cut), SPH_ERR_PARSE);
    CHECK(strstr(r.err.msg, "older") != NULL);
    memcpy(bad, good, (size_t)size);
    for (k = 0; k < 4; k++) bad[12 + k] = good[15 - k];
    file_write(cut, bad, size);
    CHECK_EQ_INT(sph_ckpt_open_read(&r, cut), SPH_ERR_PARSE);
    printf("  (expected) %s\n", r.err.msg);
    CHECK(strstr(r.err.msg, "byte order") != NULL);
    memcpy(bad, good, (size_t)size); bad[50] ^= 1; /* in record 'a''s data (from byte 49) */
    file_write(cut, bad, size);
    CHECK_EQ_INT(sph_ckpt_open_read(&r, cut), SPH_ERR_PARSE);
    printf("  (expected) %s\n", r.err.msg);
    CHECK(strstr(r.err.msg, "checksum") != NULL);
    CHECK_EQ_INT(sph_ckpt_open_read(&r, dir_file(other, sizeof other, "no_such_file")), SPH_ERR_IO);
    /* killed mid-write: the .tmp is closed and never renamed */
    CHECK_EQ_INT(sph_ckpt_open_write(&w, p), SPH_OK);
    sph_ckpt_put(&w, "a", SPH_CKPT_F64, 8, 2, a);
    fclose(w.f);
    free(w.path); free(w.tmp);
    free(bad);
    size = file_read(p, &bad);
    CHECK(size > 0 && sph_ckpt_open_read(&r, p) == SPH_OK && r.nrec == 6);
    sph_ckpt_close_read(&r);
    free(bad);
    CHECK_EQ_INT(write_small(p), SPH_OK); /* over the stale .tmp */
    CHECK(sph_ckpt_open_read(&r, p) == SPH_OK);
    sph_ckpt_close_read(&r);
    snprintf(cut, sizeof cut, "%s.tmp", p);
    CHECK(fopen(cut, "rb") == NULL); /* renamed away */
#if defined(__linux__)
    /* a full disk: PATH.tmp a link to /dev/full (every write fails with
     * ENOSPC); the error is reported and PATH stays the previous file */
    snprintf(cut, sizeof cut, "%s.tmp", p);
    remove(cut);
    if (symlink("/dev/full", cut) == 0) {
        st = write_small(p);
        printf("  (expected) full disk: status %d\n", st);
        CHECK_EQ_INT(st, SPH_ERR_IO);
        CHECK(sph_ckpt_open_read(&r, p) == SPH_OK && r.nrec == 6);
        sph_ckpt_close_read(&r);
        CHECK(fopen(cut, "rb") == NULL); /* the .tmp (here the link) removed */
        if (symlink("/dev/full", cut) == 0) {
            CHECK_EQ_INT(sph_ckpt_open_write(&w, p), SPH_OK);
            sph_ckpt_put(&w, "a", SPH_CKPT_F64, 8, 5, a);
            st = sph_ckpt_close_write(&w, 1);
            printf("  (expected) %s\n", w.err.msg);
            CHECK(st == SPH_ERR_IO && strstr(w.err.msg, "No space") != NULL);
        }
        remove(cut);
    }
#endif
    dir_file(other, sizeof other, "no_such_dir/x.ckpt");
    CHECK_EQ_INT(write_small(other), SPH_ERR_IO);
    CHECK_EQ_INT(sph_ckpt_open_write(&w, other), SPH_ERR_IO);
    printf("  (expected) %s\n", w.err.msg);
    remove(p);
    snprintf(cut, sizeof cut, "%s.cut", p);
    remove(cut);
    free(good);
}

/* ------------------------------------------------------------------ */
/* The solver                                                           */

enum { NX = 18, NY = 6 };
static const double H = 1e-3, NU = 1e-6, U = 0.01;

typedef struct run {
    sph_mesh2d w;
    sph_isph s;
    double (*c)[2]; /* attached: two species */
} run;

static int backflow_on; /* run_init: the outlet takes inflow too (sph_open.h backflow) */

static int run_init(run *R)
{
    sph_isph_desc d;
    double dx = H / NY, cin[2] = {1.0, 0.0};
    int i, st;
    memset(R, 0, sizeof *R);
    if (sph_mesh2d_build_rect(0, 0, NX * dx, H, dx, &R->w) != SPH_OK) return -1;
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = dx; d.nu = NU; d.mesh2d = &R->w;
    d.open.u_mean = U; d.open.profile = SPH_OPEN_PARABOLIC; d.open.ramp = 0.02;
    d.open.backflow = backflow_on;
    st = sph_isph_init(&R->s, &d, NX * NY);
    if (st != SPH_OK) return st;
    R->c = (double (*)[2])calloc((size_t)R->s.n_max, sizeof *R->c);
    if (!R->c) return SPH_ERR_NOMEM;
    st = sph_isph_attach(&R->s, R->c, sizeof *R->c, cin);
    for (i = 0; i < NX * NY; i++) { /* the fill a fresh run makes */
        R->s.x[i][0] = (i % NX + 0.5) * dx;
        R->s.x[i][1] = (i / NX + 0.5) * dx;
        R->c[i][0] = 0.5;
    }
    return st;
}

static void run_free(run *R)
{
    sph_isph_free(&R->s);
    free(R->c);
    sph_mesh2d_free(&R->w);
}

/* One step with the caller's work between begin and finish: the species
 * decay and pick up the flow's history, the viscosity follows them. */
static int run_step(run *R)
{
    sph_isph *s = &R->s;
    int i, st = sph_isph_begin(s);
    if (st != SPH_OK) return st;
    for (i = 0; i < s->n; i++) {
        R->c[i][0] *= exp(-5.0 * s->dt);
        R->c[i][1] += s->dt * s->u[i][0] / U;
        s->nuv[i] = NU * (1.0 + 0.5 * R->c[i][0]);
    }
    return sph_isph_finish(s);
}

static int run_steps(run *R, int k)
{
    int st = SPH_OK;
    while (st == SPH_OK && k-- > 0) st = run_step(R);
    if (st != SPH_OK) printf("  %s\n", R->s.err.msg);
    return st;
}

/* 1 when the two runs hold the same state bit for bit. */
static int same_isph(const sph_isph *a, const sph_isph *b)
{
    size_t n = (size_t)a->n, m = n + (size_t)a->nm;
    int p, ok = a->n == b->n && a->nm == b->nm && a->step == b->step && a->next_id == b->next_id &&
                !memcmp(&a->t, &b->t, sizeof a->t) && !memcmp(&a->dt, &b->dt, sizeof a->dt) &&
                !strcmp(a->dt_reason, b->dt_reason) && !memcmp(&a->umax, &b->umax, sizeof a->umax) &&
                a->ppe_iter == b->ppe_iter && a->op.inserted == b->op.inserted &&
                a->op.removed_out == b->op.removed_out && a->op.removed_in == b->op.removed_in &&
                a->op.nseed == b->op.nseed && a->natt == b->natt;
    if (!ok) return 0;
    ok &= !memcmp(a->x, b->x, m * sizeof *a->x) && !memcmp(a->u, b->u, m * sizeof *a->u);
    ok &= !memcmp(a->psi, b->psi, m * sizeof *a->psi) && !memcmp(a->V, b->V, m * sizeof *a->V);
    ok &= !memcmp(a->lap_old, b->lap_old, n * sizeof *a->lap_old);
    ok &= !memcmp(a->id, b->id, n * sizeof *a->id) && !memcmp(a->fresh, b->fresh, n);
    ok &= !memcmp(a->nuv, b->nuv, (size_t)a->cap * sizeof *a->nuv);
    if (a->op.nseed > 0)
        ok &= !memcmp(a->op.phase, b->op.phase, (size_t)a->op.nseed * sizeof *a->op.phase) &&
              !memcmp(a->op.seed, b->op.seed, (size_t)a->op.nseed * sizeof *a->op.seed);
    for (p = 0; p < a->op.nport; p++) ok &= !memcmp(&a->op.port[p], &b->op.port[p], sizeof a->op.port[p]);
    for (p = 6; p < a->op.natt; p++)
        ok &= a->op.att_elem[p] == b->op.att_elem[p] &&
              !memcmp(a->op.att[p], b->op.att[p], n * a->op.att_elem[p]);
    return ok;
}

/* Copies a checkpoint with one record changed (a valid file, its checksum
 * recomputed): MUT_HUGE sets every element to 10^6 (i32, i64) or appends
 * one (f64), MUT_THREE sets them to 3, MUT_TEXT writes "foo", MUT_DROP
 * leaves the record out, MUT_SHORT drops its last element. */
enum { MUT_HUGE, MUT_THREE, MUT_TEXT, MUT_DROP, MUT_SHORT };
static int copy_mut(const char *from, const char *to, const char *name, int how)
{
    sph_ckpt_reader r;
    sph_ckpt_writer w;
    int k, st = sph_ckpt_open_read(&r, from);
    if (st != SPH_OK) return st;
    st = sph_ckpt_open_write(&w, to);
    for (k = 0; st == SPH_OK && k < r.nrec; k++) {
        const sph_ckpt_rec *rc = &r.rec[k];
        unsigned char *buf = (unsigned char *)malloc((size_t)((rc->count + 4) * rc->elem));
        size_t cnt = (size_t)rc->count, i;
        int hit = !strcmp(rc->name, name);
        if (hit && how == MUT_DROP) { free(buf); continue; }
        st = sph_ckpt_read(&r, rc, buf);
        if (hit && how == MUT_SHORT) { if (cnt) cnt--; }
        else if (hit) {
            if (how == MUT_TEXT) { memcpy(buf, "foo", 4); cnt = 4; }
            else if (rc->type == SPH_CKPT_F64) { memcpy(buf + cnt * 8, buf, 8); cnt++; }
            for (i = 0; how != MUT_TEXT && i < cnt; i++) {
                int64_t v = how == MUT_HUGE ? 1000000 : 3;
                int32_t v32 = (int32_t)v;
                if (rc->type == SPH_CKPT_I64) memcpy(buf + 8 * i, &v, 8);
                if (rc->type == SPH_CKPT_I32) memcpy(buf + 4 * i, &v32, 4);
            }
        }
        if (st == SPH_OK) st = sph_ckpt_put(&w, rc->name, rc->type, rc->elem, cnt, buf);
        free(buf);
    }
    if (w.f) st = sph_ckpt_close_write(&w, st == SPH_OK);
    sph_ckpt_close_read(&r);
    return st;
}

static void solver(void)
{
    enum { N = 60, K = 25, J = 40 };
    char p[512], q[600];
    sph_ckpt_writer mem = {0};
    run A, B, C;
    sph_error err;
    double (*x0)[3];
    int st, v, same_psi, same_lap;
    dir_file(p, sizeof p, "isph.ckpt");
    CHECK_EQ_INT(run_init(&A), SPH_OK);
    CHECK_EQ_INT(run_steps(&A, N), SPH_OK);
    CHECK(A.s.op.inserted > 0 && A.s.op.removed_out > 0);
    printf("  channel %d x %d: %ld steps to t = %.4g s, n %d, %ld inserted, %ld removed; dt %s\n",
           NX, NY, A.s.step, A.s.t, A.s.n, A.s.op.inserted, A.s.op.removed_out, A.s.dt_reason);
    /* k steps, save, everything freed */
    CHECK_EQ_INT(run_init(&B), SPH_OK);
    CHECK_EQ_INT(run_steps(&B, K), SPH_OK);
    B.s.op.inserted_back = 123; /* a counter only (no backflow here): must come back */
    st = sph_restart_save_isph(p, &B.s, &err);
    if (st != SPH_OK) printf("  %s\n", err.msg);
    CHECK_EQ_INT(st, SPH_OK);
    CHECK(B.s.op.inserted > 0); /* the checkpoint holds insertions */
    run_free(&B);
    /* the restart: a fresh init, load, N - k steps */
    CHECK_EQ_INT(run_init(&B), SPH_OK);
    st = sph_restart_load_isph(p, &B.s, &err);
    if (st != SPH_OK) printf("  %s\n", err.msg);
    CHECK_EQ_INT(st, SPH_OK);
    CHECK_EQ_INT(B.s.step, K);
    CHECK(B.s.op.inserted_back == 123);
    { /* saved again as loaded: the same bytes */
        unsigned char *b1 = NULL, *b2 = NULL;
        long n1, n2;
        snprintf(q, sizeof q, "%s.again", p);
        CHECK_EQ_INT(sph_restart_save_isph(q, &B.s, &err), SPH_OK);
        n1 = file_read(p, &b1);
        n2 = file_read(q, &b2);
        CHECK(n1 > 0 && n1 == n2 && !memcmp(b1, b2, (size_t)n1));
        free(b1); free(b2);
        remove(q);
    }
    CHECK_EQ_INT(run_steps(&B, N - K), SPH_OK);
    v = same_isph(&A.s, &B.s);
    CHECK(v);
    /* without the warm start, without the AB2 history */
    CHECK_EQ_INT(run_init(&C), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_isph(p, &C.s, &err), SPH_OK);
    memset(C.s.psi, 0, (size_t)C.s.n * sizeof *C.s.psi);
    CHECK_EQ_INT(run_steps(&C, N - K), SPH_OK);
    same_psi = same_isph(&A.s, &C.s);
    run_free(&C);
    CHECK_EQ_INT(run_init(&C), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_isph(p, &C.s, &err), SPH_OK);
    C.s.have_lap_old = 0;
    CHECK_EQ_INT(run_steps(&C, N - K), SPH_OK);
    same_lap = same_isph(&A.s, &C.s);
    run_free(&C);
    printf("  restart at step %d of %d bit-identical: %s; without psi's warm start: %s; without "
           "lap_old: %s\n", K, N, v ? "yes" : "NO", same_psi ? "yes" : "no", same_lap ? "yes" : "no");
    CHECK(!same_psi && !same_lap);
    {   /* backflow at the outlet: its seeds (on the pressure port) are saved and taken back */
        run D, E;
        int nin = 0, k;
        backflow_on = 1;
        CHECK(run_init(&D) == SPH_OK && run_steps(&D, N) == SPH_OK);
        CHECK_EQ_INT(run_init(&E), SPH_OK);
        CHECK_EQ_INT(run_steps(&E, K), SPH_OK);
        for (k = 0; k < E.s.op.nseed; k++) nin += E.s.op.port[E.s.op.seed_port[k]].cond == SPH_MESH_INLET;
        CHECK(E.s.op.nseed > nin); /* seeds on the outlet too */
        CHECK_EQ_INT(sph_restart_save_isph(p, &E.s, &err), SPH_OK);
        run_free(&E);
        CHECK_EQ_INT(run_init(&E), SPH_OK);
        st = sph_restart_load_isph(p, &E.s, &err);
        if (st != SPH_OK) printf("  %s\n", err.msg);
        CHECK_EQ_INT(st, SPH_OK);
        CHECK_EQ_INT(run_steps(&E, N - K), SPH_OK);
        v = same_isph(&D.s, &E.s);
        CHECK(v);
        printf("  backflow: %d seeds (%d on the outlet), %ld back in; restart bit-identical: %s\n",
               E.s.op.nseed, E.s.op.nseed - nin, E.s.op.inserted_back, v ? "yes" : "NO");
        run_free(&D), run_free(&E);
        backflow_on = 0;
    }
    /* the last good state: a snapshot in memory before every step; step
     * J + 1 blows up (u_blowup set below Umax), the snapshot of step J is
     * written, and a run from it is the uninterrupted one */
    CHECK_EQ_INT(run_init(&C), SPH_OK);
    for (st = SPH_OK, v = 1; st == SPH_OK;) {
        v &= sph_restart_snapshot_isph(&mem, &C.s) == SPH_OK;
        if (C.s.step == J) C.s.d.u_blowup = 0.5 * C.s.umax;
        st = run_step(&C);
    }
    printf("  (expected) %s\n", C.s.err.msg);
    CHECK(v);
    CHECK_EQ_INT(st, SPH_ERR_UNSTABLE);
    CHECK_EQ_INT(C.s.step, J + 1); /* (the failed step counted itself) */
    snprintf(q, sizeof q, "%s.last", p);
    st = sph_ckpt_save_mem(&mem, q, &err);
    if (st != SPH_OK) printf("  %s\n", err.msg);
    CHECK_EQ_INT(st, SPH_OK);
    printf("  last good state: %lu bytes in memory, step %ld\n", (unsigned long)mem.mem_len, (long)J);
    sph_ckpt_free_mem(&mem);
    run_free(&C);
    CHECK_EQ_INT(run_init(&C), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_isph(q, &C.s, &err), SPH_OK);
    CHECK_EQ_INT(C.s.step, J);
    CHECK_EQ_INT(run_steps(&C, N - J), SPH_OK);
    CHECK(same_isph(&A.s, &C.s));
    run_free(&C);
    remove(q);
    CHECK_EQ_INT(sph_ckpt_save_mem(&mem, q, &err), SPH_ERR_ARG); /* none taken */
    /* refused checkpoints leave the solver as it was */
    CHECK_EQ_INT(run_init(&C), SPH_OK);
    x0 = (double (*)[3])malloc((size_t)C.s.n * sizeof *x0);
    memcpy(x0, C.s.x, (size_t)C.s.n * sizeof *x0);
    snprintf(q, sizeof q, "%s.bad", p);
    CHECK_EQ_INT(copy_mut(p, q, "isph.psi", MUT_DROP), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_isph(q, &C.s, &err), SPH_ERR_PARSE);
    printf("  (expected) %s\n", err.msg);
    CHECK(strstr(err.msg, "isph.psi") != NULL);
    CHECK_EQ_INT(copy_mut(p, q, "isph.lap_old", MUT_SHORT), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_isph(q, &C.s, &err), SPH_ERR_PARSE);
    printf("  (expected) %s\n", err.msg);
    CHECK_EQ_INT(copy_mut(p, q, "open.phase", MUT_SHORT), SPH_OK);
    CHECK(sph_restart_load_isph(q, &C.s, &err) != SPH_OK);
    printf("  (expected) %s\n", err.msg);
    CHECK(C.s.step == 0 && C.s.t == 0 && !memcmp(x0, C.s.x, (size_t)C.s.n * sizeof *x0));
    {
        static const struct { const char *name; int how; const char *says; } bad[] = {
            {"isph.n", MUT_HUGE, "n_max"}, {"isph.dim", MUT_THREE, "dim 3"},
            {"isph.natt", MUT_THREE, "arrays attached"}, {"isph.n_old", MUT_HUGE, "n_old"},
            {"isph.new_of_old", MUT_HUGE, "new_of_old"}, {"open.seed_port", MUT_HUGE, "inlet"},
            {"isph.nuv", MUT_HUGE, "viscosity rows"}, {"kind", MUT_TEXT, "'foo'"},
            {"open.port_geometry", MUT_HUGE, "open.port_geometry"}};
        int b, refused = 0;
        for (b = 0; b < (int)(sizeof bad / sizeof bad[0]); b++) {
            CHECK_EQ_INT(copy_mut(p, q, bad[b].name, bad[b].how), SPH_OK);
            st = sph_restart_load_isph(q, &C.s, &err);
            if (st == SPH_OK || !strstr(err.msg, bad[b].says)) printf("  %s: %s\n", bad[b].name, err.msg);
            refused += st != SPH_OK && strstr(err.msg, bad[b].says) != NULL && C.s.step == 0 &&
                       !memcmp(x0, C.s.x, (size_t)C.s.n * sizeof *x0);
            if (b == 4) printf("  (expected) %s\n", err.msg);
        }
        printf("  valid files of the wrong content refused, the solver untouched: %d of %d\n",
               refused, b);
        CHECK_EQ_INT(refused, b);
    }
    run_free(&C);
    /* another attached array's size, or one array more */
    CHECK_EQ_INT(run_init(&C), SPH_OK);
    C.s.op.att_elem[C.s.op.natt - 1] = 8; /* as if attached with double rows */
    CHECK_EQ_INT(sph_restart_load_isph(p, &C.s, &err), SPH_ERR_ARG);
    printf("  (expected) %s\n", err.msg);
    C.s.op.att_elem[C.s.op.natt - 1] = sizeof *C.c;
    CHECK_EQ_INT(sph_isph_attach(&C.s, x0, sizeof *x0, NULL), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_isph(p, &C.s, &err), SPH_ERR_ARG);
    printf("  (expected) %s\n", err.msg);
    CHECK(C.s.step == 0 && C.s.t == 0);
    run_free(&C);
    free(x0);
    run_free(&A);
    run_free(&B);
    remove(p);
    remove(q);
}

/* ------------------------------------------------------------------ */
/* The thrombus model                                                   */

enum { TX = 20, TY = 10 };

typedef struct trun {
    sph_mesh2d w;
    sph_isph s;
    sph_thrombus th;
} trun;

static int trun_init(trun *R, int mark)
{
    const double Ht = 1e-3, dx = Ht / TY;
    sph_isph_desc d;
    sph_thrombus_desc td;
    int i, st;
    memset(R, 0, sizeof *R);
    if (sph_mesh2d_build_channel(TX * dx, Ht, &R->w) != SPH_OK) return -1;
    R->w.region[0] = 5;
    memset(&d, 0, sizeof d);
    d.dim = 2; d.dx = dx; d.nu = 3.3e-6; d.rho = 1060; d.g[0] = 0.5;
    d.hi[0] = TX * dx; d.periodic[0] = 1; d.mesh2d = &R->w;
    if ((st = sph_isph_init(&R->s, &d, TX * TY)) != SPH_OK) return st;
    for (i = 0; i < TX * TY; i++) {
        R->s.x[i][0] = (i % TX + 0.5) * dx;
        R->s.x[i][1] = (i / TX + 0.5) * dx;
    }
    memset(&td, 0, sizeof td);
    td.model = SPH_THROMBUS_SPRINGS;
    td.injured_region = 5;
    td.E = 20;
    if ((st = sph_thrombus_init(&R->th, &td, &R->s)) != SPH_OK) return st;
    for (i = 0; mark && i < TX * TY; i++) /* a clot seed on the bottom wall */
        if (i / TX < 3 && i % TX >= 6 && i % TX < 12) R->th.solid[i] = 1;
    return SPH_OK;
}

static void trun_free(trun *R)
{
    sph_thrombus_free(&R->th);
    sph_isph_free(&R->s);
    sph_mesh2d_free(&R->w);
}

static int trun_steps(trun *R, int k)
{
    int st = SPH_OK;
    while (st == SPH_OK && k-- > 0) st = sph_thrombus_step(&R->th);
    if (st != SPH_OK) printf("  %s\n", R->th.err.msg);
    return st;
}

static int same_thrombus(const sph_thrombus *a, const sph_thrombus *b)
{
    size_t n = (size_t)a->s->n;
    int64_t k;
    int ok = same_isph(a->s, b->s) && a->net.nbond == b->net.nbond &&
             a->net.nanchor == b->net.nanchor && a->broken == b->broken &&
             a->n_solid == b->n_solid && !memcmp(&a->dt_springs, &b->dt_springs, sizeof(double)) &&
             !memcmp(&a->dt_species, &b->dt_species, sizeof(double));
    if (!ok) return 0;
    ok &= !memcmp(a->c, b->c, n * sizeof *a->c) && !memcmp(a->solid, b->solid, n);
    for (k = 0; k < a->net.nbond; k++)
        ok &= a->net.bond[k].i == b->net.bond[k].i && a->net.bond[k].j == b->net.bond[k].j &&
              !memcmp(&a->net.bond[k].rest, &b->net.bond[k].rest, sizeof(double));
    for (k = 0; k < a->net.nanchor; k++)
        ok &= a->net.anchor[k].i == b->net.anchor[k].i &&
              !memcmp(a->net.anchor[k].x, b->net.anchor[k].x, 3 * sizeof(double)) &&
              !memcmp(&a->net.anchor[k].rest, &b->net.anchor[k].rest, sizeof(double));
    return ok;
}

static void thrombus(void)
{
    enum { N = 40, K = 15 };
    char p[512];
    trun A, B;
    sph_error err;
    char q[600];
    int st, v, nonet, k;
    dir_file(p, sizeof p, "th.ckpt");
    CHECK_EQ_INT(trun_init(&A, 1), SPH_OK);
    CHECK_EQ_INT(trun_steps(&A, N), SPH_OK);
    printf("  thrombus %d x %d: %ld steps to t = %.4g s, %d solid, %ld bonds, %ld anchors, %ld "
           "broken; dt %s\n", TX, TY, A.s.step, A.s.t, A.th.n_solid, A.th.n_bonds, A.th.n_anchors,
           A.th.broken, A.s.dt_reason);
    CHECK(A.th.n_bonds > 0 && A.th.n_anchors > 0);
    CHECK_EQ_INT(trun_init(&B, 1), SPH_OK);
    CHECK_EQ_INT(trun_steps(&B, K), SPH_OK);
    st = sph_restart_save_thrombus(p, &B.th, &err);
    if (st != SPH_OK) printf("  %s\n", err.msg);
    CHECK_EQ_INT(st, SPH_OK);
    trun_free(&B);
    CHECK_EQ_INT(trun_init(&B, 0), SPH_OK);
    st = sph_restart_load_thrombus(p, &B.th, &err);
    if (st != SPH_OK) printf("  %s\n", err.msg);
    CHECK_EQ_INT(st, SPH_OK);
    CHECK_EQ_INT(trun_steps(&B, N - K), SPH_OK);
    v = same_thrombus(&A.th, &B.th);
    CHECK(v);
    trun_free(&B);
    CHECK_EQ_INT(trun_init(&B, 0), SPH_OK);
    CHECK_EQ_INT(sph_restart_load_thrombus(p, &B.th, &err), SPH_OK);
    sph_springs_free(&B.th.net); /* the bonds and anchors lost */
    CHECK_EQ_INT(trun_steps(&B, N - K), SPH_OK);
    nonet = same_thrombus(&A.th, &B.th);
    printf("  thrombus restart at step %d of %d bit-identical: %s; without the network: %s\n", K,
           N, v ? "yes" : "NO", nonet ? "yes" : "no");
    CHECK(!nonet);
    /* the solver's loader refuses it (what it holds), and a network that
     * indexes particles past n */
    trun_free(&B);
    {
        run C;
        CHECK_EQ_INT(run_init(&C), SPH_OK);
        CHECK_EQ_INT(sph_restart_load_isph(p, &C.s, &err), SPH_ERR_ARG);
        printf("  (expected) %s\n", err.msg);
        CHECK(strstr(err.msg, "sph_restart_load_thrombus") != NULL && C.s.step == 0);
        run_free(&C);
    }
    snprintf(q, sizeof q, "%s.bad", p);
    for (k = 0; k < 2; k++) {
        CHECK_EQ_INT(copy_mut(p, q, k ? "springs.anchor_i" : "springs.bond_ij", MUT_HUGE), SPH_OK);
        CHECK_EQ_INT(trun_init(&B, 0), SPH_OK);
        CHECK_EQ_INT(sph_restart_load_thrombus(q, &B.th, &err), SPH_ERR_PARSE);
        printf("  (expected) %s\n", err.msg);
        CHECK(strstr(err.msg, k ? "anchor" : "bond") && B.s.step == 0 && B.th.net.nbond == 0);
        trun_free(&B);
    }
    remove(q);
    trun_free(&A);
    remove(p);
}

int main(void)
{
    container();
    solver();
    thrombus();
    return CHECK_DONE();
}
