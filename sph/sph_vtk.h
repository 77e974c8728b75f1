/* sph_vtk.h - particle and triangle-wall output as VTK XML (.vtu) with a
 * .pvd time series, for ParaView / VisIt / VTK.
 *
 * Needs sph_status.h (status codes) beside it; libc otherwise. All functions
 * are static inline; no globals, no allocation, nothing printed.
 *
 * Use:
 *     enum { n = 100 };                               // particles
 *     static double x[n][3], u[n][3], p[n];           // [m], [m/s], [Pa]
 *     static sph_vtk_frame frames[2000];              // caller-owned list
 *     sph_vtk_series ser;
 *     int k, st = SPH_OK;
 *     sph_vtk_series_init(&ser, frames, 2000);
 *     for (k = 0; k <= 10 && st == SPH_OK; k++) {     // once per output time
 *         double t = 0.1 * k;                         // [s]
 *         sph_vtk_field f[3];
 *         char name[64], path[256];
 *         f[0] = sph_vtk_scalar("pressure", p);       // [Pa], n values
 *         f[1] = sph_vtk_vector("velocity", u[0]);    // [m/s], n rows of 3
 *         f[2] = sph_vtk_column("uz", u[0] + 2, 3, 1);  // one column of u [m/s]
 *         snprintf(name, sizeof name, "step_%06d.vtu", k);
 *         snprintf(path, sizeof path, "out/case/%s", name);   // the folder must exist
 *         st = sph_vtk_write_points(path, n, (const double (*)[3])x, 3, f);
 *         if (st == SPH_OK)
 *             st = sph_vtk_series_add(&ser, "out/case/case.pvd", name, t);
 *         if (st != SPH_OK) fprintf(stderr, "vtk: %s\n", sph_status_str(st));
 *     }
 *     // walls: sph_vtk_write_triangles(path, nv, x, nt, tri, nf, cellfields)
 *
 * Conventions:
 *   - Positions are rows of double[3] [m]; 2D data passes z = 0. Callers
 *     holding a non-const double (*)[3] (or int (*)[3] triangles) cast it
 *     to the const type: ISO C before C23 does not convert pointers to
 *     arrays implicitly (gcc -pedantic warns).
 *   - A field is n rows of ncomp values, double (Float64), int (Int32) or
 *     unsigned char (UInt8, sph_vtk_flags), row-major: a vector field of
 *     double[3] rows passes u[0] (or &u[0][0]). A double field may have a
 *     stride and a scale (sph_vtk_column: one column of c[i][k], or p =
 *     rho psi), gathered through a buffer: no copy by the caller.
 *     ncomp is 1 (scalar), 3 (vector) or anything up to 9 (a 3x3 tensor);
 *     0 means 1. Field and file names may not contain < > & " ' or control
 *     characters (they go into XML attributes unescaped).
 *   - Particles are written as VTK_VERTEX cells (one per point), so every
 *     filter that needs cells works on them; walls as VTK_TRIANGLE cells
 *     with 0-based node indices.
 *   - Format: XML UnstructuredGrid, version 1.0, header_type UInt64, all
 *     arrays in one "appended" section, encoding raw (no base64), in the
 *     machine's byte order (declared in the file). Raw binary keeps every
 *     double bit for bit and writes ~3x less than ASCII at %.17g.
 *   - Files are written to "<path>.tmp" and renamed over <path> only when
 *     complete, so a run that dies mid-write leaves the previous file (and
 *     the previous .pvd) intact and readable; no stray .tmp is left on
 *     error. rename() replaces atomically on POSIX; where it cannot replace
 *     an existing file (Windows) the old file is removed first, which is
 *     not atomic. Directories are not created: the caller makes them.
 *   - The .pvd series stores each frame's file name relative to the .pvd's
 *     own directory (as ParaView resolves it) and its time [s] at %.17g. It
 *     is rewritten completely after every added frame.
 *
 * Errors: SPH_OK, SPH_ERR_ARG (negative count, NULL data for a nonzero
 * count, bad ncomp, more than one data pointer, a stride below ncomp, a
 * non-finite scale, a name with forbidden characters, a triangle index out
 * of range, a path longer than SPH_VTK_PATH_MAX - 5, a non-finite time),
 * SPH_ERR_CAPACITY (series full), SPH_ERR_IO (open, write, close or rename
 * failed). Arguments are checked before any file is touched.
 *
 * Configuration macros:
 *   SPH_VTK_PATH_MAX   longest path incl. ".tmp" and NUL (default 4096)
 *   SPH_VTK_NAME_MAX   longest frame file name in a series (default 256)
 *
 * References: VTK file formats, "XML File Formats" (kitware.com, VTK User's
 * Guide ch. 19); ParaView's .pvd collection format.
 *
 * History: 2026-12 first version; 2026-12 fields with a stride and a
 * scale (sph_vtk_column), UInt8 flags (sph_vtk_flags).
 */
#ifndef SPH_VTK_H
#define SPH_VTK_H

#ifndef SPH_STATUS_H
#include "sph_status.h"
#endif
#ifndef SPH_STATUS_H
#error "sph_vtk.h needs sph_status.h (copy it beside this header)"
#endif

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#ifndef SPH_VTK_PATH_MAX
#define SPH_VTK_PATH_MAX 4096
#endif
#ifndef SPH_VTK_NAME_MAX
#define SPH_VTK_NAME_MAX 256
#endif

/* One named array on points or cells. Exactly one of d, i and b is
 * non-NULL (all may be NULL only when the count is 0). The data stays the
 * caller's; it is only read during the write call. */
typedef struct sph_vtk_field {
    const char *name;   /* array name shown in ParaView */
    int ncomp;          /* components per row, 1..9; 0 means 1 */
    const double *d;    /* count * ncomp doubles, or NULL */
    const int *i;       /* count * ncomp ints, or NULL */
    int stride;         /* d only: doubles from one row to the next (0: ncomp) */
    double scale;       /* d only: each value written times this (0: 1) */
    const unsigned char *b; /* count * ncomp bytes (flags), or NULL */
} sph_vtk_field;

static inline sph_vtk_field sph_vtk_scalar(const char *name, const double *v)
{
    sph_vtk_field f;
    memset(&f, 0, sizeof f);
    f.name = name; f.ncomp = 1; f.d = v;
    return f;
}

/* v: n rows of 3 doubles, e.g. u[0] for double u[][3]. */
static inline sph_vtk_field sph_vtk_vector(const char *name, const double *v)
{
    sph_vtk_field f = sph_vtk_scalar(name, v);
    f.ncomp = 3;
    return f;
}

static inline sph_vtk_field sph_vtk_int(const char *name, const int *v)
{
    sph_vtk_field f = sph_vtk_scalar(name, NULL);
    f.i = v;
    return f;
}

/* Flags (0 / 1, or any byte) as UInt8: n values v[0..n). */
static inline sph_vtk_field sph_vtk_flags(const char *name, const unsigned char *v)
{
    sph_vtk_field f = sph_vtk_scalar(name, NULL);
    f.b = v;
    return f;
}

/* A scalar read with a stride and written times scale: the values
 * scale * v[k * stride], k < n. One column of a row-major table (species
 * k of double c[][7]: c[0] + k, stride 7) or a quantity in other units
 * (p = rho psi: psi, stride 1, scale rho) without a copy by the caller.
 * stride 0 means 1, scale 0 means 1 (scale 1 writes the doubles as they
 * are, bit for bit). */
static inline sph_vtk_field sph_vtk_column(const char *name, const double *v, int stride, double scale)
{
    sph_vtk_field f = sph_vtk_scalar(name, v);
    f.stride = stride;
    f.scale = scale;
    return f;
}

/* A frame of a series: its file (relative to the .pvd) and time. */
typedef struct sph_vtk_frame {
    double time;                  /* [s] */
    char file[SPH_VTK_NAME_MAX];
} sph_vtk_frame;

/* A .pvd series over a caller-owned array of cap frames; n in use. */
typedef struct sph_vtk_series {
    sph_vtk_frame *frames;
    int cap;
    int n;
} sph_vtk_series;

/* ---- private helpers ---------------------------------------------------- */

/* Names go into XML attributes as they are: refuse what would need escaping
 * rather than write a file a reader rejects. */
static inline int sph__vtk_name_ok(const char *s)
{
    if (!s || !*s) return 0;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c < 0x20 || c == 0x7f || c == '<' || c == '>' || c == '&' ||
            c == '"' || c == '\'')
            return 0;
    }
    return 1;
}

static inline int sph__vtk_fields_ok(int count, int nf, const sph_vtk_field *f)
{
    int k;
    if (nf < 0 || (nf > 0 && !f)) return 0;
    for (k = 0; k < nf; k++) {
        int nc = f[k].ncomp ? f[k].ncomp : 1;
        int nsrc = (f[k].d != NULL) + (f[k].i != NULL) + (f[k].b != NULL);
        if (!sph__vtk_name_ok(f[k].name) || nc < 1 || nc > 9) return 0;
        if (nsrc > 1 || (count > 0 && nsrc == 0)) return 0;
        if (f[k].stride < 0 || (f[k].stride > 0 && f[k].stride < nc) || !isfinite(f[k].scale)) return 0;
    }
    return 1;
}

static inline int sph__vtk_ncomp(const sph_vtk_field *f)
{
    return f->ncomp ? f->ncomp : 1;
}

static inline uint64_t sph__vtk_field_bytes(int count, const sph_vtk_field *f)
{
    return (uint64_t)count * (uint64_t)sph__vtk_ncomp(f) * (f->d ? 8u : f->b ? 1u : 4u);
}

static inline const char *sph__vtk_type(const sph_vtk_field *f)
{
    return f->d ? "Float64" : f->b ? "UInt8" : "Int32";
}

static inline const char *sph__vtk_byte_order(void)
{
    const uint16_t one = 1;
    unsigned char c;
    memcpy(&c, &one, 1);
    return c ? "LittleEndian" : "BigEndian";
}

static inline void sph__vtk_tag(FILE *f, const char *type, const char *name,
                                int ncomp, uint64_t offset)
{
    fprintf(f, "        <DataArray type=\"%s\"", type);
    if (name) fprintf(f, " Name=\"%s\"", name);
    fprintf(f, " NumberOfComponents=\"%d\" format=\"appended\" offset=\"%llu\"/>\n",
            ncomp, (unsigned long long)offset);
}

/* Appended block: the UInt64 byte count, then the bytes. */
static inline int sph__vtk_put(FILE *f, const void *p, uint64_t nbytes)
{
    if (fwrite(&nbytes, sizeof nbytes, 1, f) != 1) return 0;
    return nbytes == 0 || fwrite(p, 1, (size_t)nbytes, f) == (size_t)nbytes;
}

/* Int arrays go through a small buffer so the file holds Int32 whatever
 * sizeof(int) is, without allocating. */
static inline int sph__vtk_put_int(FILE *f, const int *v, uint64_t count)
{
    int32_t buf[1024];
    uint64_t k = 0, nbytes = count * 4u;
    if (fwrite(&nbytes, sizeof nbytes, 1, f) != 1) return 0;
    while (k < count) {
        size_t m = 0;
        for (; m < 1024 && k < count; m++, k++) buf[m] = (int32_t)v[k];
        if (fwrite(buf, 4, m, f) != m) return 0;
    }
    return 1;
}

/* count rows of nc doubles at v, row k at v + k * stride, each value
 * times scale: through a buffer, as the file's contiguous Float64 rows. */
static inline int sph__vtk_put_strided(FILE *f, const double *v, uint64_t count, int nc,
                                       int stride, double scale)
{
    double buf[1024];
    uint64_t k = 0, nbytes = count * (uint64_t)nc * 8u;
    int a;
    if (fwrite(&nbytes, sizeof nbytes, 1, f) != 1) return 0;
    while (k < count) {
        size_t m = 0;
        for (; m + (size_t)nc <= 1024 && k < count; k++)
            for (a = 0; a < nc; a++) buf[m++] = scale * v[k * (uint64_t)stride + (uint64_t)a];
        if (fwrite(buf, 8, m, f) != m) return 0;
    }
    return 1;
}

/* connectivity (conn == NULL: 0, 1, ..., nc - 1), offsets and types of nc
 * cells of nvert vertices each. */
static inline int sph__vtk_put_cells(FILE *f, int nc, int nvert,
                                     const int *conn, int type)
{
    int64_t buf[1024];
    unsigned char tb[1024];
    uint64_t total = (uint64_t)nc * (uint64_t)nvert, k, nbytes;
    size_t m;
    nbytes = total * 8u;
    if (fwrite(&nbytes, sizeof nbytes, 1, f) != 1) return 0;
    for (k = 0; k < total;) {
        for (m = 0; m < 1024 && k < total; m++, k++)
            buf[m] = conn ? (int64_t)conn[k] : (int64_t)k;
        if (fwrite(buf, 8, m, f) != m) return 0;
    }
    nbytes = (uint64_t)nc * 8u;
    if (fwrite(&nbytes, sizeof nbytes, 1, f) != 1) return 0;
    for (k = 0; k < (uint64_t)nc;) { /* VTK 1.0 offsets: end of each cell */
        for (m = 0; m < 1024 && k < (uint64_t)nc; m++, k++)
            buf[m] = (int64_t)((k + 1) * (uint64_t)nvert);
        if (fwrite(buf, 8, m, f) != m) return 0;
    }
    nbytes = (uint64_t)nc;
    if (fwrite(&nbytes, sizeof nbytes, 1, f) != 1) return 0;
    memset(tb, type, sizeof tb);
    for (k = 0; k < (uint64_t)nc; k += m) {
        m = (uint64_t)nc - k < 1024 ? (size_t)((uint64_t)nc - k) : 1024;
        if (fwrite(tb, 1, m, f) != m) return 0;
    }
    return 1;
}

static inline int sph__vtk_tmp_path(const char *path, char *tmp, size_t size)
{
    int len;
    if (!path || !*path) return 0;
    len = snprintf(tmp, size, "%s.tmp", path);
    return len > 0 && (size_t)len < size;
}

/* Closes f, then moves tmp over path if everything went well; on any
 * failure removes tmp. Enters with f open on tmp and ok = no write failed. */
static inline int sph__vtk_commit(FILE *f, int ok, const char *tmp,
                                  const char *path)
{
    if (fflush(f) != 0 || ferror(f)) ok = 0;
    if (fclose(f) != 0) ok = 0;
    if (ok && rename(tmp, path) != 0) {
        remove(path); /* a platform whose rename() will not replace */
        ok = rename(tmp, path) == 0;
    }
    if (!ok) {
        remove(tmp);
        return SPH_ERR_IO;
    }
    return SPH_OK;
}

static inline void sph__vtk_data_tags(FILE *f, const char *section, int nf,
                                      const sph_vtk_field *fl, int count,
                                      uint64_t *off)
{
    int k;
    fprintf(f, "      <%s>\n", section);
    for (k = 0; k < nf; k++) {
        sph__vtk_tag(f, sph__vtk_type(&fl[k]), fl[k].name,
                     sph__vtk_ncomp(&fl[k]), *off);
        *off += 8u + sph__vtk_field_bytes(count, &fl[k]);
    }
    fprintf(f, "      </%s>\n", section);
}

static inline int sph__vtk_data_put(FILE *f, int nf, const sph_vtk_field *fl,
                                    int count)
{
    int k;
    for (k = 0; k < nf; k++) {
        int nc = sph__vtk_ncomp(&fl[k]);
        uint64_t m = (uint64_t)count * (uint64_t)nc;
        int plain = (fl[k].stride == 0 || fl[k].stride == nc) && (fl[k].scale == 0 || fl[k].scale == 1);
        int ok = fl[k].b ? sph__vtk_put(f, fl[k].b, m)
                 : fl[k].i ? sph__vtk_put_int(f, fl[k].i, m)
                 : plain ? sph__vtk_put(f, fl[k].d, m * 8u)
                 : sph__vtk_put_strided(f, fl[k].d, (uint64_t)count, nc,
                                        fl[k].stride ? fl[k].stride : nc,
                                        fl[k].scale != 0 ? fl[k].scale : 1.0);
        if (!ok) return 0;
    }
    return 1;
}

/* The one writer behind both public ones. Arguments already checked. */
static inline int sph__vtk_write_grid(const char *path, int np,
                                      const double (*x)[3], int nc, int nvert,
                                      const int *conn, int type, int npf,
                                      const sph_vtk_field *pf, int ncf,
                                      const sph_vtk_field *cf)
{
    char tmp[SPH_VTK_PATH_MAX];
    FILE *f;
    uint64_t off = 0, tot = (uint64_t)nc * (uint64_t)nvert;
    int ok;
    if (!sph__vtk_tmp_path(path, tmp, sizeof tmp)) return SPH_ERR_ARG;
    f = fopen(tmp, "wb");
    if (!f) return SPH_ERR_IO;
    fprintf(f, "<?xml version=\"1.0\"?>\n"
               "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
               "byte_order=\"%s\" header_type=\"UInt64\">\n"
               "  <UnstructuredGrid>\n"
               "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n",
            sph__vtk_byte_order(), np, nc);
    sph__vtk_data_tags(f, "PointData", npf, pf, np, &off);
    sph__vtk_data_tags(f, "CellData", ncf, cf, nc, &off);
    fprintf(f, "      <Points>\n");
    sph__vtk_tag(f, "Float64", "Points", 3, off);
    off += 8u + (uint64_t)np * 24u;
    fprintf(f, "      </Points>\n      <Cells>\n");
    sph__vtk_tag(f, "Int64", "connectivity", 1, off);
    off += 8u + tot * 8u;
    sph__vtk_tag(f, "Int64", "offsets", 1, off);
    off += 8u + (uint64_t)nc * 8u;
    sph__vtk_tag(f, "UInt8", "types", 1, off);
    fprintf(f, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n"
               "  <AppendedData encoding=\"raw\">\n   _");
    ok = sph__vtk_data_put(f, npf, pf, np) && sph__vtk_data_put(f, ncf, cf, nc)
         && sph__vtk_put(f, np ? x[0] : NULL, (uint64_t)np * 24u)
         && sph__vtk_put_cells(f, nc, nvert, conn, type);
    fprintf(f, "\n  </AppendedData>\n</VTKFile>\n");
    return sph__vtk_commit(f, ok, tmp, path);
}

/* ---- public API --------------------------------------------------------- */

/* Writes n particles at x [m] as vertex cells with nfields point fields
 * (each n rows) to path (.vtu). Leaves with path replaced by the complete
 * new file (SPH_OK) or untouched (any error). n = 0 writes a valid, empty
 * grid. */
static inline int sph_vtk_write_points(const char *path, int n,
                                       const double (*x)[3], int nfields,
                                       const sph_vtk_field *fields)
{
    if (n < 0 || (n > 0 && !x) || !sph__vtk_fields_ok(n, nfields, fields))
        return SPH_ERR_ARG;
    return sph__vtk_write_grid(path, n, x, n, 1, NULL, 1 /* VTK_VERTEX */,
                               nfields, fields, 0, NULL);
}

/* Writes a triangle mesh: nv nodes at x [m], nt triangles tri (0-based
 * node indices, each checked to lie in [0, nv)), and nfields cell fields
 * (each nt rows: a wall flag, an area, a condition value ...) to path. */
static inline int sph_vtk_write_triangles(const char *path, int nv,
                                          const double (*x)[3], int nt,
                                          const int (*tri)[3], int nfields,
                                          const sph_vtk_field *fields)
{
    int k, a;
    if (nv < 0 || nt < 0 || (nv > 0 && !x) || (nt > 0 && !tri) ||
        !sph__vtk_fields_ok(nt, nfields, fields))
        return SPH_ERR_ARG;
    for (k = 0; k < nt; k++)
        for (a = 0; a < 3; a++)
            if (tri[k][a] < 0 || tri[k][a] >= nv) return SPH_ERR_ARG;
    return sph__vtk_write_grid(path, nv, x, nt, 3, nt ? tri[0] : NULL,
                               5 /* VTK_TRIANGLE */, 0, NULL, nfields, fields);
}

/* Starts an empty series over the caller's frames[cap]. */
static inline void sph_vtk_series_init(sph_vtk_series *s, sph_vtk_frame *frames,
                                       int cap)
{
    s->frames = frames;
    s->cap = frames && cap > 0 ? cap : 0;
    s->n = 0;
}

/* (Re)writes the .pvd at pvd_path listing every frame of s, atomically. */
static inline int sph_vtk_series_write(const sph_vtk_series *s,
                                       const char *pvd_path)
{
    char tmp[SPH_VTK_PATH_MAX];
    FILE *f;
    int k;
    if (!s || !sph__vtk_tmp_path(pvd_path, tmp, sizeof tmp)) return SPH_ERR_ARG;
    f = fopen(tmp, "wb");
    if (!f) return SPH_ERR_IO;
    fprintf(f, "<?xml version=\"1.0\"?>\n"
               "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"%s\">\n"
               "  <Collection>\n", sph__vtk_byte_order());
    for (k = 0; k < s->n; k++)
        fprintf(f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" "
                   "file=\"%s\"/>\n", s->frames[k].time, s->frames[k].file);
    fprintf(f, "  </Collection>\n</VTKFile>\n");
    return sph__vtk_commit(f, 1, tmp, pvd_path);
}

/* Adds the frame (vtu_file relative to the .pvd's directory, time [s]) and
 * rewrites the .pvd. Leaves with:
 *   SPH_OK            frame recorded, .pvd on disk lists every frame;
 *   SPH_ERR_ARG       bad name (empty, too long, forbidden characters),
 *                     non-finite time or bad path: series unchanged;
 *   SPH_ERR_CAPACITY  all cap frames used: series and .pvd unchanged;
 *   SPH_ERR_IO        frame recorded, but the .pvd on disk is still the
 *                     previous complete one; the next successful add (or
 *                     sph_vtk_series_write) includes this frame. */
static inline int sph_vtk_series_add(sph_vtk_series *s, const char *pvd_path,
                                     const char *vtu_file, double time)
{
    char tmp[SPH_VTK_PATH_MAX];
    size_t len;
    if (!s || !sph__vtk_name_ok(vtu_file) || !isfinite(time) ||
        !sph__vtk_tmp_path(pvd_path, tmp, sizeof tmp))
        return SPH_ERR_ARG;
    len = strlen(vtu_file);
    if (len >= SPH_VTK_NAME_MAX) return SPH_ERR_ARG;
    if (s->n >= s->cap) return SPH_ERR_CAPACITY;
    memcpy(s->frames[s->n].file, vtu_file, len + 1);
    s->frames[s->n].time = time;
    s->n++;
    return sph_vtk_series_write(s, pvd_path);
}

#endif /* SPH_VTK_H */
