/*
 * units.h - length units: the names a script (`units:`, `10 cm`) and the
 * command line (`--units`) take, and the conversion between them and a
 * skeleton's own length unit.
 *
 * An Acclaim skeleton's `:units length L` says that one of its length units
 * is 1/L inches (../shared/mocap/conventions.md: metres = value * 0.0254 /
 * L; CMU's L = 0.45 makes a unit about 5.6 cm).  With D(u) an inch
 * measured in unit u, a value v in u is v / D(u) inches, L times as many
 * file units.  Every conversion is one multiplication and one division in
 * this order, so that a test (or a user with a calculator) computing
 * v * L / D(u) gets the very double amcik uses:
 *
 *   file units = v * L / D(u)      D(m) = 0.0254, D(cm) = 2.54,
 *   v          = x * D(u) / L      D(mm) = 25.4, D(in) = 1
 *
 * `file` is the skeleton's own unit (no conversion).  A BVH file does not
 * say its unit (skeleton.h, length_unit_unknown): converting its lengths
 * is refused by the callers.
 */
#ifndef AMCIK_UNITS_H
#define AMCIK_UNITS_H

#include <stddef.h>

typedef enum amcik_unit {
    AMCIK_UNIT_FILE = 0, AMCIK_UNIT_M, AMCIK_UNIT_CM, AMCIK_UNIT_MM, AMCIK_UNIT_IN,
    AMCIK_UNIT_COUNT
} amcik_unit;

/* "file", "m", "cm", "mm", "in", in that order (for "did you mean"). */
extern const char *const amcik_unit_names[AMCIK_UNIT_COUNT];

const char *amcik_unit_name(amcik_unit u);

/* The unit named by the n bytes at name (exact, case-sensitive), into *u;
 * 1 when known, else 0. */
int amcik_unit_find(const char *name, size_t n, amcik_unit *u);

/* A length v given in unit u, in file units of a skeleton whose
 * `:units length` is length_unit (v * L / D(u); v itself for FILE). */
double amcik_unit_to_file(double v, amcik_unit u, double length_unit);

/* A length x in file units, in unit u (x * D(u) / L; x itself for FILE). */
double amcik_unit_from_file(double x, amcik_unit u, double length_unit);

#endif
