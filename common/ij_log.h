/* Logging and error reporting shared by every icejam program.
 *
 * Messages go to stderr as "PROG: LEVEL: text". A fatal numerical or input
 * error is reported with ij_error() and the caller returns a negative code up
 * to main(), which exits non-zero after closing what it has written (so no
 * recorded output is lost). Nothing in the library calls exit(). */
#ifndef IJ_LOG_H
#define IJ_LOG_H

#include <stdarg.h>

enum { IJ_LOG_ERROR = 0, IJ_LOG_WARN = 1, IJ_LOG_INFO = 2, IJ_LOG_DEBUG = 3 };

/* Program name printed in front of every message (default "icejam"). */
void ij_log_set_program(const char *name);
/* Messages above this level are dropped (default IJ_LOG_INFO). */
void ij_log_set_level(int level);
int ij_log_get_level(void);

void ij_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void ij_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void ij_info(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void ij_debug(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* The text of the last ij_error() of this process ("" if none): a service
 * that stops passes it to its partner, so the partner's message says why. */
const char *ij_log_last_error(void);

/* Wall-clock seconds from a monotonic clock (for progress and benchmarks). */
double ij_wtime(void);

#endif
