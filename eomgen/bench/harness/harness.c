/*
 * eomgen bench: per-call time of generated C functions.
 *
 * Built by `eomgen bench` with `gcc -O3` together with the generated <robot>.c (a separate translation
 * unit, no LTO, so calls cannot be inlined or hoisted) and a generated "bench_table.h" that lists the
 * functions: BENCH_FN(name, arity, has_p, out_size, cfunction).
 *
 * Usage: harness STATES_FILE CALLS REPEATS
 *   STATES_FILE: "S N NP" then S states of q qd qdd tau (N values each), then NP parameter values.
 *   A four-input function (passivity_torque(q, qd, v, a)) gets v = tau and a = qdd of the state, as
 *   `eomgen check` feeds it (checks/suite.py controller_inputs).
 * Prints one JSON object: {"function": [ns per call of each repeat], ...}. Each repeat runs CALLS calls
 * cycling through the S states (S a power of two); every output's first entry is summed into a volatile sink.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench_table.h"

typedef void (*fn1)(const double *, double *);
typedef void (*fn2)(const double *, const double *, double *);
typedef void (*fn3)(const double *, const double *, const double *, double *);
typedef void (*fn4)(const double *, const double *, const double *, const double *, double *);
typedef void (*fn5)(const double *, const double *, const double *, const double *, const double *, double *);

typedef struct {
    const char *name;
    int arity;       /* state inputs: 1 = q, 2 = q qd, 3 = q qd qdd|tau, 4 = q qd v a (v = tau, a = qdd) */
    int uses_tau;    /* third input is tau (forward dynamics) instead of qdd */
    int has_p;
    int out_size;
    void (*fn)(void);
} bench_entry;

#define BENCH_FN(name, arity, uses_tau, has_p, out_size, cfn) {name, arity, uses_tau, has_p, out_size, (void (*)(void))cfn},
static const bench_entry ENTRIES[] = {BENCH_FUNCTIONS};
#undef BENCH_FN

static volatile double sink;

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

#define TIMED_LOOP(CALL)                                                        \
    for (k = 0; k < calls; ++k) {                                                \
        const double *s = states + (size_t)(k & (S - 1)) * (size_t)stride;     \
        const double *q = s, *qd = s + N, *third = s + (e->uses_tau ? 3 : 2) * N; \
        const double *v = s + 3 * N, *a = s + 2 * N;                             \
        (void)qd;                                                                \
        (void)third;                                                             \
        (void)v;                                                                 \
        (void)a;                                                                 \
        CALL;                                                                    \
        acc += out[0];                                                           \
    }

/* S must be a power of two (the state index is k & (S - 1)). */
static double time_entry(const bench_entry *e, const double *states, long S, int N, const double *p, long calls) {
    double out[BENCH_MAX_OUT];
    const int stride = 4 * N;
    double acc = 0.0;
    long k;
    double t0 = now_ns();
    switch (e->arity * 2 + e->has_p) {
    case 2: TIMED_LOOP(((fn1)e->fn)(q, out)) break;
    case 3: TIMED_LOOP(((fn2)e->fn)(q, p, out)) break;
    case 4: TIMED_LOOP(((fn2)e->fn)(q, qd, out)) break;
    case 5: TIMED_LOOP(((fn3)e->fn)(q, qd, p, out)) break;
    case 6: TIMED_LOOP(((fn3)e->fn)(q, qd, third, out)) break;
    case 7: TIMED_LOOP(((fn4)e->fn)(q, qd, third, p, out)) break;
    case 8: TIMED_LOOP(((fn4)e->fn)(q, qd, v, a, out)) break;
    case 9: TIMED_LOOP(((fn5)e->fn)(q, qd, v, a, p, out)) break;
    default: return -1.0;
    }
    double t1 = now_ns();
    sink = acc;
    return (t1 - t0) / (double)calls;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s STATES_FILE CALLS REPEATS\n", argv[0]);
        return 2;
    }
    FILE *fh = fopen(argv[1], "r");
    int S, N, NP, i, r;
    if (!fh || fscanf(fh, "%d %d %d", &S, &N, &NP) != 3) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    double *states = malloc(sizeof(double) * (size_t)(S * 4 * N + NP + 1));
    for (i = 0; i < S * 4 * N + NP; ++i) {
        if (fscanf(fh, "%lf", &states[i]) != 1) {
            fprintf(stderr, "short states file\n");
            return 2;
        }
    }
    fclose(fh);
    const double *p = states + S * 4 * N;
    long calls = atol(argv[2]);
    int repeats = atoi(argv[3]);
    int count = (int)(sizeof(ENTRIES) / sizeof(ENTRIES[0]));
    printf("{");
    for (i = 0; i < count; ++i) {
        time_entry(&ENTRIES[i], states, S, N, p, calls / 10 + 1); /* warm-up */
        printf("%s\"%s\": [", i ? ", " : "", ENTRIES[i].name);
        for (r = 0; r < repeats; ++r)
            printf("%s%.4f", r ? ", " : "", time_entry(&ENTRIES[i], states, S, N, p, calls));
        printf("]");
    }
    printf("}\n");
    free(states);
    return 0;
}
