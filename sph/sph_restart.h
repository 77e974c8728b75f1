/* sph_restart.h - checkpoints: the whole state of a run in one versioned,
 * checksummed binary file, written atomically, read back so that the
 * continued run is bit-identical to the uninterrupted one.
 *
 * Needs sph_thrombus.h (and what it needs: sph_isph.h, sph_species.h,
 * sph_springs.h and theirs) beside it (layer 5); libc otherwise.
 *
 * Use: a driver: init and attach as for a fresh run, load, save between steps
 *     #include "sph/sph_restart.h"
 *     sph_isph s; sph_isph_desc d = {0}; sph_error err;
 *     sph_ckpt_writer last = {0};                           // the last good state
 *     double *tag = (double *)calloc(8, sizeof *tag);      // an attached array
 *     int st;
 *     d.dim = 2; d.dx = 1e-4; d.nu = 1e-6; d.periodic[0] = d.periodic[1] = 1;
 *     d.hi[0] = d.hi[1] = 4e-4;
 *     if (sph_isph_init(&s, &d, 8) != SPH_OK || !tag) return 1;
 *     sph_isph_attach(&s, tag, sizeof *tag, NULL);          // as the fresh run did
 *     st = sph_restart_load_isph("run.ckpt", &s, &err);    // instead of filling x, u
 *     if (st != SPH_OK)                                     // no file, or refused:
 *         fprintf(stderr, "restart: %s\n", err.msg);       // err.msg says why
 *     while (st == SPH_OK && s.step < 100) {
 *         st = sph_restart_snapshot_isph(&last, &s);        // in memory, before the step
 *         if (st == SPH_OK) st = sph_isph_step(&s);
 *         if (st != SPH_OK && sph_ckpt_save_mem(&last, "last_good.ckpt", &err) == SPH_OK)
 *             fprintf(stderr, "%s (its start: last_good.ckpt)\n", s.err.msg);
 *         if (st == SPH_OK && s.step % 10 == 0)             // a checkpoint interval
 *             st = sph_restart_save_isph("run.ckpt", &s, &err);
 *     }
 *     sph_ckpt_free_mem(&last); sph_isph_free(&s); free(tag);
 * The snapshot copies the saved arrays each step (no hashing: the checksum
 * is computed when sph_ckpt_save_mem writes it); loading last_good.ckpt
 * gives the state the failed step started from, e.g. for a last frame.
 * With the thrombus model: sph_restart_save_thrombus(path, &th, &err) and
 * sph_restart_load_thrombus(path, &th, &err) (th.s the solver, both
 * initialised and attached as for a fresh run) keep the solver, the
 * species, the solid flags and the spring network in one file;
 * sph_restart_snapshot_thrombus(&last, &th) is the last good state of both.
 * A driver with records of its own (sph_run.h: its clocks, the case's
 * variables) writes them beside sph_restart_put(w, s, th) in one file and
 * reads them beside sph_restart_get(r, s, th).
 *
 * What is saved (what the next step reads; sph_isph.h's begin / finish):
 *   solver: t, dt, dt_reason, step, next_id, the fluid rows 0..n-1 of x,
 *     u, psi (the PPE's warm start), V, lap_old (the AB2 history L^(n-1)),
 *     id, fresh (no L^(n-1) yet), every row of nuv (begin's viscous limit
 *     reads the last step's per-particle viscosity, and mirror rows read
 *     stale rows), have_lap_old, umax (the thrombus's CFL cap reads it),
 *     the pending dt cap of sph_isph_limit_dt, the last step's figures
 *     (ppe_iter, ppe_res, div_rms, n_in, n_out, remapped, n_old,
 *     new_of_old); open boundaries: seeded, the seeds, their phases and
 *     ports, each inlet's profile scale and seed count, the counts
 *     inserted / removed_out / removed_in / inserted_back (optional on
 *     reading: files written before backflow lack it, read as 0); each array attached with
 *     sph_isph_attach: its fluid rows (mirror rows are refilled every step);
 *   thrombus: the bonds (ends, rest lengths, order), anchors (particle,
 *     wall point, rest length), the last step's spring and species dt
 *     limits, n_solid, occluded, the solids' box, n_bonds, n_anchors,
 *     broken (its species and solid flags are attached arrays).
 * Not saved (rebuilt by the next sph_isph_begin from x): mirrors, neighbour
 * lists, the PPE's matrix, work arrays; s.nm is 0 after a load. Not saved
 * either: the desc (the caller's init gives it; a checkpoint of another dim,
 * dx or h, other ports or attached arrays of other sizes is refused, other
 * settings such as dt_max, u_blowup or the inflow values of attached arrays
 * are the caller's), phase_time. dt_reason and the dt cap's reason are kept
 * as text and given back as the solver's or the thrombus model's own name
 * ("CFL", "spring", ...), "output time", or else "checkpoint".
 *
 * File (format version SPH_CKPT_VERSION): the magic "\x89SPHRST\n", the
 * version (u32), a byte-order mark (u32 0x01020304) and 1.0 (f64: IEEE
 * doubles), then records: tag "REC1", the name's length and the name, type
 * (SPH_CKPT_U8, _I32, _I64, _F64, _CHAR or _BYTES rows of any size), element
 * size, count (u64), count * size bytes; then the end: tag "END1", the
 * record count (u64) and the 64-bit FNV-1a hash of every byte before it.
 * Native byte order: a file from a machine of the other order is refused,
 * not converted. Reading (sph_ckpt_open_read) checks the whole file first -
 * magic, version, byte order, every record's header against the bytes left,
 * duplicate names, the end marker, no trailing bytes, the checksum - and
 * the solver's loaders then check every record they need (present, type,
 * element size, count, consistent with the case) before changing anything.
 * A single changed byte anywhere always changes the FNV-1a hash.
 *
 * Writing (sph_ckpt_open_write ... sph_ckpt_close_write) goes to PATH.tmp
 * (replaced if a killed writer left one), then flush, SPH_RESTART_SYNC(f)
 * (a configuration macro: define it as fsync(fileno(f)) where POSIX is at
 * hand for a checkpoint that survives a power cut; default: nothing), close,
 * and rename over PATH: a kill or a full disk during the write leaves the
 * previous checkpoint whole (rename replaces atomically on POSIX; where it
 * refuses an existing target the old file is removed first). Every write
 * error is reported (SPH_ERR_IO, the file and the C library's reason) and
 * the .tmp removed.
 *
 * Errors: SPH_ERR_IO (open, read, write, rename), SPH_ERR_PARSE (a foreign,
 * truncated, corrupt or other-version file: err.msg says which record and
 * why, err.index its number), SPH_ERR_ARG (a checkpoint that does not fit
 * the case, a save between begin and finish), SPH_ERR_NOMEM. A loader that
 * fails at its checks changes nothing; one that fails after them (a read
 * error, no memory) says that the state is partly loaded.
 * Memory: the reader holds its record index (freed by sph_ckpt_close_read
 * and by every failure); the loaders grow the open ports' seeds and the
 * network's bonds and anchors with realloc as their own headers do.
 * Limits: offsets are C's long (files below 2 GB where long has 32 bits).
 *
 * History: 2026-12 first version.
 */
#ifndef SPH_RESTART_H
#define SPH_RESTART_H

#ifndef SPH_THROMBUS_H
#include "sph_thrombus.h"
#endif
#ifndef SPH_THROMBUS_H
#error "sph_restart.h needs sph_thrombus.h (and its headers) beside it"
#endif

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef SPH_RESTART_SYNC
#define SPH_RESTART_SYNC(f) 0
#endif

#define SPH_CKPT_VERSION 1u
#define SPH_CKPT_NAME 48 /* longest record name + 1 */

enum { SPH_CKPT_U8 = 1, SPH_CKPT_I32 = 2, SPH_CKPT_I64 = 3, SPH_CKPT_F64 = 4,
       SPH_CKPT_CHAR = 5, SPH_CKPT_BYTES = 6 };

/* ------------------------------------------------------------------ */
/* The container                                                        */

static inline uint64_t sph__ckpt_fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < n; i++) { h ^= b[i]; h *= 0x100000001b3ull; }
    return h;
}
#define SPH__CKPT_FNV0 0xcbf29ce484222325ull

#define SPH__CKPT_MAGIC "\x89SPHRST\n" /* 8 bytes */
#define SPH__CKPT_REC 0x31434552u /* "REC1" read as a little-endian u32 */
#define SPH__CKPT_END 0x31444e45u /* "END1" */

static inline const char *sph__ckpt_type_name(int t)
{
    switch (t) {
    case SPH_CKPT_U8: return "u8";
    case SPH_CKPT_I32: return "i32";
    case SPH_CKPT_I64: return "i64";
    case SPH_CKPT_F64: return "f64";
    case SPH_CKPT_CHAR: return "char";
    case SPH_CKPT_BYTES: return "bytes";
    default: return "unknown";
    }
}

/* The element size a type fixes (0: any, SPH_CKPT_BYTES; -1: no such type). */
static inline long sph__ckpt_type_elem(int t)
{
    switch (t) {
    case SPH_CKPT_U8: case SPH_CKPT_CHAR: return 1;
    case SPH_CKPT_I32: return 4;
    case SPH_CKPT_I64: case SPH_CKPT_F64: return 8;
    case SPH_CKPT_BYTES: return 0;
    default: return -1;
    }
}

typedef struct sph_ckpt_writer {
    FILE *f;
    char *path, *tmp;   /* the target and PATH.tmp (owned) */
    uint64_t hash, nrec;
    int failed;         /* a write failed: close removes the .tmp */
    /* In memory (sph_ckpt_open_mem): the file's bytes up to the end
     * marker, kept (and reused) until sph_ckpt_free_mem. */
    int to_mem, done;
    unsigned char *mem;
    size_t mem_len, mem_cap;
    sph_error err;
} sph_ckpt_writer;

static inline int sph__ckpt_wfail(sph_ckpt_writer *w, const char *what)
{
    int e = errno;
    w->failed = 1;
    return sph_error_set(&w->err, SPH_ERR_IO, (long)w->nrec, "checkpoint: writing %s (%s): %s",
                         w->tmp ? w->tmp : "?", what, e ? strerror(e) : "write failed");
}

static inline int sph__ckpt_put_bytes(sph_ckpt_writer *w, const void *p, size_t n, const char *what)
{
    if (w->failed) return w->err.status;
    if (n == 0) return SPH_OK;
    if (w->to_mem) { /* hashed when saved */
        if (w->mem_len + n > w->mem_cap) {
            size_t c = w->mem_cap + w->mem_cap / 2 > w->mem_len + n ? w->mem_cap + w->mem_cap / 2
                                                                    : w->mem_len + n + 4096;
            unsigned char *q = (unsigned char *)realloc(w->mem, c);
            if (!q) {
                w->failed = 1;
                return sph_error_set(&w->err, SPH_ERR_NOMEM, (long)w->nrec, "checkpoint in memory "
                                     "(%s): out of memory for %lu bytes", what, (unsigned long)c);
            }
            w->mem = q;
            w->mem_cap = c;
        }
        memcpy(w->mem + w->mem_len, p, n);
        w->mem_len += n;
        return SPH_OK;
    }
    errno = 0;
    if (fwrite(p, 1, n, w->f) != n) return sph__ckpt_wfail(w, what);
    w->hash = sph__ckpt_fnv(w->hash, p, n);
    return SPH_OK;
}

static inline void sph__ckpt_header(sph_ckpt_writer *w)
{
    uint32_t v[2];
    double one = 1.0;
    v[0] = SPH_CKPT_VERSION;
    v[1] = 0x01020304u;
    sph__ckpt_put_bytes(w, SPH__CKPT_MAGIC, 8, "header");
    sph__ckpt_put_bytes(w, v, sizeof v, "header");
    sph__ckpt_put_bytes(w, &one, sizeof one, "header");
}

/* Opens path.tmp (w zeroed first). */
static inline int sph__ckpt_open_tmp(sph_ckpt_writer *w, const char *path)
{
    size_t len;
    memset(w, 0, sizeof *w);
    sph_error_clear(&w->err);
    if (!path || !path[0]) return sph_error_set(&w->err, SPH_ERR_ARG, -1, "checkpoint: no path");
    len = strlen(path);
    w->path = (char *)malloc(len + 1);
    w->tmp = (char *)malloc(len + 5);
    if (!w->path || !w->tmp) {
        free(w->path); free(w->tmp); w->path = w->tmp = NULL;
        return sph_error_set(&w->err, SPH_ERR_NOMEM, -1, "checkpoint: out of memory");
    }
    memcpy(w->path, path, len + 1);
    memcpy(w->tmp, path, len);
    memcpy(w->tmp + len, ".tmp", 5);
    errno = 0;
    w->f = fopen(w->tmp, "wb");
    if (!w->f) {
        int e = errno;
        sph_error_set(&w->err, SPH_ERR_IO, -1, "checkpoint: cannot create %s: %s", w->tmp,
                      e ? strerror(e) : "fopen failed");
        free(w->path); free(w->tmp); w->path = w->tmp = NULL;
        return SPH_ERR_IO;
    }
    w->hash = SPH__CKPT_FNV0;
    return SPH_OK;
}

/* Starts a checkpoint at path: opens path.tmp and writes the header. On
 * failure w holds nothing (w.err says why). */
static inline int sph_ckpt_open_write(sph_ckpt_writer *w, const char *path)
{
    int st = sph__ckpt_open_tmp(w, path);
    if (st != SPH_OK) return st;
    sph__ckpt_header(w);
    return w->failed ? w->err.status : SPH_OK;
}

/* Starts a checkpoint in memory (the last good state of a run, taken
 * before each step and written only when a step fails): w zeroed before
 * its first use ({0}), then reused, its buffer kept. Records as for a
 * file (sph_ckpt_put), then sph_ckpt_close_mem, sph_ckpt_save_mem. */
static inline int sph_ckpt_open_mem(sph_ckpt_writer *w)
{
    unsigned char *mem = w->to_mem ? w->mem : NULL;
    size_t cap = w->to_mem ? w->mem_cap : 0;
    memset(w, 0, sizeof *w);
    sph_error_clear(&w->err);
    w->to_mem = 1;
    w->mem = mem;
    w->mem_cap = cap;
    sph__ckpt_header(w);
    return w->failed ? w->err.status : SPH_OK;
}

/* Ends a checkpoint in memory (commit 0: drops it). */
static inline int sph_ckpt_close_mem(sph_ckpt_writer *w, int commit)
{
    if (!commit && !w->failed) {
        w->failed = 1;
        sph_error_set(&w->err, SPH_ERR_ARG, -1, "checkpoint in memory: dropped");
    }
    w->done = !w->failed;
    return w->failed ? w->err.status : SPH_OK;
}

static inline void sph_ckpt_free_mem(sph_ckpt_writer *w)
{
    if (w->to_mem) free(w->mem);
    memset(w, 0, sizeof *w);
}

/* Appends one record: count elements of elem bytes (type SPH_CKPT_*; the
 * typed ones fix elem) from data under name (1 .. SPH_CKPT_NAME - 1
 * characters). After a failure every later put returns it again. */
static inline int sph_ckpt_put(sph_ckpt_writer *w, const char *name, int type, size_t elem,
                               size_t count, const void *data)
{
    uint32_t tag = SPH__CKPT_REC, nl, te[2];
    uint64_t c = (uint64_t)count;
    long fixed = sph__ckpt_type_elem(type);
    size_t len = name ? strlen(name) : 0;
    if (w->failed) return w->err.status;
    if ((!w->f && !w->to_mem) || w->done || len == 0 || len >= SPH_CKPT_NAME || fixed < 0 ||
        (fixed > 0 && (long)elem != fixed) ||
        elem == 0 || elem > 0xffffffffu || (count && !data) || (count && count > (size_t)-1 / elem)) {
        w->failed = 1;
        return sph_error_set(&w->err, SPH_ERR_ARG, (long)w->nrec, "checkpoint: bad record '%.48s' "
                             "(type %d, element %lu bytes, count %lu)", name ? name : "(null)",
                             type, (unsigned long)elem, (unsigned long)count);
    }
    nl = (uint32_t)len;
    te[0] = (uint32_t)type;
    te[1] = (uint32_t)elem;
    sph__ckpt_put_bytes(w, &tag, 4, name);
    sph__ckpt_put_bytes(w, &nl, 4, name);
    sph__ckpt_put_bytes(w, name, len, name);
    sph__ckpt_put_bytes(w, te, sizeof te, name);
    sph__ckpt_put_bytes(w, &c, 8, name);
    sph__ckpt_put_bytes(w, data, elem * count, name);
    if (!w->failed) w->nrec++;
    return w->failed ? w->err.status : SPH_OK;
}

static inline int sph_ckpt_put_f64(sph_ckpt_writer *w, const char *name, double v)
{
    return sph_ckpt_put(w, name, SPH_CKPT_F64, 8, 1, &v);
}
static inline int sph_ckpt_put_i64(sph_ckpt_writer *w, const char *name, int64_t v)
{
    return sph_ckpt_put(w, name, SPH_CKPT_I64, 8, 1, &v);
}
/* A string (NUL included), or NULL as an empty record. */
static inline int sph_ckpt_put_str(sph_ckpt_writer *w, const char *name, const char *v)
{
    return sph_ckpt_put(w, name, SPH_CKPT_CHAR, 1, v ? strlen(v) + 1 : 0, v);
}

/* Ends the checkpoint: with commit and no failure, writes the end marker
 * and checksum, flushes, syncs, closes and renames PATH.tmp over PATH;
 * otherwise (or on any failure) closes and removes PATH.tmp, leaving PATH
 * as it was. Frees what w holds; returns the first failure. */
static inline int sph_ckpt_close_write(sph_ckpt_writer *w, int commit)
{
    int st = w->failed ? w->err.status : SPH_OK;
    if (!w->f) { free(w->path); free(w->tmp); w->path = w->tmp = NULL; return st; }
    if (st == SPH_OK && commit) {
        uint32_t tag = SPH__CKPT_END;
        uint64_t h;
        sph__ckpt_put_bytes(w, &tag, 4, "end marker");
        sph__ckpt_put_bytes(w, &w->nrec, 8, "end marker");
        h = w->hash;
        errno = 0;
        if (!w->failed && fwrite(&h, 1, 8, w->f) != 8) sph__ckpt_wfail(w, "checksum");
        errno = 0;
        if (!w->failed && fflush(w->f) != 0) sph__ckpt_wfail(w, "flush");
        errno = 0;
        if (!w->failed && SPH_RESTART_SYNC(w->f) != 0) sph__ckpt_wfail(w, "sync");
    }
    errno = 0;
    if (fclose(w->f) != 0 && !w->failed && commit) sph__ckpt_wfail(w, "close");
    w->f = NULL;
    st = w->failed ? w->err.status : st;
    if (st == SPH_OK && commit) {
        errno = 0;
        if (rename(w->tmp, w->path) != 0) {
            /* (C leaves renaming onto an existing file to the system) */
            remove(w->path);
            errno = 0;
            if (rename(w->tmp, w->path) != 0) {
                int e = errno;
                st = sph_error_set(&w->err, SPH_ERR_IO, -1, "checkpoint: cannot rename %s to %s: %s",
                                   w->tmp, w->path, e ? strerror(e) : "rename failed");
            }
        }
    }
    if (st != SPH_OK || !commit) remove(w->tmp);
    free(w->path); free(w->tmp);
    w->path = w->tmp = NULL;
    return st;
}

/* Writes a checkpoint held in memory (closed by sph_ckpt_close_mem) to
 * path, atomically as sph_ckpt_close_write does. */
static inline int sph_ckpt_save_mem(const sph_ckpt_writer *m, const char *path, sph_error *err)
{
    sph_ckpt_writer w;
    int st;
    if (!m->to_mem || !m->done) {
        st = sph_error_set(err, SPH_ERR_ARG, -1, "checkpoint in memory: %s", m->to_mem ?
                           (m->failed ? m->err.msg : "not closed") : "none taken");
        return st;
    }
    st = sph__ckpt_open_tmp(&w, path);
    if (st == SPH_OK) {
        sph__ckpt_put_bytes(&w, m->mem, m->mem_len, "data");
        w.nrec = m->nrec;
        st = sph_ckpt_close_write(&w, 1);
    }
    if (err) *err = w.err;
    return st;
}

/* One record of a file being read. */
typedef struct sph_ckpt_rec {
    char name[SPH_CKPT_NAME];
    int type;
    size_t elem;
    uint64_t count;
    long off;           /* of its data in the file */
} sph_ckpt_rec;

typedef struct sph_ckpt_reader {
    FILE *f;
    int nrec, cap;
    sph_ckpt_rec *rec;  /* [nrec] in file order */
    sph_error err;
} sph_ckpt_reader;

static inline void sph_ckpt_close_read(sph_ckpt_reader *r)
{
    if (r->f) fclose(r->f);
    free(r->rec);
    r->f = NULL;
    r->rec = NULL;
    r->nrec = r->cap = 0;
}

/* Reads n bytes at the current position into p, hashing them; 0 if the
 * file ended first. */
static inline int sph__ckpt_get(sph_ckpt_reader *r, void *p, size_t n, uint64_t *h)
{
    if (n && fread(p, 1, n, r->f) != n) return 0;
    *h = sph__ckpt_fnv(*h, p, n);
    return 1;
}

static inline int sph__ckpt_rfail(sph_ckpt_reader *r, int st, long idx, const char *path,
                                  const char *what)
{
    sph_error_set(&r->err, st, idx, "checkpoint %s: %s", path, what);
    sph_ckpt_close_read(r);
    return st;
}

/* Opens path and checks the whole file (above: File); on success r indexes
 * its records (sph_ckpt_find, sph_ckpt_read), on failure r holds nothing
 * and r.err says why (SPH_ERR_PARSE: err.index the record, -1 the header). */
static inline int sph_ckpt_open_read(sph_ckpt_reader *r, const char *path)
{
    unsigned char head[24], *buf = NULL;
    char why[200];
    uint32_t v[2], tag;
    double one;
    uint64_t h = SPH__CKPT_FNV0, nrec, sum;
    long size, pos;
    size_t got;
    memset(r, 0, sizeof *r);
    sph_error_clear(&r->err);
    if (!path) return sph_error_set(&r->err, SPH_ERR_ARG, -1, "checkpoint: no path");
    errno = 0;
    r->f = fopen(path, "rb");
    if (!r->f) {
        int e = errno;
        return sph_error_set(&r->err, SPH_ERR_IO, -1, "checkpoint: cannot open %s: %s", path,
                             e ? strerror(e) : "fopen failed");
    }
    if (fseek(r->f, 0, SEEK_END) != 0 || (size = ftell(r->f)) < 0 || fseek(r->f, 0, SEEK_SET) != 0)
        return sph__ckpt_rfail(r, SPH_ERR_IO, -1, path, "cannot seek");
    got = fread(head, 1, sizeof head, r->f);
    if (got < 8 || memcmp(head, SPH__CKPT_MAGIC, 8) != 0)
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, -1, path, "not a sphclot checkpoint (no magic "
                               "\\x89SPHRST at its start)");
    if (got < sizeof head)
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, -1, path, "truncated in its header");
    memcpy(v, head + 8, sizeof v);
    memcpy(&one, head + 16, sizeof one);
    h = sph__ckpt_fnv(h, head, sizeof head);
    if (v[1] != 0x01020304u) {
        snprintf(why, sizeof why, "written on a machine of the other byte order (mark %08lx)",
                 (unsigned long)v[1]);
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, -1, path, why);
    }
    if (v[0] != SPH_CKPT_VERSION) {
        snprintf(why, sizeof why, "format version %lu, this reader reads version %u (the file is "
                 "from %s sphclot)", (unsigned long)v[0], SPH_CKPT_VERSION,
                 v[0] > SPH_CKPT_VERSION ? "a newer" : "an older");
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, -1, path, why);
    }
    if (one != 1.0)
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, -1, path, "doubles are not IEEE 754 binary64 here "
                               "or in the file");
    buf = (unsigned char *)malloc(1 << 16);
    if (!buf) return sph__ckpt_rfail(r, SPH_ERR_NOMEM, -1, path, "out of memory");
    pos = (long)sizeof head;
    for (;;) {
        sph_ckpt_rec rc;
        uint32_t nl, te[2];
        uint64_t c, left;
        long fixed, k = r->nrec;
        const char *prev = k ? r->rec[k - 1].name : "(none)";
        int j;
        if (!sph__ckpt_get(r, &tag, 4, &h)) {
            snprintf(why, sizeof why, "truncated after record %ld ('%s'): no end marker", k - 1, prev);
            goto parse_fail;
        }
        if (tag == SPH__CKPT_END) break;
        if (tag != SPH__CKPT_REC) {
            snprintf(why, sizeof why, "corrupt at byte %ld: neither a record nor the end after "
                     "record %ld ('%s')", pos, k - 1, prev);
            goto parse_fail;
        }
        memset(&rc, 0, sizeof rc);
        if (!sph__ckpt_get(r, &nl, 4, &h) || (nl > 0 && nl < SPH_CKPT_NAME &&
                                              !sph__ckpt_get(r, rc.name, nl, &h))) {
            snprintf(why, sizeof why, "truncated in the header of record %ld", k);
            goto parse_fail;
        }
        if (nl == 0 || nl >= SPH_CKPT_NAME || memchr(rc.name, 0, nl)) {
            snprintf(why, sizeof why, "corrupt header of record %ld (name of %lu bytes)", k,
                     (unsigned long)nl);
            goto parse_fail;
        }
        if (!sph__ckpt_get(r, te, sizeof te, &h) || !sph__ckpt_get(r, &c, 8, &h)) {
            snprintf(why, sizeof why, "truncated in the header of record %ld ('%s')", k, rc.name);
            goto parse_fail;
        }
        fixed = sph__ckpt_type_elem((int)te[0]);
        if (fixed < 0 || te[1] == 0 || (fixed > 0 && te[1] != (uint32_t)fixed)) {
            snprintf(why, sizeof why, "corrupt header of record %ld ('%s'): type %lu, element "
                     "%lu bytes", k, rc.name, (unsigned long)te[0], (unsigned long)te[1]);
            goto parse_fail;
        }
        pos += 4 + 4 + (long)nl + 8 + 8;
        left = (uint64_t)(size - pos);
        if (c > left / te[1]) {
            snprintf(why, sizeof why, "truncated at record %ld ('%s'): %llu x %lu bytes of data, "
                     "%llu left in the file", k, rc.name, (unsigned long long)c,
                     (unsigned long)te[1], (unsigned long long)left);
            goto parse_fail;
        }
        for (j = 0; j < r->nrec; j++)
            if (!strcmp(r->rec[j].name, rc.name)) {
                snprintf(why, sizeof why, "record %ld ('%s') repeats record %d", k, rc.name, j);
                goto parse_fail;
            }
        rc.type = (int)te[0];
        rc.elem = te[1];
        rc.count = c;
        rc.off = pos;
        for (left = c * te[1]; left > 0;) {
            size_t n = left < (1u << 16) ? (size_t)left : (size_t)1 << 16;
            if (!sph__ckpt_get(r, buf, n, &h)) {
                snprintf(why, sizeof why, "truncated at record %ld ('%s')", k, rc.name);
                goto parse_fail;
            }
            left -= n;
        }
        pos += (long)(c * te[1]);
        if (r->nrec == r->cap) {
            int cap = r->cap ? 2 * r->cap : 64;
            sph_ckpt_rec *q = (sph_ckpt_rec *)realloc(r->rec, (size_t)cap * sizeof *q);
            if (!q) { free(buf); return sph__ckpt_rfail(r, SPH_ERR_NOMEM, k, path, "out of memory"); }
            r->rec = q;
            r->cap = cap;
        }
        r->rec[r->nrec++] = rc;
    }
    free(buf);
    buf = NULL;
    if (!sph__ckpt_get(r, &nrec, 8, &h) || fread(&sum, 1, 8, r->f) != 8) {
        snprintf(why, sizeof why, "truncated in the end marker (after record %d)", r->nrec - 1);
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, r->nrec, path, why);
    }
    if (nrec != (uint64_t)r->nrec) {
        snprintf(why, sizeof why, "corrupt end marker: %llu records announced, %d found",
                 (unsigned long long)nrec, r->nrec);
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, r->nrec, path, why);
    }
    if (pos + 4 + 16 != size) {
        snprintf(why, sizeof why, "%ld bytes after the end marker", size - pos - 20);
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, r->nrec, path, why);
    }
    if (sum != h) {
        snprintf(why, sizeof why, "checksum mismatch (%016llx in the file, %016llx computed): the "
                 "file is corrupt", (unsigned long long)sum, (unsigned long long)h);
        return sph__ckpt_rfail(r, SPH_ERR_PARSE, -1, path, why);
    }
    return SPH_OK;
parse_fail:
    free(buf);
    return sph__ckpt_rfail(r, SPH_ERR_PARSE, r->nrec, path, why);
}

/* The record of that name, or NULL. */
static inline const sph_ckpt_rec *sph_ckpt_find(const sph_ckpt_reader *r, const char *name)
{
    int k;
    for (k = 0; k < r->nrec; k++)
        if (!strcmp(r->rec[k].name, name)) return &r->rec[k];
    return NULL;
}

/* Checks that the record exists with this type and element size and, if
 * count >= 0, this count; sets r.err otherwise. */
static inline const sph_ckpt_rec *sph_ckpt_expect(sph_ckpt_reader *r, const char *name, int type,
                                                  size_t elem, long count)
{
    const sph_ckpt_rec *rc = sph_ckpt_find(r, name);
    if (!rc) {
        sph_error_set(&r->err, SPH_ERR_PARSE, -1, "checkpoint: no record '%s'", name);
        return NULL;
    }
    if (rc->type != type || rc->elem != elem || (count >= 0 && rc->count != (uint64_t)count)) {
        sph_error_set(&r->err, SPH_ERR_PARSE, (long)(rc - r->rec), "checkpoint: record '%s' is "
                      "%llu x %s of %lu bytes, expected %ld x %s of %lu bytes", name,
                      (unsigned long long)rc->count, sph__ckpt_type_name(rc->type),
                      (unsigned long)rc->elem, count, sph__ckpt_type_name(type),
                      (unsigned long)elem);
        return NULL;
    }
    return rc;
}

/* Reads a record's data (rc from sph_ckpt_find / _expect) into dst, which
 * has room for rc.count * rc.elem bytes. */
static inline int sph_ckpt_read(sph_ckpt_reader *r, const sph_ckpt_rec *rc, void *dst)
{
    size_t n = (size_t)(rc->count * rc->elem);
    if (fseek(r->f, rc->off, SEEK_SET) != 0 || (n && fread(dst, 1, n, r->f) != n))
        return sph_error_set(&r->err, SPH_ERR_IO, (long)(rc - r->rec), "checkpoint: cannot read "
                             "record '%s'", rc->name);
    return SPH_OK;
}

/* One scalar (a record of count 1) into *v; SPH_ERR_PARSE if missing. */
static inline int sph_ckpt_get_f64(sph_ckpt_reader *r, const char *name, double *v)
{
    const sph_ckpt_rec *rc = sph_ckpt_expect(r, name, SPH_CKPT_F64, 8, 1);
    return rc ? sph_ckpt_read(r, rc, v) : r->err.status;
}
static inline int sph_ckpt_get_i64(sph_ckpt_reader *r, const char *name, int64_t *v)
{
    const sph_ckpt_rec *rc = sph_ckpt_expect(r, name, SPH_CKPT_I64, 8, 1);
    return rc ? sph_ckpt_read(r, rc, v) : r->err.status;
}

/* ------------------------------------------------------------------ */
/* The solver's state                                                   */

/* The names a dt reason comes back as (sph_isph.h, sph_thrombus.h). */
static inline const char *sph__restart_reason(const char *saved, int is_null)
{
    static const char *const names[] = {"CFL", "viscous", "body force", "dt_max", "fixed",
                                        "dt_init", "default", "output time", "spring",
                                        "species diffusion", "CFL solid", "solid viscosity",
                                        "stage"};
    size_t k;
    if (is_null) return NULL;
    for (k = 0; k < sizeof names / sizeof names[0]; k++)
        if (!strcmp(saved, names[k])) return names[k];
    return "checkpoint";
}

/* The solver's own arrays attached to its sph_open come first
 * (sph__isph_own); the caller's follow. */
static inline int sph__restart_own(const sph_isph *s) { return s->op.natt - s->natt; }

/* Writes the solver's state (above: What is saved) as records "isph.*"
 * and "open.*". Between steps only. */
static inline int sph_restart_put_isph(sph_ckpt_writer *w, const sph_isph *s)
{
    int n = s->n, k, own = sph__restart_own(s), st = SPH_OK;
    int64_t *id;
    char name[SPH_CKPT_NAME];
    if (s->begun)
        return sph_error_set(&w->err, SPH_ERR_ARG, -1, "checkpoint: step %ld is between "
                             "sph_isph_begin and _finish: save between steps", s->step);
    sph_ckpt_put_i64(w, "isph.dim", s->d.dim);
    sph_ckpt_put_f64(w, "isph.dx", s->d.dx);
    sph_ckpt_put_f64(w, "isph.h", s->h);
    sph_ckpt_put_i64(w, "isph.n", n);
    sph_ckpt_put_i64(w, "isph.step", s->step);
    sph_ckpt_put_i64(w, "isph.next_id", s->next_id);
    sph_ckpt_put_f64(w, "isph.t", s->t);
    sph_ckpt_put_f64(w, "isph.dt", s->dt);
    sph_ckpt_put_str(w, "isph.dt_reason", s->dt_reason);
    sph_ckpt_put_f64(w, "isph.dt_cap", s->dt_cap);
    sph_ckpt_put_str(w, "isph.dt_cap_reason", s->dt_cap_reason);
    sph_ckpt_put_f64(w, "isph.umax", s->umax);
    sph_ckpt_put_f64(w, "isph.ppe_res", s->ppe_res);
    sph_ckpt_put_f64(w, "isph.div_rms", s->div_rms);
    sph_ckpt_put_i64(w, "isph.ppe_iter", s->ppe_iter);
    sph_ckpt_put_i64(w, "isph.have_lap_old", s->have_lap_old);
    sph_ckpt_put_i64(w, "isph.n_old", s->n_old);
    sph_ckpt_put_i64(w, "isph.remapped", s->remapped);
    sph_ckpt_put_i64(w, "isph.n_in", s->n_in);
    sph_ckpt_put_i64(w, "isph.n_out", s->n_out);
    sph_ckpt_put(w, "isph.x", SPH_CKPT_F64, 8, 3 * (size_t)n, s->x);
    sph_ckpt_put(w, "isph.u", SPH_CKPT_F64, 8, 3 * (size_t)n, s->u);
    sph_ckpt_put(w, "isph.psi", SPH_CKPT_F64, 8, (size_t)n, s->psi);
    sph_ckpt_put(w, "isph.V", SPH_CKPT_F64, 8, (size_t)n, s->V);
    sph_ckpt_put(w, "isph.lap_old", SPH_CKPT_F64, 8, 3 * (size_t)n, s->lap_old);
    sph_ckpt_put(w, "isph.fresh", SPH_CKPT_U8, 1, (size_t)n, s->fresh);
    sph_ckpt_put(w, "isph.nuv", SPH_CKPT_F64, 8, (size_t)s->cap, s->nuv);
    sph_ckpt_put(w, "isph.new_of_old", SPH_CKPT_I32, 4, (size_t)s->n_old, s->new_of_old);
    /* ids: long in memory, i64 in the file */
    id = (int64_t *)malloc(((size_t)n + 1) * sizeof *id);
    if (!id) return sph_error_set(&w->err, SPH_ERR_NOMEM, -1, "checkpoint: out of memory");
    for (k = 0; k < n; k++) id[k] = s->id[k];
    sph_ckpt_put(w, "isph.id", SPH_CKPT_I64, 8, (size_t)n, id);
    free(id);
    sph_ckpt_put_i64(w, "isph.natt", s->natt);
    for (k = 0; k < s->natt; k++) {
        snprintf(name, sizeof name, "isph.attach.%d", k);
        sph_ckpt_put(w, name, SPH_CKPT_BYTES, s->op.att_elem[own + k], (size_t)n, s->op.att[own + k]);
    }
    sph_ckpt_put_i64(w, "isph.open", s->open);
    if (s->open) {
        const sph_open *o = &s->op;
        double geom[SPH_OPEN_MAX_PORTS][10], scale[SPH_OPEN_MAX_PORTS];
        int32_t pns[SPH_OPEN_MAX_PORTS];
        int p, a;
        for (p = 0; p < o->nport; p++) {
            const sph_open_port *P = &o->port[p];
            geom[p][0] = P->cond; geom[p][1] = P->region;
            for (a = 0; a < 3; a++) { geom[p][2 + a] = P->n[a]; geom[p][5 + a] = P->c[a]; }
            geom[p][8] = P->area; geom[p][9] = P->radius;
            scale[p] = P->scale;
            pns[p] = P->nseed;
        }
        sph_ckpt_put_i64(w, "open.seeded", s->seeded);
        sph_ckpt_put_i64(w, "open.inserted", o->inserted);
        sph_ckpt_put_i64(w, "open.removed_out", o->removed_out);
        sph_ckpt_put_i64(w, "open.removed_in", o->removed_in);
        sph_ckpt_put_i64(w, "open.inserted_back", o->inserted_back);
        sph_ckpt_put(w, "open.port_geometry", SPH_CKPT_F64, 8, 10 * (size_t)o->nport, geom);
        sph_ckpt_put(w, "open.port_scale", SPH_CKPT_F64, 8, (size_t)o->nport, scale);
        sph_ckpt_put(w, "open.port_nseed", SPH_CKPT_I32, 4, (size_t)o->nport, pns);
        sph_ckpt_put(w, "open.seed", SPH_CKPT_F64, 8, 3 * (size_t)o->nseed, o->seed);
        sph_ckpt_put(w, "open.phase", SPH_CKPT_F64, 8, (size_t)o->nseed, o->phase);
        sph_ckpt_put(w, "open.seed_port", SPH_CKPT_I32, 4, (size_t)o->nseed, o->seed_port);
    }
    if (w->failed) st = w->err.status;
    return st;
}

/* The solver's scalars, read and checked against s before anything moves. */
typedef struct sph__restart_isph {
    int64_t dim, n, step, next_id, ppe_iter, have_lap_old, n_old, remapped, n_in, n_out, natt;
    int64_t open, seeded, inserted, removed_out, removed_in, inserted_back;
    double dx, h, t, dt, dt_cap, umax, ppe_res, div_rms;
    const sph_ckpt_rec *reason, *cap_reason, *nuv, *nseed_rec;
    long nseed;
    char why[SPH_CKPT_NAME + 64];
} sph__restart_isph;

static inline int sph__restart_fit(sph_ckpt_reader *r, const char *fmt, long a, long b)
{
    return sph_error_set(&r->err, SPH_ERR_ARG, -1, fmt, a, b);
}

/* The checkpoint's values that index arrays: new_of_old in [-1, n), the
 * seeds on inlet ports (and on pressure outlets with backflow). */
static inline int sph__restart_check_index(sph_ckpt_reader *r, const sph_isph *s,
                                           const sph__restart_isph *q)
{
    long m = (long)q->n_old > q->nseed ? (long)q->n_old : q->nseed, k;
    int32_t *v = (int32_t *)malloc(((size_t)m + 1) * sizeof *v);
    int st;
    if (!v) return sph_error_set(&r->err, SPH_ERR_NOMEM, -1, "restart: out of memory");
    st = sph_ckpt_read(r, sph_ckpt_find(r, "isph.new_of_old"), v);
    for (k = 0; st == SPH_OK && k < (long)q->n_old; k++)
        if (v[k] < -1 || v[k] >= q->n)
            st = sph_error_set(&r->err, SPH_ERR_PARSE, -1, "restart: new_of_old[%ld] = %ld out of "
                               "range", k, (long)v[k]);
    if (st == SPH_OK && s->open) st = sph_ckpt_read(r, q->nseed_rec, v);
    for (k = 0; st == SPH_OK && s->open && k < q->nseed; k++)
        if (v[k] < 0 || v[k] >= s->op.nport || (s->op.port[v[k]].cond != SPH_MESH_INLET &&
            !(s->op.port[v[k]].cond == SPH_MESH_PRESSURE && s->op.d.backflow)))
            st = sph_error_set(&r->err, SPH_ERR_PARSE, -1, "restart: seed %ld on port %ld, not "
                               "an inlet (nor an outlet with backflow)", k, (long)v[k]);
    free(v);
    return st;
}

/* The "kind" record: what was saved ("isph", "isph+thrombus"). */
static inline int sph__restart_kind(sph_ckpt_reader *r, const char *want)
{
    char k[32];
    const sph_ckpt_rec *rc = sph_ckpt_find(r, "kind");
    memset(k, 0, sizeof k);
    if (!rc || rc->type != SPH_CKPT_CHAR || rc->count == 0 || rc->count >= sizeof k)
        return sph_error_set(&r->err, SPH_ERR_PARSE, -1, "restart: no record 'kind'");
    if (sph_ckpt_read(r, rc, k) != SPH_OK) return r->err.status;
    if (strcmp(k, want))
        return sph_error_set(&r->err, SPH_ERR_ARG, -1, "restart: the checkpoint holds '%.20s', "
                             "not '%s' (its loader: sph_restart_load_%s)", k, want,
                             strcmp(k, "isph") ? "thrombus" : "isph");
    return SPH_OK;
}

/* Checks every record the solver needs against s; fills q. Changes
 * nothing in s. */
static inline int sph__restart_check_isph(sph_ckpt_reader *r, const sph_isph *s,
                                          sph__restart_isph *q)
{
    int st = SPH_OK, k, own = sph__restart_own(s);
    long n;
    char name[SPH_CKPT_NAME];
    memset(q, 0, sizeof *q);
    if (s->begun)
        return sph_error_set(&r->err, SPH_ERR_ARG, -1, "restart: the solver is between "
                             "sph_isph_begin and _finish");
#define SPH__RI(nm, v) if (st == SPH_OK) st = sph_ckpt_get_i64(r, nm, &q->v)
#define SPH__RF(nm, v) if (st == SPH_OK) st = sph_ckpt_get_f64(r, nm, &q->v)
    SPH__RI("isph.dim", dim); SPH__RF("isph.dx", dx); SPH__RF("isph.h", h);
    SPH__RI("isph.n", n); SPH__RI("isph.step", step); SPH__RI("isph.next_id", next_id);
    SPH__RF("isph.t", t); SPH__RF("isph.dt", dt); SPH__RF("isph.dt_cap", dt_cap);
    SPH__RF("isph.umax", umax); SPH__RF("isph.ppe_res", ppe_res); SPH__RF("isph.div_rms", div_rms);
    SPH__RI("isph.ppe_iter", ppe_iter); SPH__RI("isph.have_lap_old", have_lap_old);
    SPH__RI("isph.n_old", n_old); SPH__RI("isph.remapped", remapped);
    SPH__RI("isph.n_in", n_in); SPH__RI("isph.n_out", n_out); SPH__RI("isph.natt", natt);
    SPH__RI("isph.open", open);
    if (st == SPH_OK && q->open) {
        SPH__RI("open.seeded", seeded); SPH__RI("open.inserted", inserted);
        SPH__RI("open.removed_out", removed_out); SPH__RI("open.removed_in", removed_in);
        if (st == SPH_OK && sph_ckpt_find(r, "open.inserted_back"))
            SPH__RI("open.inserted_back", inserted_back);
    }
#undef SPH__RI
#undef SPH__RF
    if (st != SPH_OK) return st;
    if (q->dim != s->d.dim || q->dx != s->d.dx || q->h != s->h)
        return sph_error_set(&r->err, SPH_ERR_ARG, -1, "restart: the checkpoint is of dim %d, dx "
                             "%.17g m, h %.17g m; this case dim %d, dx %.17g m, h %.17g m",
                             (int)q->dim, q->dx, q->h, s->d.dim, s->d.dx, s->h);
    if (q->n < 0 || q->n > s->n_max)
        return sph__restart_fit(r, "restart: %ld particles in the checkpoint, this case holds %ld "
                                "(desc.n_max)", (long)q->n, (long)s->n_max);
    if (q->n_old < 0 || q->n_old > s->n_max || q->step < 0)
        return sph__restart_fit(r, "restart: bad n_old %ld or step %ld", (long)q->n_old,
                                (long)q->step);
    if (q->open != s->open)
        return sph__restart_fit(r, "restart: the checkpoint has open boundaries %ld, this case "
                                "%ld", (long)q->open, (long)s->open);
    if (q->natt != s->natt)
        return sph__restart_fit(r, "restart: %ld arrays attached in the checkpoint, %ld here "
                                "(attach the same arrays, in the same order, before loading)",
                                (long)q->natt, (long)s->natt);
    n = (long)q->n;
    if (!sph_ckpt_expect(r, "isph.x", SPH_CKPT_F64, 8, 3 * n) ||
        !sph_ckpt_expect(r, "isph.u", SPH_CKPT_F64, 8, 3 * n) ||
        !sph_ckpt_expect(r, "isph.psi", SPH_CKPT_F64, 8, n) ||
        !sph_ckpt_expect(r, "isph.V", SPH_CKPT_F64, 8, n) ||
        !sph_ckpt_expect(r, "isph.lap_old", SPH_CKPT_F64, 8, 3 * n) ||
        !sph_ckpt_expect(r, "isph.fresh", SPH_CKPT_U8, 1, n) ||
        !sph_ckpt_expect(r, "isph.id", SPH_CKPT_I64, 8, n) ||
        !sph_ckpt_expect(r, "isph.new_of_old", SPH_CKPT_I32, 4, (long)q->n_old) ||
        !(q->nuv = sph_ckpt_expect(r, "isph.nuv", SPH_CKPT_F64, 8, -1)) ||
        !(q->reason = sph_ckpt_expect(r, "isph.dt_reason", SPH_CKPT_CHAR, 1, -1)) ||
        !(q->cap_reason = sph_ckpt_expect(r, "isph.dt_cap_reason", SPH_CKPT_CHAR, 1, -1)))
        return r->err.status;
    if (q->nuv->count > (uint64_t)s->cap)
        return sph__restart_fit(r, "restart: %ld viscosity rows in the checkpoint, this case "
                                "holds %ld", (long)q->nuv->count, (long)s->cap);
    if (q->reason->count > 64 || q->cap_reason->count > 64)
        return sph__restart_fit(r, "restart: dt reasons of %ld and %ld characters", 
                                (long)q->reason->count, (long)q->cap_reason->count);
    for (k = 0; k < s->natt; k++) {
        const sph_ckpt_rec *rc;
        snprintf(name, sizeof name, "isph.attach.%d", k);
        rc = sph_ckpt_find(r, name);
        if (rc && rc->type == SPH_CKPT_BYTES && rc->count == (uint64_t)n &&
            rc->elem != s->op.att_elem[own + k])
            return sph_error_set(&r->err, SPH_ERR_ARG, -1, "restart: attached array %d has rows "
                                 "of %lu bytes here, %lu in the checkpoint", k,
                                 (unsigned long)s->op.att_elem[own + k], (unsigned long)rc->elem);
        if (!sph_ckpt_expect(r, name, SPH_CKPT_BYTES, s->op.att_elem[own + k], n))
            return r->err.status;
    }
    if (s->open) {
        const sph_open *o = &s->op;
        double geom[SPH_OPEN_MAX_PORTS][10];
        int p, a;
        const sph_ckpt_rec *g = sph_ckpt_expect(r, "open.port_geometry", SPH_CKPT_F64, 8,
                                                10L * o->nport);
        const sph_ckpt_rec *ns;
        if (!g) return r->err.status;
        if ((st = sph_ckpt_read(r, g, geom)) != SPH_OK) return st;
        for (p = 0; p < o->nport; p++) {
            const sph_open_port *P = &o->port[p];
            int same = geom[p][0] == P->cond && geom[p][1] == P->region && geom[p][8] == P->area &&
                       geom[p][9] == P->radius;
            for (a = 0; a < 3; a++) same &= geom[p][2 + a] == P->n[a] && geom[p][5 + a] == P->c[a];
            if (!same)
                return sph__restart_fit(r, "restart: port %ld (region %ld) of the checkpoint is "
                                        "not this case's (other walls?)", p, P->region);
        }
        if (!sph_ckpt_expect(r, "open.port_scale", SPH_CKPT_F64, 8, o->nport) ||
            !sph_ckpt_expect(r, "open.port_nseed", SPH_CKPT_I32, 4, o->nport) ||
            !(ns = sph_ckpt_expect(r, "open.phase", SPH_CKPT_F64, 8, -1)))
            return r->err.status;
        if (ns->count > (uint64_t)INT32_MAX / 4)
            return sph__restart_fit(r, "restart: %ld seeds (at most %ld)", (long)ns->count,
                                    (long)(INT32_MAX / 4));
        q->nseed = (long)ns->count;
        if (!sph_ckpt_expect(r, "open.seed", SPH_CKPT_F64, 8, 3 * q->nseed) ||
            !(q->nseed_rec = sph_ckpt_expect(r, "open.seed_port", SPH_CKPT_I32, 4, q->nseed)))
            return r->err.status;
    }
    return sph__restart_check_index(r, s, q);
}

/* Reads an f64 / i32 / u8 record into dst (its size checked before). */
static inline int sph__restart_rd(sph_ckpt_reader *r, const char *name, void *dst)
{
    const sph_ckpt_rec *rc = sph_ckpt_find(r, name);
    return rc ? sph_ckpt_read(r, rc, dst) : sph_error_set(&r->err, SPH_ERR_PARSE, -1,
                                                          "checkpoint: no record '%s'", name);
}

/* Loads into s what sph__restart_check_isph accepted. */
static inline int sph__restart_apply_isph(sph_ckpt_reader *r, sph_isph *s,
                                          const sph__restart_isph *q)
{
    int st = SPH_OK, k, n = (int)q->n, own = sph__restart_own(s);
    char name[SPH_CKPT_NAME], reason[65], cap_reason[65];
    int64_t *id = (int64_t *)malloc(((size_t)n + 1) * sizeof *id);
    int32_t *map = (int32_t *)malloc(((size_t)q->n_old + 1) * sizeof *map);
    if (!id || !map) {
        free(id); free(map);
        return sph_error_set(&r->err, SPH_ERR_NOMEM, -1, "restart: out of memory");
    }
    memset(reason, 0, sizeof reason);
    memset(cap_reason, 0, sizeof cap_reason);
    if (st == SPH_OK) st = sph_ckpt_read(r, q->reason, reason);
    if (st == SPH_OK) st = sph_ckpt_read(r, q->cap_reason, cap_reason);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.id", id);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.new_of_old", map);
    if (st == SPH_OK && s->open) {
        /* the seeds first: the one allocation */
        sph_open *o = &s->op;
        int32_t *sp = (int32_t *)malloc(((size_t)q->nseed + 1) * sizeof *sp);
        if (!sp) st = sph_error_set(&r->err, SPH_ERR_NOMEM, -1, "restart: out of memory");
        if (st == SPH_OK) st = sph_ckpt_read(r, q->nseed_rec, sp);
        if (st == SPH_OK && q->nseed > o->cap_seed) {
            size_t c = (size_t)q->nseed;
            double (*x)[3] = (double (*)[3])realloc(o->seed, c * sizeof *x);
            double *ph;
            int *spp;
            if (x) o->seed = x;
            ph = x ? (double *)realloc(o->phase, c * sizeof *ph) : NULL;
            if (ph) o->phase = ph;
            spp = ph ? (int *)realloc(o->seed_port, c * sizeof *spp) : NULL;
            if (spp) { o->seed_port = spp; o->cap_seed = (int)c; }
            else st = sph_error_set(&r->err, SPH_ERR_NOMEM, -1, "restart: out of memory for "
                                    "%ld seeds", q->nseed);
        }
        if (st == SPH_OK) {
            double scale[SPH_OPEN_MAX_PORTS];
            int32_t pns[SPH_OPEN_MAX_PORTS];
            int p;
            st = sph__restart_rd(r, "open.seed", o->seed);
            if (st == SPH_OK) st = sph__restart_rd(r, "open.phase", o->phase);
            if (st == SPH_OK) st = sph__restart_rd(r, "open.port_scale", scale);
            if (st == SPH_OK) st = sph__restart_rd(r, "open.port_nseed", pns);
            if (st == SPH_OK) {
                for (k = 0; k < q->nseed; k++) o->seed_port[k] = sp[k];
                o->nseed = (int)q->nseed;
                for (p = 0; p < o->nport; p++) {
                    o->port[p].scale = scale[p];
                    o->port[p].nseed = pns[p];
                }
                o->inserted = (long)q->inserted;
                o->removed_out = (long)q->removed_out;
                o->removed_in = (long)q->removed_in;
                o->inserted_back = (long)q->inserted_back;
                s->seeded = (int)q->seeded;
            }
        }
        free(sp);
    }
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.x", s->x);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.u", s->u);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.psi", s->psi);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.V", s->V);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.lap_old", s->lap_old);
    if (st == SPH_OK) st = sph__restart_rd(r, "isph.fresh", s->fresh);
    if (st == SPH_OK) st = sph_ckpt_read(r, q->nuv, s->nuv);
    for (k = 0; st == SPH_OK && k < s->natt; k++) {
        snprintf(name, sizeof name, "isph.attach.%d", k);
        st = sph__restart_rd(r, name, s->op.att[own + k]);
    }
    if (st == SPH_OK) {
        for (k = 0; k < n; k++) s->id[k] = (long)id[k];
        for (k = 0; k < (int)q->n_old; k++) s->new_of_old[k] = map[k];
        s->n = n;
        s->nm = 0;
        s->step = (long)q->step;
        s->next_id = (long)q->next_id;
        s->t = q->t;
        s->dt = q->dt;
        s->dt_reason = sph__restart_reason(reason, q->reason->count == 0);
        s->dt_cap = q->dt_cap;
        s->dt_cap_reason = sph__restart_reason(cap_reason, q->cap_reason->count == 0);
        s->umax = q->umax;
        s->ppe_res = q->ppe_res;
        s->div_rms = q->div_rms;
        s->ppe_iter = (int)q->ppe_iter;
        s->have_lap_old = (int)q->have_lap_old;
        s->n_old = (int)q->n_old;
        s->remapped = (int)q->remapped;
        s->n_in = (int)q->n_in;
        s->n_out = (int)q->n_out;
        s->begun = 0;
        sph_error_clear(&s->err);
    }
    free(id); free(map);
    return st;
}

/* Reads the solver's state from an open reader into s (initialised and
 * attached as for a fresh run); checks first, then loads. */
static inline int sph_restart_get_isph(sph_ckpt_reader *r, sph_isph *s)
{
    sph__restart_isph q;
    int st = sph__restart_check_isph(r, s, &q);
    if (st == SPH_OK && (st = sph__restart_apply_isph(r, s, &q)) != SPH_OK) {
        char m[sizeof r->err.msg];
        memcpy(m, r->err.msg, sizeof m);
        sph_error_set(&r->err, st, r->err.index, "%.200s (the state is partly loaded: free it)", m);
    }
    return st;
}

/* ------------------------------------------------------------------ */
/* The thrombus model: network and figures (species, solid flags: the   */
/* solver's attached arrays)                                            */

static inline int sph_restart_put_thrombus(sph_ckpt_writer *w, const sph_thrombus *th)
{
    const sph_springs *net = &th->net;
    int64_t b;
    int32_t *iv;
    double *dv;
    size_t nb = (size_t)net->nbond, na = (size_t)net->nanchor, m = (nb > na ? nb : na) + 1;
    sph_ckpt_put_i64(w, "th.model", th->d.model);
    sph_ckpt_put_f64(w, "th.dt_springs", th->dt_springs);
    sph_ckpt_put_f64(w, "th.dt_species", th->dt_species);
    sph_ckpt_put_i64(w, "th.n_solid", th->n_solid);
    sph_ckpt_put_f64(w, "th.occluded", th->occluded);
    sph_ckpt_put(w, "th.lo", SPH_CKPT_F64, 8, 3, th->lo);
    sph_ckpt_put(w, "th.hi", SPH_CKPT_F64, 8, 3, th->hi);
    sph_ckpt_put_i64(w, "th.n_bonds", th->n_bonds);
    sph_ckpt_put_i64(w, "th.n_anchors", th->n_anchors);
    sph_ckpt_put_i64(w, "th.broken", th->broken);
    /* the path mean of deposition against shear (desc.t_dep): not an
     * attached array (older checkpoints lack it: their runs restart it) */
    sph_ckpt_put(w, "th.ssr_avg", SPH_CKPT_F64, 8, (size_t)th->s->n, th->ssr_avg);
    sph_ckpt_put_f64(w, "th.t_avg", th->t_avg);
    sph_ckpt_put_i64(w, "springs.sorted", net->sorted);
    iv = (int32_t *)malloc(2 * m * sizeof *iv);
    dv = (double *)malloc(3 * m * sizeof *dv);
    if (!iv || !dv) {
        free(iv); free(dv);
        return sph_error_set(&w->err, SPH_ERR_NOMEM, -1, "checkpoint: out of memory");
    }
    for (b = 0; b < net->nbond; b++) {
        iv[2 * b] = net->bond[b].i; iv[2 * b + 1] = net->bond[b].j; dv[b] = net->bond[b].rest;
    }
    sph_ckpt_put(w, "springs.bond_ij", SPH_CKPT_I32, 4, 2 * nb, iv);
    sph_ckpt_put(w, "springs.bond_rest", SPH_CKPT_F64, 8, nb, dv);
    for (b = 0; b < net->nanchor; b++) { iv[b] = net->anchor[b].i; dv[b] = net->anchor[b].rest; }
    sph_ckpt_put(w, "springs.anchor_i", SPH_CKPT_I32, 4, na, iv);
    sph_ckpt_put(w, "springs.anchor_rest", SPH_CKPT_F64, 8, na, dv);
    for (b = 0; b < net->nanchor; b++) memcpy(dv + 3 * b, net->anchor[b].x, 3 * sizeof *dv);
    sph_ckpt_put(w, "springs.anchor_x", SPH_CKPT_F64, 8, 3 * na, dv);
    free(iv); free(dv);
    return w->failed ? w->err.status : SPH_OK;
}

/* Checks the thrombus records (n: the checkpoint's particle count) and,
 * with apply, loads them into th (the network replaced). */
static inline int sph__restart_thrombus(sph_ckpt_reader *r, sph_thrombus *th, long n, int apply)
{
    int64_t model, v[5], b;
    double f[3], lo[3], hi[3];
    const sph_ckpt_rec *bij, *brest, *ai, *arest, *ax;
    int32_t *iv;
    double *dv;
    size_t nb, na, m;
    int st = sph_ckpt_get_i64(r, "th.model", &model);
    if (st != SPH_OK) return st;
    if (model != th->d.model)
        return sph__restart_fit(r, "restart: thrombus model %ld in the checkpoint, %ld here",
                                (long)model, (long)th->d.model);
    if ((st = sph_ckpt_get_f64(r, "th.dt_springs", &f[0])) != SPH_OK ||
        (st = sph_ckpt_get_f64(r, "th.dt_species", &f[1])) != SPH_OK ||
        (st = sph_ckpt_get_f64(r, "th.occluded", &f[2])) != SPH_OK ||
        (st = sph_ckpt_get_i64(r, "th.n_solid", &v[0])) != SPH_OK ||
        (st = sph_ckpt_get_i64(r, "th.n_bonds", &v[1])) != SPH_OK ||
        (st = sph_ckpt_get_i64(r, "th.n_anchors", &v[2])) != SPH_OK ||
        (st = sph_ckpt_get_i64(r, "th.broken", &v[3])) != SPH_OK ||
        (st = sph_ckpt_get_i64(r, "springs.sorted", &v[4])) != SPH_OK)
        return st;
    if (!sph_ckpt_expect(r, "th.lo", SPH_CKPT_F64, 8, 3) ||
        !sph_ckpt_expect(r, "th.hi", SPH_CKPT_F64, 8, 3) ||
        !(brest = sph_ckpt_expect(r, "springs.bond_rest", SPH_CKPT_F64, 8, -1)) ||
        !(bij = sph_ckpt_expect(r, "springs.bond_ij", SPH_CKPT_I32, 4, 2 * (long)brest->count)) ||
        !(arest = sph_ckpt_expect(r, "springs.anchor_rest", SPH_CKPT_F64, 8, -1)) ||
        !(ai = sph_ckpt_expect(r, "springs.anchor_i", SPH_CKPT_I32, 4, (long)arest->count)) ||
        !(ax = sph_ckpt_expect(r, "springs.anchor_x", SPH_CKPT_F64, 8, 3 * (long)arest->count)))
        return r->err.status;
    nb = (size_t)brest->count;
    na = (size_t)arest->count;
    m = (nb > na ? nb : na) + 1;
    iv = (int32_t *)malloc(2 * m * sizeof *iv);
    dv = (double *)malloc(3 * m * sizeof *dv);
    if (!iv || !dv) {
        free(iv); free(dv);
        return sph_error_set(&r->err, SPH_ERR_NOMEM, -1, "restart: out of memory");
    }
    st = sph_ckpt_read(r, ai, iv);
    for (b = 0; st == SPH_OK && b < (int64_t)na; b++)
        if (iv[b] < 0 || iv[b] >= n)
            st = sph_error_set(&r->err, SPH_ERR_PARSE, -1, "restart: anchor %ld on particle "
                               "%ld out of range", (long)b, (long)iv[b]);
    if (st == SPH_OK) st = sph_ckpt_read(r, bij, iv);
    for (b = 0; st == SPH_OK && b < (int64_t)nb; b++)
        if (iv[2 * b] < 0 || iv[2 * b] >= iv[2 * b + 1] || iv[2 * b + 1] >= n)
            st = sph_error_set(&r->err, SPH_ERR_PARSE, -1, "restart: bond %ld (%ld, %ld) out of "
                               "range", (long)b, (long)iv[2 * b], (long)iv[2 * b + 1]);
    if (st == SPH_OK && apply) {
        sph_springs *net = &th->net;
        sph_springs_bond *bp = (sph_springs_bond *)realloc(net->bond, m * sizeof *bp);
        sph_springs_anchor *ap = bp ? (sph_springs_anchor *)realloc(net->anchor, m * sizeof *ap) : NULL;
        if (bp) { net->bond = bp; net->cap_bond = (int64_t)m; }
        if (ap) { net->anchor = ap; net->cap_anchor = (int64_t)m; }
        if (!ap) st = sph_error_set(&r->err, SPH_ERR_NOMEM, -1, "restart: out of memory for "
                                    "%lu bonds", (unsigned long)nb);
        if (st == SPH_OK) st = sph_ckpt_read(r, brest, dv);
        for (b = 0; st == SPH_OK && b < (int64_t)nb; b++) {
            net->bond[b].i = iv[2 * b]; net->bond[b].j = iv[2 * b + 1]; net->bond[b].rest = dv[b];
        }
        if (st == SPH_OK) net->nbond = (int64_t)nb;
        if (st == SPH_OK) st = sph_ckpt_read(r, ai, iv);
        for (b = 0; st == SPH_OK && b < (int64_t)na; b++) net->anchor[b].i = iv[b];
        if (st == SPH_OK) st = sph_ckpt_read(r, arest, dv);
        for (b = 0; st == SPH_OK && b < (int64_t)na; b++) net->anchor[b].rest = dv[b];
        if (st == SPH_OK) st = sph_ckpt_read(r, ax, dv);
        for (b = 0; st == SPH_OK && b < (int64_t)na; b++)
            memcpy(net->anchor[b].x, dv + 3 * b, 3 * sizeof *dv);
        if (st == SPH_OK) st = sph__restart_rd(r, "th.lo", lo);
        if (st == SPH_OK) st = sph__restart_rd(r, "th.hi", hi);
        if (st == SPH_OK) {
            net->nanchor = (int64_t)na;
            net->sorted = (int)v[4];
            net->stale = 1;
            th->dt_springs = f[0]; th->dt_species = f[1]; th->occluded = f[2];
            th->n_solid = (int)v[0]; th->n_bonds = (long)v[1]; th->n_anchors = (long)v[2];
            th->broken = (long)v[3];
            memcpy(th->lo, lo, sizeof lo); memcpy(th->hi, hi, sizeof hi);
            sph_error_clear(&th->err);
        }
    }
    if (st == SPH_OK && sph_ckpt_find(r, "th.ssr_avg")) { /* absent before 2026-12-18: a fresh mean */
        const sph_ckpt_rec *rc = sph_ckpt_expect(r, "th.ssr_avg", SPH_CKPT_F64, 8, n);
        if (!rc || !sph_ckpt_expect(r, "th.t_avg", SPH_CKPT_F64, 8, 1)) st = r->err.status; /* both checked */
        else if (apply && (st = sph_ckpt_read(r, rc, th->ssr_avg)) == SPH_OK)
            st = sph_ckpt_get_f64(r, "th.t_avg", &th->t_avg);
    }
    free(iv); free(dv);
    return st;
}

/* ------------------------------------------------------------------ */
/* The two-call face                                                    */

/* The records of the solver s and, if th is not NULL, of the thrombus
 * model (th.s = s) after a "kind" record. */
static inline int sph__restart_put_all(sph_ckpt_writer *w, const sph_isph *s,
                                       const sph_thrombus *th)
{
    int st;
    sph_ckpt_put_str(w, "kind", th ? "isph+thrombus" : "isph");
    st = sph_restart_put_isph(w, s);
    if (st == SPH_OK && th) st = sph_restart_put_thrombus(w, th);
    if (st != SPH_OK) w->failed = 1;
    return st;
}

/* The records of the solver s and, with th (th.s = s; NULL: none), of the
 * thrombus model into an open writer (a file or memory), for a driver that
 * adds records of its own (names outside "kind", "isph.", "open.",
 * "th.", "springs."). */
static inline int sph_restart_put(sph_ckpt_writer *w, const sph_isph *s, const sph_thrombus *th)
{
    return sph__restart_put_all(w, s, th);
}

/* Loads them from an open reader (sph_ckpt_open_read) into s and th (NULL:
 * a checkpoint of the solver alone), initialised and attached as for a
 * fresh run: every check of both parts before any change. r.err says why
 * not; the reader stays open. */
static inline int sph_restart_get(sph_ckpt_reader *r, sph_isph *s, sph_thrombus *th)
{
    sph__restart_isph q;
    int st = sph__restart_kind(r, th ? "isph+thrombus" : "isph");
    if (st == SPH_OK) st = sph__restart_check_isph(r, s, &q);
    if (st == SPH_OK && th) st = sph__restart_thrombus(r, th, (long)q.n, 0);
    if (st == SPH_OK) {
        st = sph__restart_apply_isph(r, s, &q);
        if (st == SPH_OK && th) st = sph__restart_thrombus(r, th, (long)q.n, 1);
        if (st != SPH_OK) {
            char m[sizeof r->err.msg];
            memcpy(m, r->err.msg, sizeof m);
            sph_error_set(&r->err, st, r->err.index, "%.200s (the state is partly loaded: free it)", m);
        }
    }
    return st;
}

/* Saves the solver's whole state to path (atomically: above). */
static inline int sph_restart_save_isph(const char *path, const sph_isph *s, sph_error *err)
{
    sph_ckpt_writer w;
    int st = sph_ckpt_open_write(&w, path);
    if (st == SPH_OK) st = sph_ckpt_close_write(&w, sph__restart_put_all(&w, s, NULL) == SPH_OK);
    if (err) *err = w.err;
    return st;
}

/* The last good state, in memory: sph_restart_snapshot_isph(&m, &s) (or
 * _thrombus) before each step, and when a step fails sph_ckpt_save_mem(&m,
 * path, &err) writes the state the failed step started from (then
 * sph_restart_load_isph(path, ...) gives it back, e.g. for a last frame);
 * sph_ckpt_free_mem(&m) at the end. m starts zeroed ({0}); its buffer is
 * reused from step to step (a copy of the saved arrays, no hashing: the
 * checksum is computed by sph_ckpt_save_mem). */
static inline int sph_restart_snapshot_isph(sph_ckpt_writer *m, const sph_isph *s)
{
    int st = sph_ckpt_open_mem(m);
    if (st == SPH_OK) st = sph__restart_put_all(m, s, NULL);
    return sph_ckpt_close_mem(m, st == SPH_OK);
}

static inline int sph_restart_snapshot_thrombus(sph_ckpt_writer *m, const sph_thrombus *th)
{
    int st = sph_ckpt_open_mem(m);
    if (st == SPH_OK) st = sph__restart_put_all(m, th->s, th);
    return sph_ckpt_close_mem(m, st == SPH_OK);
}

/* Loads the state saved by sph_restart_save_isph into s, initialised with
 * the case's desc and with the same arrays attached (sizes checked). */
static inline int sph_restart_load_isph(const char *path, sph_isph *s, sph_error *err)
{
    sph_ckpt_reader r;
    int st = sph_ckpt_open_read(&r, path);
    if (st == SPH_OK) st = sph__restart_kind(&r, "isph");
    if (st == SPH_OK) st = sph_restart_get_isph(&r, s);
    sph_ckpt_close_read(&r);
    if (err) *err = r.err;
    return st;
}

/* The solver th.s and the thrombus model th in one file. */
static inline int sph_restart_save_thrombus(const char *path, const sph_thrombus *th,
                                            sph_error *err)
{
    sph_ckpt_writer w;
    int st = sph_ckpt_open_write(&w, path);
    if (st == SPH_OK)
        st = sph_ckpt_close_write(&w, sph__restart_put_all(&w, th->s, th) == SPH_OK);
    if (err) *err = w.err;
    return st;
}

/* Loads the solver and the thrombus model (both initialised as for a fresh
 * run, th.s the solver): every check of both parts before any change. */
static inline int sph_restart_load_thrombus(const char *path, sph_thrombus *th, sph_error *err)
{
    sph_ckpt_reader r;
    sph__restart_isph q;
    int st = sph_ckpt_open_read(&r, path);
    if (st == SPH_OK) st = sph__restart_kind(&r, "isph+thrombus");
    if (st == SPH_OK) st = sph__restart_check_isph(&r, th->s, &q);
    if (st == SPH_OK) st = sph__restart_thrombus(&r, th, (long)q.n, 0);
    if (st == SPH_OK) {
        st = sph__restart_apply_isph(&r, th->s, &q);
        if (st == SPH_OK) st = sph__restart_thrombus(&r, th, (long)q.n, 1);
        if (st != SPH_OK) {
            char m[sizeof r.err.msg];
            memcpy(m, r.err.msg, sizeof m);
            sph_error_set(&r.err, st, r.err.index, "%.200s (the state is partly loaded: free it)", m);
        }
    }
    sph_ckpt_close_read(&r);
    if (err) *err = r.err;
    return st;
}

#endif /* SPH_RESTART_H */
