/* Minimal test harness: every check states its tolerance; a failed check
 * prints file, line, the values and the tolerance, and the test exits 1. */
#ifndef IJ_TEST_H
#define IJ_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Reproducible uniform numbers in [0, 1) for the tests' random cases (a
 * 64-bit LCG, Knuth's MMIX constants; the top 53 bits). Each test seeds it. */
static unsigned long long ij_test_rng = 12345;
static inline void ij_test_seed(unsigned long long s) { ij_test_rng = s; }
static inline double urand(void)
{
    ij_test_rng = ij_test_rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return (ij_test_rng >> 11) * (1.0 / 9007199254740992.0);
}

static int ij_test_failures = 0;
static int ij_test_checks = 0;

#define IJ_CHECK(cond)                                                          \
    do {                                                                        \
        ij_test_checks++;                                                       \
        if (!(cond)) {                                                          \
            ij_test_failures++;                                                 \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                       \
    } while (0)

/* |got - want| <= tol (absolute). */
#define IJ_CHECK_ABS(got, want, tol)                                            \
    do {                                                                        \
        double g_ = (got), w_ = (want), t_ = (tol);                             \
        ij_test_checks++;                                                       \
        if (!(fabs(g_ - w_) <= t_)) {                                           \
            ij_test_failures++;                                                 \
            fprintf(stderr, "%s:%d: %s = %.12g, want %.12g (abs tol %.3g, off by %.3g)\n", \
                    __FILE__, __LINE__, #got, g_, w_, t_, fabs(g_ - w_));       \
        }                                                                       \
    } while (0)

/* |got - want| <= tol |want| (relative). */
#define IJ_CHECK_REL(got, want, tol)                                            \
    do {                                                                        \
        double g_ = (got), w_ = (want), t_ = (tol);                             \
        ij_test_checks++;                                                       \
        if (!(fabs(g_ - w_) <= t_ * fabs(w_))) {                                \
            ij_test_failures++;                                                 \
            fprintf(stderr, "%s:%d: %s = %.12g, want %.12g (rel tol %.3g, off by %.3g rel)\n", \
                    __FILE__, __LINE__, #got, g_, w_, t_,                       \
                    w_ != 0 ? fabs(g_ - w_) / fabs(w_) : fabs(g_ - w_));        \
        }                                                                       \
    } while (0)

static inline int ij_test_finish(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, ij_test_checks, ij_test_failures);
    return ij_test_failures ? 1 : 0;
}

#endif
