/*
 * helpers.h - shared test helpers: cmocka includes, a double comparison that
 * prints both values, and paths to the test data and ../shared/mocap.
 */
#ifndef AMCIK_TEST_HELPERS_H
#define AMCIK_TEST_HELPERS_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

/* Fails the test unless |a - b| <= tol, printing both values. */
#define assert_near(a, b, tol) amcik_test_assert_near((a), (b), (tol), #a, __FILE__, __LINE__)
void amcik_test_assert_near(double a, double b, double tol, const char *expr,
                            const char *file, int line);

/* Path of a file under tests/data (static buffer, valid until the next call). */
const char *amcik_test_data(const char *name);

/* Path of ../shared/mocap/NAME, or NULL when the shared folder is absent
 * (the caller then skips, visibly, with cmocka's skip()). */
const char *amcik_test_shared(const char *name);

/* A uniform number in [lo, hi) from a xorshift64 generator: deterministic
 * random poses for the tests. */
double amcik_test_uniform(uint64_t *state, double lo, double hi);

/* Reads a whole file into a malloc'd NUL-terminated buffer; fails the test
 * when it cannot. */
char *amcik_test_slurp(const char *path, size_t *len);

/* Files of a corpus folder with no row in its EXPECTED table: each is
 * printed, and their count returned (names: the first min(rows, 256) rows'
 * file names).  Dot files and EXPECTED itself are not rows. */
int amcik_test_unlisted(const char *dir, char (*names)[128], int rows);

#include "amcik/skeleton.h"

/* A skeleton built by hand: spec[i] becomes bones[i + 1], parent an index
 * into bones (0 = the root); dof a space-separated list ("rx rz"); no limits.
 * The root gets root_dof, orientation, axis order and position (NULL for
 * none / zero / "XYZ"). */
typedef struct amcik_test_bone {
    const char *name;
    int parent;
    double dir[3], length, axis[3];
    const char *order;
    const char *dof;
} amcik_test_bone;

void amcik_test_build(amcik_skeleton *sk, const amcik_test_bone *spec, int n, const char *root_dof,
                      const double root_orient[3], const char *root_order,
                      const double root_pos[3], int angle_rad);

#endif
