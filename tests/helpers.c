/*
 * helpers.c - see helpers.h.  Paths are found from $AMCIK_TOP (set by the
 * Makefile) or else the current directory.
 */
#include "helpers.h"

#include <dirent.h>
#include <math.h>
#include <string.h>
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

double amcik_test_uniform(uint64_t *state, double lo, double hi)
{
    uint64_t x = *state;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    *state = x;
    return lo + (hi - lo) * ((double)(x >> 11) / 9007199254740992.0);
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

int amcik_test_unlisted(const char *dir, char (*names)[128], int rows)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int missing = 0;
    for (struct dirent *de; (de = readdir(d)) != NULL;) {
        if (de->d_name[0] == '.' || strcmp(de->d_name, "EXPECTED") == 0)
            continue;
        int found = 0;
        for (int i = 0; i < rows && i < 256; i++)
            found |= strcmp(names[i], de->d_name) == 0;
        if (!found) {
            print_error("%s/%s has no row in EXPECTED\n", dir, de->d_name);
            missing++;
        }
    }
    closedir(d);
    return missing;
}

/* Parses the dof list into the bone, with open limits. */
static void add_dofs(amcik_bone *b, const char *dof)
{
    static const char *const names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
    char buf[64];
    snprintf(buf, sizeof buf, "%s", dof ? dof : "");
    for (char *t = strtok(buf, " "); t; t = strtok(NULL, " "))
        for (int c = 0; c < 7; c++)
            if (strcmp(t, names[c]) == 0) {
                b->limits[b->n_dof][0] = -HUGE_VAL;
                b->limits[b->n_dof][1] = HUGE_VAL;
                b->dof[b->n_dof++] = (unsigned char)c;
            }
}

void amcik_test_build(amcik_skeleton *sk, const amcik_test_bone *spec, int n, const char *root_dof,
                  const double root_orient[3], const char *root_order, const double root_pos[3],
                  int angle_rad)
{
    amcik_skeleton_init(sk);
    sk->angle_rad = angle_rad;
    sk->n_bones = n + 1;
    sk->bones = calloc((size_t)n + 1, sizeof *sk->bones);
    assert_non_null(sk->bones);
    amcik_bone *r = &sk->bones[0];
    strcpy(r->name, "root");
    r->parent = -1;
    strcpy(r->axis_order, root_order ? root_order : "XYZ");
    if (root_orient)
        memcpy(r->axis, root_orient, sizeof r->axis);
    if (root_pos)
        memcpy(sk->root_position, root_pos, sizeof sk->root_position);
    add_dofs(r, root_dof);
    for (int i = 0; i < n; i++) {
        amcik_bone *b = &sk->bones[i + 1];
        snprintf(b->name, sizeof b->name, "%s", spec[i].name);
        b->id = i + 1;
        b->parent = spec[i].parent;
        memcpy(b->direction, spec[i].dir, sizeof b->direction);
        b->length = spec[i].length;
        memcpy(b->axis, spec[i].axis, sizeof b->axis);
        strcpy(b->axis_order, spec[i].order ? spec[i].order : "XYZ");
        add_dofs(b, spec[i].dof);
    }
    amcik_error err;
    assert_int_equal(amcik_skeleton_finish(sk, "test", &err), AMCIK_OK);
}

