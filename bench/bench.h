/* bench.h - timing, medians and the results table shared by the benchmarks.
 *
 * bench_now()                 monotonic wall clock [s]
 * bench_cpu()                 CPU time of the process, all its threads [s]
 *                             (CLOCK_PROCESS_CPUTIME_ID): what the run got of
 *                             the cores, so preemption by other jobs does not
 *                             count (busy-waiting OpenMP threads do: run with
 *                             OMP_WAIT_POLICY=passive)
 * bench_thread_cpu()          CPU time of the calling thread [s]
 * bench_pair_ratio(a, b, n, &q1, &q3)  median of a[k] / b[k] over n pairs
 *                             measured side by side (quartiles in q1, q3): a
 *                             load that drifts over many pairs cancels in each
 *                             ratio, where a ratio of medians keeps it
 * bench_median(v, n)          median of n samples (sorts v in place)
 * bench_row(...)              prints one table row and appends it to
 *                             out/bench/results.csv with the columns
 *                             bench,case,n,threads,metric,value,unit,baseline,ratio
 * bench_arg_*(argc, argv, key, default)   key=value command-line arguments
 * bench_threads()             OpenMP threads in use (1 without OpenMP)
 */
#ifndef SPH_BENCH_H
#define SPH_BENCH_H
#define _POSIX_C_SOURCE 200112L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double bench__clock(clockid_t id)
{
    struct timespec ts;
    if (clock_gettime(id, &ts) != 0) return 0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double bench_cpu(void) { return bench__clock(CLOCK_PROCESS_CPUTIME_ID); }
static inline double bench_thread_cpu(void) { return bench__clock(CLOCK_THREAD_CPUTIME_ID); }

static inline int bench__cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench__cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The quartile of sorted v[0..n-1] at fraction f (linear between ranks). */
static inline double bench__quant(const double *v, int n, double f)
{
    double r = f * (n - 1);
    int i = (int)r;
    return i + 1 < n ? v[i] + (r - i) * (v[i + 1] - v[i]) : v[n - 1];
}

static inline double bench_pair_ratio(const double *a, const double *b, int n, double *q1, double *q3)
{
    double r[256], m;
    int k;
    if (n > 256) n = 256;
    if (n < 1) return *q1 = *q3 = 0;
    for (k = 0; k < n; k++) r[k] = b[k] > 0 ? a[k] / b[k] : 0;
    m = bench_median(r, n); /* sorts r */
    *q1 = bench__quant(r, n, 0.25);
    *q3 = bench__quant(r, n, 0.75);
    return m;
}

static inline int bench_threads(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

static inline void bench_set_threads(int t)
{
#ifdef _OPENMP
    omp_set_num_threads(t);
#else
    (void)t;
#endif
}

static inline void bench_header(void)
{
    printf("%-12s %-28s %9s %3s %-22s %12s %-10s %12s %8s\n", "bench", "case",
           "n", "thr", "metric", "value", "unit", "baseline", "ratio");
}

/* baseline <= 0 means "no baseline for this row": ratio left empty. */
static inline void bench_row(const char *bench, const char *cas, long n,
                             int threads, const char *metric, double value,
                             const char *unit, double baseline)
{
    FILE *f;
    int fresh;
    struct stat st;
    double ratio = baseline > 0 ? value / baseline : 0.0;
    printf("%-12s %-28s %9ld %3d %-22s %12.4g %-10s ", bench, cas, n, threads,
           metric, value, unit);
    if (baseline > 0) printf("%12.4g %8.3f\n", baseline, ratio);
    else printf("%12s %8s\n", "-", "-");
    mkdir("out", 0777);
    mkdir("out/bench", 0777);
    fresh = stat("out/bench/results.csv", &st) != 0;
    f = fopen("out/bench/results.csv", "a");
    if (!f) return;
    if (fresh) fprintf(f, "bench,case,n,threads,metric,value,unit,baseline,ratio\n");
    fprintf(f, "%s,%s,%ld,%d,%s,%.6g,%s,", bench, cas, n, threads, metric,
            value, unit);
    if (baseline > 0) fprintf(f, "%.6g,%.6g\n", baseline, ratio);
    else fprintf(f, ",\n");
    fclose(f);
}

static inline const char *bench__arg(int argc, char **argv, const char *key)
{
    size_t k = strlen(key);
    int i;
    for (i = 1; i < argc; i++)
        if (strncmp(argv[i], key, k) == 0 && argv[i][k] == '=') return argv[i] + k + 1;
    return NULL;
}

static inline double bench_arg_d(int argc, char **argv, const char *key, double def)
{
    const char *v = bench__arg(argc, argv, key);
    return v ? atof(v) : def;
}

static inline long bench_arg_l(int argc, char **argv, const char *key, long def)
{
    const char *v = bench__arg(argc, argv, key);
    return v ? atol(v) : def;
}

#endif
