// fuzz-seeds: motions/*.asf tests/data/*.asf tests/data/bad/*.asf tests/data/retarget/*.asf
/*
 * fuzz_asf.c - the ASF reader, and the writer's promise that its output
 * reads back as the same skeleton: parse -> write -> parse -> compare
 * field by field (doubles bit for bit), and the second write is the first
 * byte for byte.
 */
#include "fuzz.h"

#include <stdint.h>

static int same_str(const char *a, const char *b)
{
    return (!a && !b) || (a && b && strcmp(a, b) == 0);
}

static int same_doubles(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

static void compare(const amcik_skeleton *a, const amcik_skeleton *b)
{
    FUZZ_REQUIRE(same_str(a->version, b->version), "version '%s' became '%s'", a->version, b->version);
    FUZZ_REQUIRE(same_str(a->name, b->name), "name '%s' became '%s'", a->name, b->name);
    FUZZ_REQUIRE(same_str(a->name_space, b->name_space), "namespace changed");
    FUZZ_REQUIRE(same_str(a->documentation, b->documentation), "documentation '%s' became '%s'",
                 a->documentation, b->documentation);
    FUZZ_REQUIRE(same_str(a->units_extra, b->units_extra), "units extra changed");
    FUZZ_REQUIRE(same_doubles(&a->mass, &b->mass, 1) && same_doubles(&a->length_unit, &b->length_unit, 1),
                 "units changed");
    FUZZ_REQUIRE(a->angle_rad == b->angle_rad, "angle unit changed");
    FUZZ_REQUIRE(same_doubles(a->root_position, b->root_position, 3), "root position changed");
    FUZZ_REQUIRE(a->n_bones == b->n_bones, "%d bones became %d", a->n_bones, b->n_bones);
    FUZZ_REQUIRE(a->n_channels == b->n_channels, "channel count changed");
    for (int i = 0; i < a->n_bones; i++) {
        const amcik_bone *x = &a->bones[i], *y = &b->bones[i];
        FUZZ_REQUIRE(strcmp(x->name, y->name) == 0, "bone %d '%s' became '%s'", i, x->name, y->name);
        FUZZ_REQUIRE(x->id == y->id, "bone '%s' id %d became %d", x->name, x->id, y->id);
        FUZZ_REQUIRE(same_doubles(x->direction, y->direction, 3), "bone '%s' direction", x->name);
        FUZZ_REQUIRE(same_doubles(&x->length, &y->length, 1), "bone '%s' length", x->name);
        FUZZ_REQUIRE(same_doubles(x->axis, y->axis, 3), "bone '%s' axis", x->name);
        FUZZ_REQUIRE(strcmp(x->axis_order, y->axis_order) == 0, "bone '%s' axis order '%s' became '%s'",
                     x->name, x->axis_order, y->axis_order);
        FUZZ_REQUIRE(x->n_dof == y->n_dof && memcmp(x->dof, y->dof, (size_t)x->n_dof) == 0,
                     "bone '%s' dof", x->name);
        FUZZ_REQUIRE(x->has_limits == y->has_limits, "bone '%s' has_limits %d became %d", x->name,
                     x->has_limits, y->has_limits);
        FUZZ_REQUIRE(same_doubles(&x->limits[0][0], &y->limits[0][0], 2 * AMCIK_MAX_DOF),
                     "bone '%s' limits", x->name);
        FUZZ_REQUIRE(same_str(x->extra, y->extra), "bone '%s' extra '%s' became '%s'", x->name,
                     x->extra, y->extra);
        FUZZ_REQUIRE(x->parent == y->parent, "bone '%s' parent %d became %d", x->name, x->parent,
                     y->parent);
    }
}

static void write_asf(const amcik_skeleton *sk, fuzz_buf *out)
{
    amcik_error err;
    fuzz_buf_open(out);
    int rc = amcik_asf_write(sk, out->fp, &err);
    FUZZ_REQUIRE(rc == AMCIK_OK, "the writer failed: %s", err.msg);
    fuzz_buf_close(out);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    amcik_skeleton a, b;
    amcik_error err;
    int rc = amcik_asf_parse(&a, (const char *)data, size, "fuzz.asf", NULL, NULL, &err);
    if (rc != AMCIK_OK) {
        fuzz_check_error(rc, &err);
        FUZZ_REQUIRE(a.n_bones == 0 && a.bones == NULL, "a failed parse left bones");
        return 0;
    }
    fuzz_buf w1, w2;
    write_asf(&a, &w1);
    rc = amcik_asf_parse(&b, w1.data, w1.len, "written.asf", NULL, NULL, &err);
    FUZZ_REQUIRE(rc == AMCIK_OK, "the written skeleton does not read back: %ld:%ld: %s\n%s",
                 err.line, err.column, err.msg, w1.data);
    compare(&a, &b);
    write_asf(&b, &w2);
    FUZZ_REQUIRE(w1.len == w2.len && memcmp(w1.data, w2.data, w1.len) == 0,
                 "writing twice gives different bytes");
    free(w1.data);
    free(w2.data);
    amcik_skeleton_release(&a);
    amcik_skeleton_release(&b);
    return 0;
}
