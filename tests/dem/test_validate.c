/* The validate build's assertions (cmake -DICEJAM_VALIDATE=ON, dem_step.c
 * validate_step) fire: a run whose window records an overlap beyond the
 * limit without the guard stopping it (set by hand here, as a broken guard
 * would leave it) aborts at the next step with a message; the same run
 * untouched steps on. Each case runs in a child process (fork), whose end
 * the parent checks: SIGABRT, or a normal exit 0. Built only in a validate
 * build. */
#define _DEFAULT_SOURCE
#include <signal.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dem_internal.h"
#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: validate\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice: {gravity: 0}\n"
    "prescribed_flow: {stage: 90}\n";

static void child(int corrupt)
{
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) _exit(2);
    dem_set_uniform_water(f.d, 90, 0, 0, 0);
    dem_add_floe(f.d, T1_D, T1_H, v3(10, 0, 110), v3(1, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    for (int s = 0; s < 10; s++) {
        if (corrupt && s == 5) f.d->win_maxovl = 10 * f.d->P.max_overlap * f.d->P.thickness;
        if (dem_step(f.d) != 0) _exit(3);
    }
    fixture_close(&f);
    _exit(0);
}

static int run(int corrupt)
{
    fflush(stdout);
    const pid_t p = fork();
    if (p == 0) child(corrupt);
    int st = 0;
    if (p < 0 || waitpid(p, &st, 0) != p) return -1;
    return st;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_ERROR);
    const int clean = run(0), broken = run(1);
    IJ_CHECK(WIFEXITED(clean) && WEXITSTATUS(clean) == 0);
    IJ_CHECK(WIFSIGNALED(broken) && WTERMSIG(broken) == SIGABRT);
    return ij_test_finish("dem_validate");
}
