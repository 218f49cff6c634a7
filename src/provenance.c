/*
 * provenance.c - the names written files give their inputs
 * (provenance.h).  Nothing here reads or writes a file: realpath() and
 * getcwd() only look the path up.
 */
/* realpath() is an XSI function: glibc declares it under _XOPEN_SOURCE. */
#define _XOPEN_SOURCE 700
#include "amcik/provenance.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

const char *const amcik_provenance_names[3] = {"name", "full", "none"};

/* The last component of path ("a/b/" names "b"). */
static void base_name(char *buf, size_t size, const char *path)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/')
        n--;
    size_t start = n;
    while (start > 0 && path[start - 1] != '/')
        start--;
    snprintf(buf, size, "%.*s", (int)(n - start), path + start);
}

static void full_name(char *buf, size_t size, const char *path)
{
    char *real = realpath(path, NULL);
    if (real) {
        snprintf(buf, size, "%s", real);
        free(real);
        return;
    }
    char cwd[PATH_MAX];
    if (path[0] != '/' && getcwd(cwd, sizeof cwd))
        snprintf(buf, size, "%s/%s", strcmp(cwd, "/") == 0 ? "" : cwd, path);
    else
        snprintf(buf, size, "%s", path);
}

void amcik_provenance_name(char *buf, size_t size, const char *path, amcik_provenance mode)
{
    if (size == 0)
        return;
    buf[0] = '\0';
    if (!path || mode == AMCIK_PROVENANCE_NONE)
        return;
    if (strcmp(path, "-") == 0)
        snprintf(buf, size, "-");
    else if (mode == AMCIK_PROVENANCE_FULL)
        full_name(buf, size, path);
    else
        base_name(buf, size, path);
}
