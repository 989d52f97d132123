/* The HDF5 writer: appended rows read back exactly; the scene attribute is
 * stored; a file flushed and then abandoned (no close, as in a crash) is
 * readable with what was flushed. */
#include <hdf5.h>
#include <hdf5_hl.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ij_h5.h"
#include "ij_test.h"

int main(void)
{
    const char *path = "test_h5_out.h5";
    pid_t pid = fork();
    if (pid == 0) {
        ij_h5 *h = ij_h5_create(path, "name: x\n");
        if (!h) _exit(3);
        size_t n = 3;
        for (int t = 0; t < 5; t++) {
            double row[3] = {t, t + 0.5, -t};
            ij_h5_append(h, "/flow/stage", row, 1, &n);
            double tt = t;
            ij_h5_append(h, "/flow/time", &tt, 0, NULL);
        }
        ij_h5_attr_double(h, "/gauges/g1", "chainage", 12.5);
        ij_h5_flush(h);
        _exit(0); /* no close: the process dies with the file open */
    }
    int st;
    waitpid(pid, &st, 0);
    IJ_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    IJ_CHECK(f >= 0);
    if (f >= 0) {
        hsize_t dims[2] = {0, 0};
        IJ_CHECK(H5LTget_dataset_info(f, "/flow/stage", dims, NULL, NULL) >= 0);
        IJ_CHECK(dims[0] == 5 && dims[1] == 3);
        double buf[15];
        IJ_CHECK(H5LTread_dataset_double(f, "/flow/stage", buf) >= 0);
        IJ_CHECK_ABS(buf[3 * 4 + 1], 4.5, 0);
        IJ_CHECK_ABS(buf[3 * 2 + 2], -2.0, 0);
        double ch = 0;
        IJ_CHECK(H5LTget_attribute_double(f, "/gauges/g1", "chainage", &ch) >= 0);
        IJ_CHECK_ABS(ch, 12.5, 0);
        char txt[64] = "";
        IJ_CHECK(H5LTget_attribute_string(f, "/", "scene", txt) >= 0);
        IJ_CHECK(strcmp(txt, "name: x\n") == 0);
        H5Fclose(f);
    }
    unlink(path);
    return ij_test_finish("test_h5");
}
