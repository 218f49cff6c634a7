/*
 * units.c - length units and their conversion to a skeleton's own unit
 * (units.h).  The order of the operations is fixed and documented, so
 * that a value written "10 cm" and the number 10 * L / 2.54 written out by
 * hand read as the same double.
 */
#include "amcik/units.h"

#include <string.h>

const char *const amcik_unit_names[AMCIK_UNIT_COUNT] = {"file", "m", "cm", "mm", "in"};

/* D(u): one inch measured in unit u (units.h); unused for FILE. */
static const double divisor[AMCIK_UNIT_COUNT] = {1.0, 0.0254, 2.54, 25.4, 1.0};

const char *amcik_unit_name(amcik_unit u)
{
    return u >= 0 && u < AMCIK_UNIT_COUNT ? amcik_unit_names[u] : "file";
}

int amcik_unit_find(const char *name, size_t n, amcik_unit *u)
{
    for (int i = 0; i < AMCIK_UNIT_COUNT; i++)
        if (strlen(amcik_unit_names[i]) == n && memcmp(amcik_unit_names[i], name, n) == 0) {
            *u = (amcik_unit)i;
            return 1;
        }
    return 0;
}

double amcik_unit_to_file(double v, amcik_unit u, double length_unit)
{
    if (u == AMCIK_UNIT_FILE)
        return v;
    return v * length_unit / divisor[u];
}

double amcik_unit_from_file(double x, amcik_unit u, double length_unit)
{
    if (u == AMCIK_UNIT_FILE)
        return x;
    return x * divisor[u] / length_unit;
}
