/*
 * helpers.c - see helpers.h.  Paths are found from $AMCIK_TOP (set by the
 * Makefile) or else the current directory.
 */
#include "helpers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

void amcik_test_assert_near(double a, double b, double tol, const char *expr,
                            const char *file, int line)
{
    if (fabs(a - b) <= tol)
        return;
    print_error("%s = %.17g, expected %.17g within %g (off by %g)\n", expr, a, b, tol,
                fabs(a - b));
    _fail(file, line);
}

static const char *top(void)
{
    const char *t = getenv("AMCIK_TOP");
    return t && *t ? t : ".";
}

const char *amcik_test_data(const char *name)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s/tests/data/%s", top(), name);
    return buf;
}

const char *amcik_test_shared(const char *name)
{
    static char buf[4096];
    struct stat st;
    snprintf(buf, sizeof buf, "%s/../shared/mocap", top());
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        return NULL;
    snprintf(buf, sizeof buf, "%s/../shared/mocap/%s", top(), name);
    return buf;
}

char *amcik_test_slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        print_error("cannot open %s\n", path);
        fail();
    }
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, fp), (size_t)n);
    buf[n] = '\0';
    fclose(fp);
    if (len)
        *len = (size_t)n;
    return buf;
}
