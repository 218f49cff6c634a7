/*
 * json.h - a strict JSON reader (RFC 8259) into a small tree, for the
 * summary document of `amcik solve --summary` that the report shows as a
 * table.  Strict: no comments, no trailing commas, no NaN, no duplicate
 * keys in one object, nothing but white space after the value, nesting at
 * most AMCIK_JSON_DEPTH deep; every problem is AMCIK_E_DATA at FILE:LINE:COL.
 * Numbers keep the text they were written with (the report shows that
 * text, the value as written) besides their double.
 *
 * Ownership: a tree owns its strings and children; amcik_json_release()
 * frees them.
 */
#ifndef AMCIK_JSON_H
#define AMCIK_JSON_H

#include <stddef.h>
#include "amcik/error.h"

#define AMCIK_JSON_DEPTH 64

typedef enum amcik_json_type {
    AMCIK_JSON_NULL, AMCIK_JSON_FALSE, AMCIK_JSON_TRUE, AMCIK_JSON_NUMBER, AMCIK_JSON_STRING,
    AMCIK_JSON_ARRAY, AMCIK_JSON_OBJECT
} amcik_json_type;

typedef struct amcik_json {
    amcik_json_type type;
    double number;
    char *text;                 /* STRING: the decoded UTF-8; NUMBER: as written */
    int n;                      /* ARRAY, OBJECT: children */
    char **keys;                /* OBJECT: n keys, decoded */
    struct amcik_json *items;   /* n children */
} amcik_json;

void amcik_json_init(amcik_json *j);
void amcik_json_release(amcik_json *j);   /* accepts NULL */

/* Parses len bytes; j is initialised by the call and released on failure. */
int amcik_json_parse(amcik_json *j, const char *text, size_t len, const char *path,
                     amcik_error *err);
int amcik_json_load(amcik_json *j, const char *path, amcik_error *err);

/* The member called key of an object, or NULL. */
const amcik_json *amcik_json_get(const amcik_json *obj, const char *key);

#endif
