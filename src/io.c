/*
 * io.c - whole-file input (see io.h).
 */
#include "amcik/io.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int is_stdio(const char *path)
{
    return path[0] == '-' && path[1] == '\0';
}

int amcik_read_file(const char *path, char **data, size_t *len, amcik_error *err)
{
    FILE *fp = is_stdio(path) ? stdin : fopen(path, "rb");
    *data = NULL;
    *len = 0;
    if (!fp)
        return amcik_fail(err, AMCIK_E_IO, path, 0, 0, "cannot open: %s", strerror(errno));
    size_t cap = 1 << 16, n = 0;
    struct stat st;
    if (fp != stdin && fstat(fileno(fp), &st) == 0 && S_ISREG(st.st_mode))
        cap = (size_t)st.st_size + 2;   /* room to see end of file without growing */
    char *buf = malloc(cap);
    if (!buf)
        goto nomem;
    for (;;) {
        if (n + 1 >= cap) {
            size_t ncap = cap * 2;
            char *nb = realloc(buf, ncap);
            if (!nb)
                goto nomem;
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, fp);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(fp)) {
        int e = errno;
        free(buf);
        if (fp != stdin)
            fclose(fp);
        return amcik_fail(err, AMCIK_E_IO, path, 0, 0, "read error: %s", strerror(e));
    }
    if (fp != stdin)
        fclose(fp);
    buf[n] = '\0';
    *data = buf;
    *len = n;
    return AMCIK_OK;
nomem:
    free(buf);
    if (fp != stdin)
        fclose(fp);
    return amcik_fail(err, AMCIK_E_NOMEM, path, 0, 0, "out of memory reading the file");
}
