/*
 * io.c - whole-file input (see io.h).
 */
#include "amcik/io.h"
#include "amcik/bigmem.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int is_stdio(const char *path)
{
    return path[0] == '-' && path[1] == '\0';
}

/* What compressed files and archives start with: saying what such a file
 * is beats "unexpected NUL byte" at some column of its first line. */
static const struct magic {
    const char *bytes;
    size_t n;
    const char *what, *tool;
} magics[] = {
    {"\x1f\x8b", 2, "gzip-compressed", "gunzip -c"},
    {"BZh", 3, "bzip2-compressed", "bunzip2 -c"},
    {"\xfd" "7zXZ", 5, "xz-compressed", "unxz -c"},
    {"\x28\xb5\x2f\xfd", 4, "zstd-compressed", "unzstd -c"},
    {"PK\x03\x04", 4, "like a zip archive", "unzip -p"},
};

static int binary_start(const char *path, const char *buf, size_t n, amcik_error *err)
{
    for (size_t i = 0; i < sizeof magics / sizeof magics[0]; i++)
        if (n >= magics[i].n && memcmp(buf, magics[i].bytes, magics[i].n) == 0)
            return amcik_fail(err, AMCIK_E_DATA, path, 0, 0,
                              "looks %s, not text (decompress it first: %s %s | amcik ... -)",
                              magics[i].what, magics[i].tool, path);
    return AMCIK_OK;
}

/* The first NUL byte, at z, as an error at its line and column. */
static int nul_byte(const char *path, const char *buf, const char *z, amcik_error *err)
{
    long line = 1;
    const char *bol = buf;
    for (const char *p = buf; (p = memchr(p, '\n', (size_t)(z - p))) != NULL; p++) {
        line++;
        bol = p + 1;
    }
    return amcik_fail(err, AMCIK_E_DATA, path, line, (long)(z - bol) + 1,
                      "unexpected NUL byte: not a text file");
}

static int too_big(const char *path, size_t max, amcik_error *err)
{
    return amcik_fail(err, AMCIK_E_DATA, path, 0, 0, "input is larger than %zu bytes (the most amcik reads)",
                      max);
}

int amcik_read_file(const char *path, char **data, size_t *len, amcik_error *err)
{
    return amcik_read_file_max(path, AMCIK_READ_MAX, data, len, err);
}

/* Reads path into a buffer of malloc() (*map stays 0) or, for a regular
 * file of at least AMCIK_BIG_MIN bytes when big is set, of amcik_big_alloc()
 * (*map its size): a large clip is then faulted in a few huge pages instead
 * of a page at a time.  A file that grows while it is read moves to
 * malloc() memory. */
static int read_file(const char *path, size_t max, int big, char **data, size_t *len, size_t *map,
                     amcik_error *err);

int amcik_read_file_max(const char *path, size_t max, char **data, size_t *len, amcik_error *err)
{
    size_t map;
    return read_file(path, max, 0, data, len, &map, err);
}

int amcik_read_file_big(const char *path, char **data, size_t *len, size_t *map, amcik_error *err)
{
    return read_file(path, AMCIK_READ_MAX, 1, data, len, map, err);
}

void amcik_read_free(char *data, size_t map)
{
    if (map)
        amcik_big_free(data, map);
    else
        free(data);
}

static int read_file(const char *path, size_t max, int big, char **data, size_t *len, size_t *map,
                     amcik_error *err)
{
    FILE *fp = is_stdio(path) ? stdin : fopen(path, "rb");
    *data = NULL;
    *len = 0;
    *map = 0;
    if (!fp)
        return amcik_fail(err, AMCIK_E_IO, path, 0, 0, "cannot open: %s", strerror(errno));
    size_t cap = 1 << 16, n = 0, bigcap = 0;
    char *buf = NULL;
    int rc = AMCIK_OK;
    struct stat st;
    if (fp != stdin && fstat(fileno(fp), &st) == 0 && S_ISREG(st.st_mode)) {
        if ((uintmax_t)st.st_size > max) {
            rc = too_big(path, max, err);
            goto done;
        }
        cap = (size_t)st.st_size + 2;   /* room to see end of file without growing */
    }
    if (cap > max + 2)
        cap = max + 2;
    bigcap = big && cap >= AMCIK_BIG_MIN ? cap : 0;
    if (!(buf = bigcap ? amcik_big_alloc(bigcap) : malloc(cap)))
        goto nomem;
    for (;;) {
        if (n + 1 >= cap) {
            size_t ncap = cap > max / 2 ? max + 2 : cap * 2;
            char *nb = bigcap ? malloc(ncap) : realloc(buf, ncap);
            if (!nb)
                goto nomem;
            if (bigcap) {
                memcpy(nb, buf, n);
                amcik_big_free(buf, bigcap);
                bigcap = 0;
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, fp);
        const char *z = memchr(buf + n, '\0', got);
        int at_start = n < 8;
        n += got;
        /* Checked as the bytes come, so that /dev/zero, /dev/urandom or a
         * compressed stream stops at its first block. */
        if ((at_start && (rc = binary_start(path, buf, n, err))) ||
            (z && (rc = nul_byte(path, buf, z, err))))
            goto done;
        if (n > max) {
            rc = too_big(path, max, err);
            goto done;
        }
        if (got == 0)
            break;
    }
    if (ferror(fp)) {
        rc = amcik_fail(err, AMCIK_E_IO, path, 0, 0, "read error: %s", strerror(errno));
        goto done;
    }
    buf[n] = '\0';
    *data = buf;
    *len = n;
    *map = bigcap;
    buf = NULL;
    goto done;
nomem:
    rc = amcik_fail(err, AMCIK_E_NOMEM, path, 0, 0, "out of memory reading the file");
done:
    amcik_read_free(buf, bigcap);
    if (fp != stdin)
        fclose(fp);
    return rc;
}
