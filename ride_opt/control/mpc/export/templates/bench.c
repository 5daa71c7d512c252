/* bench.c -- replay a closed-loop input sequence recorded from the Python controller (replay.txt)
 * through ride_mpc_step_ex() and compare the damping with the Python controller's.
 * usage: ./bench [--json] [--repeat R] [replay.txt]; an unknown option, a bad R or a second file: the usage line
 * on stderr, exit 2.
 * replay.txt: "steps N" then per step: stroke, stroke rate, N preview samples, previous damping,
 * Python damping (C99 hex floats, exact). Timing: per step, the fastest of R replays. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "ride_mpc.h"

static double now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static const char USAGE[] = "usage: bench [--json] [--repeat R] [replay.txt]  (R: an integer 1 to 1000000)\n";

/* an argument this harness does not know ends it with the usage line and exit code 2 */
static int usage_error(const char *what, const char *arg) {
    fprintf(stderr, "bench: %s: %s\n%s", what, arg, USAGE);
    return 2;
}

int main(int argc, char **argv) {
    const char *path = "replay.txt";
    int json = 0, repeat = 5, i, k, r, steps, n, have_path = 0;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--json")) json = 1;
        else if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) { fputs(USAGE, stdout); return 0; }
        else if (!strcmp(argv[i], "--repeat")) {
            char *end;
            long v;
            if (i + 1 >= argc) return usage_error("missing value", "--repeat");
            v = strtol(argv[++i], &end, 10);
            if (*argv[i] == '\0' || *end != '\0' || v < 1 || v > 1000000)
                return usage_error("--repeat expects an integer 1 to 1000000, got", argv[i]);
            repeat = (int)v;
        }
        else if (argv[i][0] == '-' && argv[i][1] != '\0') return usage_error("unknown option", argv[i]);
        else if (have_path) return usage_error("more than one replay file", argv[i]);
        else { path = argv[i]; have_path = 1; }
    }
    FILE *fp = fopen(path, "r");
    if (!fp && !have_path) {   /* no file named: replay.txt next to the executable (a named file is never replaced) */
        static char buf[4096];
        const char *slash = strrchr(argv[0], '/');
        if (slash && (size_t)(slash - argv[0]) < sizeof(buf) - 16) {
            memcpy(buf, argv[0], slash - argv[0] + 1);
            strcpy(buf + (slash - argv[0] + 1), "replay.txt");
            fp = fopen(buf, "r");
        }
    }
    if (!fp) { fprintf(stderr, "bench: cannot open %s\n", path); return 2; }
    if (fscanf(fp, "%d %d", &steps, &n) != 2 || n != RIDE_MPC_N || steps < 1) {
        fprintf(stderr, "bench: bad header in %s (need \"steps %d\")\n", path, RIDE_MPC_N); return 2;
    }
    int width = 2 + RIDE_MPC_N + 2;
    double *rec = malloc(sizeof(double) * (size_t)steps * width), *t = malloc(sizeof(double) * steps);
    if (!rec || !t) return 2;
    for (k = 0; k < steps * width; ++k)
        if (fscanf(fp, "%la", &rec[k]) != 1) { fprintf(stderr, "bench: short file %s\n", path); return 2; }
    fclose(fp);
    double maxdiff = 0.0;
    int errors = 0, flagged = 0;   /* flagged: nonzero return of the step (not expected) */
    for (k = 0; k < steps; ++k) t[k] = 1e300;
    for (r = 0; r < repeat; ++r) {
        ride_mpc_state s;
        ride_mpc_init(&s);
        for (k = 0; k < steps; ++k) {
            const double *row = rec + (size_t)k * width;
            double c, t0 = now_us();
            if (ride_mpc_step_ex(&s, row, row + 2, row[2 + RIDE_MPC_N], &c, NULL, NULL)) ++flagged;
            if (!isfinite(c)) ++errors;
            double dt = now_us() - t0;
            if (dt < t[k]) t[k] = dt;
            double d = fabs(c - row[3 + RIDE_MPC_N]);
            if (!(d <= maxdiff)) maxdiff = d;   /* NaN propagates */
        }
    }
    double *sorted = malloc(sizeof(double) * steps);
    memcpy(sorted, t, sizeof(double) * steps);
    qsort(sorted, steps, sizeof(double), cmp);
    double med = steps % 2 ? sorted[steps / 2] : 0.5 * (sorted[steps / 2 - 1] + sorted[steps / 2]);
    int i99 = (int)ceil(0.99 * steps) - 1;
    if (i99 < 0) i99 = 0;
    if (json)
        printf("{\"steps\": %d, \"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, "
               "\"max_abs_diff_vs_python\": %.6e, \"non_finite\": %d, \"qp_retry_flags\": %d, \"repeat\": %d, "
               "\"horizon\": %d}\n", steps, med, sorted[i99], sorted[steps - 1], maxdiff, errors, flagged, repeat,
               RIDE_MPC_N);
    else
        printf("steps %d  median %.2f us  p99 %.2f us  max %.2f us  max |c - c_python| %.3e N s/m  errors %d\n",
               steps, med, sorted[i99], sorted[steps - 1], maxdiff, errors);
    free(rec); free(t); free(sorted);
    return errors ? 1 : 0;
}
