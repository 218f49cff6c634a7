/*
 * output.c - a run's outputs as one set, staged and committed together (see
 * output.h for the contract).
 *
 * Staging: a regular file in an O_TMPFILE file of its destination's
 * directory (open(2): "creating a file that is initially invisible, which
 * is then ... linked into the filesystem"), linked in at the commit through
 * /proc/self/fd under a temporary name and renamed onto the destination;
 * where O_TMPFILE or /proc is missing, a mkstemp(3) file beside the
 * destination.  Streams and stdout in an unlinked file of tmpdir, copied at
 * the commit.  Each staged file is written through a stdio cookie stream
 * (fopencookie, glibc and musl) so that the first write error keeps its
 * errno for the message, however late stdio reports it.
 *
 * Signals: every change of a named temporary file (created, renamed,
 * unlinked) happens with the asynchronous signals blocked, so the handler's
 * amcik_outset_cleanup() sees each record either with its name or without.
 */
#define _GNU_SOURCE
#include "amcik/output.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdint.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static int is_dash(const char *path)
{
    return path[0] == '-' && path[1] == '\0';
}

/* Blocks every asynchronous signal (the synchronous ones a fault raises
 * cannot wait) in the calling thread; restore with unblock(). */
static void block(sigset_t *old)
{
    sigset_t all;
    sigfillset(&all);
    sigdelset(&all, SIGSEGV);
    sigdelset(&all, SIGBUS);
    sigdelset(&all, SIGFPE);
    sigdelset(&all, SIGILL);
    sigdelset(&all, SIGTRAP);
    pthread_sigmask(SIG_BLOCK, &all, old);
}

static void unblock(const sigset_t *old)
{
    pthread_sigmask(SIG_SETMASK, old, NULL);
}

/* A signal that ends a run is waiting: the commit must not go ahead. */
static int end_pending(void)
{
    static const int ends[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE};
    sigset_t p;
    if (sigpending(&p) != 0)
        return 0;
    for (size_t i = 0; i < sizeof ends / sizeof ends[0]; i++)
        if (sigismember(&p, ends[i]) == 1)
            return 1;
    return 0;
}

void amcik_outset_init(amcik_outset *set, const char *tmpdir, unsigned flags)
{
    memset(set, 0, sizeof *set);
    for (int i = 0; i < AMCIK_OUTSET_MAX; i++)
        set->out[i].fd = -1;
    snprintf(set->tmpdir, sizeof set->tmpdir, "%s", tmpdir && tmpdir[0] ? tmpdir : "/tmp");
    set->flags = flags;
}

/* What a message calls an output or input path. */
static const char *shown(const char *path)
{
    return is_dash(path) ? "standard output" : path;
}

/* --- identity of paths ----------------------------------------------------- */

static int same_inode(int exists_a, dev_t dev_a, ino_t ino_a, int exists_b, dev_t dev_b,
                      ino_t ino_b)
{
    return exists_a && exists_b && dev_a == dev_b && ino_a == ino_b;
}

/* Two outputs that would write the same file. */
static int same_output(const amcik_output *a, const amcik_output *b)
{
    if (a->kind == AMCIK_OUTPUT_STDOUT && b->kind == AMCIK_OUTPUT_STDOUT)
        return 1;
    if (same_inode(a->exists, a->dev, a->ino, b->exists, b->dev, b->ino))
        return !S_ISCHR(a->mode);
    return a->kind == AMCIK_OUTPUT_FILE && b->kind == AMCIK_OUTPUT_FILE &&
           strcmp(a->dest, b->dest) == 0;
}

/* An output that would overwrite an input (or feed it, for a FIFO). */
static int overwrites(const amcik_output *o, const amcik_input_path *in)
{
    if (in->is_stdin && o->kind == AMCIK_OUTPUT_STDOUT)
        return 0;
    return same_inode(o->exists, o->dev, o->ino, in->exists, in->dev, in->ino) &&
           !S_ISCHR(o->mode);
}

static int refuse_overwrite(const amcik_output *o, const amcik_input_path *in, amcik_error *err)
{
    return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "%s: refusing to write over the input %s '%s'",
                      o->label, in->label, in->path);
}

/* --- inputs ------------------------------------------------------------------ */

int amcik_outset_input(amcik_outset *set, const char *label, const char *path, amcik_error *err)
{
    if (!path)
        return AMCIK_OK;
    if (set->n_in >= AMCIK_OUTSET_MAX)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "more than %d inputs", AMCIK_OUTSET_MAX);
    amcik_input_path *in = &set->in[set->n_in];
    memset(in, 0, sizeof *in);
    snprintf(in->label, sizeof in->label, "%s", label);
    in->is_stdin = is_dash(path);
    struct stat st;
    if ((in->is_stdin ? fstat(STDIN_FILENO, &st) : stat(path, &st)) == 0) {
        in->exists = 1;
        in->dev = st.st_dev;
        in->ino = st.st_ino;
        in->mode = st.st_mode;
    }
    for (int i = 0; i < set->n_in; i++) {
        const amcik_input_path *p = &set->in[i];
        if (in->is_stdin && p->is_stdin)
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "'-' (standard input) is given for both %s and %s; it can be read "
                              "only once", p->label, label);
        if (same_inode(in->exists, in->dev, in->ino, p->exists, p->dev, p->ino) &&
            (S_ISFIFO(in->mode) || S_ISSOCK(in->mode)))
            return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0,
                              "%s '%s' and %s '%s' are the same stream; it can be read only once",
                              p->label, p->path, label, path);
    }
    if (!(in->path = strdup(path)))
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    for (int i = 0; i < set->n_out; i++)
        if (overwrites(&set->out[i], in)) {
            int rc = refuse_overwrite(&set->out[i], in, err);
            free(in->path);
            in->path = NULL;
            return rc;
        }
    set->n_in++;
    return AMCIK_OK;
}

/* --- staging ------------------------------------------------------------------- */

/* The cookie stream's write: all of buf to the staged file, or the first
 * error kept in o->error (and nothing more tried after it). */
static ssize_t staged_write(void *cookie, const char *buf, size_t n)
{
    amcik_output *o = cookie;
    size_t done = 0;
    while (!o->error && done < n) {
        ssize_t w = write(o->fd, buf + done, n - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            o->error = w < 0 ? errno : EIO;
        else
            done += (size_t)w;
    }
    return (ssize_t)done;
}

static int open_stream(amcik_output *o, amcik_error *err)
{
    cookie_io_functions_t io = {NULL, staged_write, NULL, NULL};
    o->fp = fopencookie(o, "w", io);
    if (!o->fp)
        return amcik_fail(err, AMCIK_E_NOMEM, shown(o->path), 0, 0, "out of memory");
    setvbuf(o->fp, NULL, _IOFBF, 1 << 16);
    return AMCIK_OK;
}

/* dest split into its directory (a new string) and its last component. */
static char *dir_of(const char *dest, const char **base)
{
    const char *slash = strrchr(dest, '/');
    *base = slash + 1;
    size_t n = slash == dest ? 1 : (size_t)(slash - dest);
    char *dir = malloc(n + 1);
    if (dir) {
        memcpy(dir, dest, n);
        dir[n] = '\0';
    }
    return dir;
}

/* The absolute destination of a regular-file output: the file itself,
 * symlinks followed, when it exists; else its resolved directory plus its
 * name.  NULL with errno set when that cannot be had. */
static char *resolve(const char *path, int exists)
{
    if (exists)
        return realpath(path, NULL);
    size_t len = strlen(path);
    if (len == 0) {
        errno = ENOENT;
        return NULL;
    }
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    if (!*base || strcmp(base, ".") == 0 || strcmp(base, "..") == 0) {
        errno = EISDIR;
        return NULL;
    }
    char *dir = malloc(len + 2);
    if (!dir)
        return NULL;
    if (!slash)
        strcpy(dir, ".");
    else if (slash == path)
        strcpy(dir, "/");
    else {
        memcpy(dir, path, (size_t)(slash - path));
        dir[slash - path] = '\0';
    }
    char *rdir = realpath(dir, NULL);
    free(dir);
    if (!rdir)
        return NULL;
    size_t rn = strlen(rdir);
    char *dest = malloc(rn + strlen(base) + 2);
    if (dest)
        sprintf(dest, "%s%s%s", rdir, rn > 0 && rdir[rn - 1] == '/' ? "" : "/", base);
    free(rdir);
    return dest;
}

/* A name for a temporary file beside the destination, "DIR/.NAME.XXXXXX"
 * (the name cut so that the whole stays a valid file name). */
static char *temp_name(const char *dest)
{
    const char *base;
    char *dir = dir_of(dest, &base);
    if (!dir)
        return NULL;
    size_t n = strlen(dir) + strlen(base) + 16;
    char *t = malloc(n);
    if (t)
        snprintf(t, n, "%s%s.%.200s.XXXXXX", dir, strcmp(dir, "/") == 0 ? "" : "/", base);
    free(dir);
    return t;
}

/* The permission bits a plain create gives: 0666 less the umask. */
static mode_t create_mode(void)
{
    mode_t mask = umask(0);
    umask(mask);
    return 0666 & ~mask;
}

/* Stages under a visible name (mkstemp): the fallback. */
static int stage_named(amcik_output *o)
{
    char *t = temp_name(o->dest);
    if (!t)
        return ENOMEM;
    sigset_t old;
    block(&old);
    int fd = mkstemp(t);
    int e = errno;
    if (fd >= 0) {
        o->tmp = t;
        o->fd = fd;
        o->named = 1;
    }
    unblock(&old);
    if (fd < 0) {
        free(t);
        return e;
    }
    fcntl(fd, F_SETFD, FD_CLOEXEC);
    return 0;
}

/* Stages a regular-file output; 0 or an errno. */
static int stage_file(const amcik_outset *set, amcik_output *o)
{
#ifdef O_TMPFILE
    if (!(set->flags & AMCIK_OUTSET_NAMED_TEMPS) && access("/proc/self/fd", X_OK) == 0) {
        const char *base;
        char *dir = dir_of(o->dest, &base);
        if (!dir)
            return ENOMEM;
        o->fd = open(dir, O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
        int e = errno;
        free(dir);
        if (o->fd < 0 && e != EOPNOTSUPP && e != EISDIR && e != EINVAL)
            return e;
    }
#else
    (void)set;
#endif
    if (o->fd < 0) {
        int e = stage_named(o);
        if (e)
            return e;
        if (!o->exists)
            fchmod(o->fd, create_mode());
    }
    /* A replaced file keeps its permissions. */
    if (o->exists)
        fchmod(o->fd, o->mode & 07777);
    return 0;
}

/* Stages a stream or stdout in an unlinked file of tmpdir; 0 or an errno. */
static int stage_stream(const amcik_outset *set, amcik_output *o)
{
#ifdef O_TMPFILE
    if ((o->fd = open(set->tmpdir, O_TMPFILE | O_RDWR | O_CLOEXEC, 0600)) >= 0)
        return 0;
    if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL)
        return errno;
#endif
    size_t n = strlen(set->tmpdir) + 16;
    char *t = malloc(n);
    if (!t)
        return ENOMEM;
    snprintf(t, n, "%s/.amcik.XXXXXX", set->tmpdir);
    sigset_t old;
    block(&old);
    o->fd = mkstemp(t);
    int e = errno;
    if (o->fd >= 0)
        unlink(t);
    unblock(&old);
    free(t);
    if (o->fd < 0)
        return e;
    fcntl(o->fd, F_SETFD, FD_CLOEXEC);
    return 0;
}

static void release_output(amcik_output *o)
{
    if (o->fp)
        fclose(o->fp);
    if (o->named) {
        sigset_t old;
        block(&old);
        unlink(o->tmp);
        o->named = 0;
        unblock(&old);
    }
    if (o->fd >= 0)
        close(o->fd);
    free(o->path);
    free(o->dest);
    free(o->tmp);
    memset(o, 0, sizeof *o);
    o->fd = -1;
}

/* Where the destination stands: kind, identity, and whether it may be
 * written at all.  0 or an errno (with *what the verb of the message). */
static int examine(amcik_output *o, const char **what)
{
    struct stat st;
    *what = "cannot create output";
    if (is_dash(o->path)) {
        o->kind = AMCIK_OUTPUT_STDOUT;
        if (fstat(STDOUT_FILENO, &st) == 0) {
            o->exists = 1;
            o->dev = st.st_dev;
            o->ino = st.st_ino;
            o->mode = st.st_mode;
        }
        return 0;
    }
    if (stat(o->path, &st) == 0) {
        o->exists = 1;
        o->dev = st.st_dev;
        o->ino = st.st_ino;
        o->mode = st.st_mode;
        if (S_ISDIR(st.st_mode))
            return EISDIR;
        if (!S_ISREG(st.st_mode)) {
            o->kind = AMCIK_OUTPUT_STREAM;
            *what = "cannot open output";
            return access(o->path, W_OK) == 0 ? 0 : errno;
        }
        if (access(o->path, W_OK) != 0)
            return errno;
    } else if (errno != ENOENT) {
        return errno;
    }
    o->kind = AMCIK_OUTPUT_FILE;
    if (!(o->dest = resolve(o->path, o->exists)))
        return errno ? errno : ENOMEM;
    return 0;
}

int amcik_outset_add(amcik_outset *set, const char *label, const char *path, FILE **fp,
                     amcik_error *err)
{
    *fp = NULL;
    if (!path)
        return AMCIK_OK;
    if (set->n_out >= AMCIK_OUTSET_MAX)
        return amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "more than %d outputs", AMCIK_OUTSET_MAX);
    amcik_output *o = &set->out[set->n_out];
    snprintf(o->label, sizeof o->label, "%s", label);
    if (!(o->path = strdup(path)))
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    const char *what;
    int e = examine(o, &what);
    int rc = AMCIK_OK;
    if (e) {
        rc = amcik_fail(err, AMCIK_E_IO, shown(path), 0, 0, "%s: %s", what, strerror(e));
        goto fail;
    }
    for (int i = 0; i < set->n_out; i++) {
        const amcik_output *p = &set->out[i];
        if (!same_output(p, o))
            continue;
        if (strcmp(p->path, path) == 0)
            rc = amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "'%s'%s is given for both %s and %s", path,
                            is_dash(path) ? " (standard output)" : "", p->label, label);
        else
            rc = amcik_fail(err, AMCIK_E_ARG, NULL, 0, 0, "%s '%s' and %s '%s' are the same file",
                            p->label, p->path, label, path);
        goto fail;
    }
    for (int i = 0; i < set->n_in; i++)
        if (overwrites(o, &set->in[i])) {
            rc = refuse_overwrite(o, &set->in[i], err);
            goto fail;
        }
    e = o->kind == AMCIK_OUTPUT_FILE ? stage_file(set, o) : stage_stream(set, o);
    if (e) {
        if (o->kind == AMCIK_OUTPUT_FILE)
            rc = amcik_fail(err, AMCIK_E_IO, shown(path), 0, 0, "cannot create output: %s",
                            strerror(e));
        else
            rc = amcik_fail(err, AMCIK_E_IO, shown(path), 0, 0,
                            "cannot stage output in %s: %s", set->tmpdir, strerror(e));
        goto fail;
    }
    if ((rc = open_stream(o, err)) != AMCIK_OK)
        goto fail;
    set->n_out++;
    *fp = o->fp;
    return AMCIK_OK;
fail:
    release_output(o);
    return rc;
}

/* --- commit ---------------------------------------------------------------- */

static int write_error(const amcik_outset *set, const amcik_output *o, int e, amcik_error *err)
{
    int staged_away = o->kind != AMCIK_OUTPUT_FILE;
    return amcik_fail(err, AMCIK_E_IO, shown(o->path), 0, 0, "write error: %s%s%s%s", strerror(e),
                      staged_away ? " (staging in " : "", staged_away ? set->tmpdir : "",
                      staged_away ? ")" : "");
}

int amcik_outset_check(amcik_outset *set, amcik_error *err)
{
    for (int i = 0; i < set->n_out; i++) {
        amcik_output *o = &set->out[i];
        if (fflush(o->fp) != 0 && !o->error)
            o->error = errno ? errno : EIO;
        if (!o->error && ferror(o->fp))
            o->error = EIO;
        if (o->error)
            return write_error(set, o, o->error, err);
    }
    return AMCIK_OK;
}

/* Writes all of buf to fd; 0 or an errno. */
static int write_all(int fd, const char *buf, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, buf, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return w < 0 ? errno : EIO;
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

/* Copies a staged stream to its destination. */
static int deliver(amcik_outset *set, amcik_output *o, amcik_error *err)
{
    int to = STDOUT_FILENO;
    if (o->kind == AMCIK_OUTPUT_STDOUT)
        fflush(stdout);
    else if ((to = open(o->path, O_WRONLY | O_NOCTTY | O_CLOEXEC)) < 0)
        return amcik_fail(err, AMCIK_E_IO, shown(o->path), 0, 0, "cannot open output: %s",
                          strerror(errno));
    char buf[1 << 16];
    off_t at = 0;
    int e = 0;
    for (;;) {
        ssize_t r = pread(o->fd, buf, sizeof buf, at);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0) {
            e = errno;
            break;
        }
        if (r == 0)
            break;
        at += r;
        if ((e = write_all(to, buf, (size_t)r)) != 0)
            break;
    }
    if (to != STDOUT_FILENO && close(to) != 0 && !e)
        e = errno;
    if (e == EPIPE)
        set->broken_pipe = 1;
    return e ? amcik_fail(err, AMCIK_E_IO, shown(o->path), 0, 0, "write error: %s", strerror(e))
             : AMCIK_OK;
}

#ifdef O_TMPFILE
/* Gives an O_TMPFILE file a temporary name beside its destination; 0 or an
 * errno.  Called with signals blocked. */
static int link_staged(amcik_output *o)
{
    char proc[64];
    snprintf(proc, sizeof proc, "/proc/self/fd/%d", o->fd);
    char *t = temp_name(o->dest);
    if (!t)
        return ENOMEM;
    size_t n = strlen(t);
    unsigned long seed = (unsigned long)getpid() * 2654435761u ^ (unsigned long)time(NULL) ^
                         (unsigned long)(uintptr_t)o;
    static const char letters[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    for (int attempt = 0; attempt < 100; attempt++) {
        for (int k = 0; k < 6; k++) {
            seed = seed * 6364136223846793005u + 1442695040888963407u;
            t[n - 6 + k] = letters[(seed >> 33) % (sizeof letters - 1)];
        }
        if (linkat(AT_FDCWD, proc, AT_FDCWD, t, AT_SYMLINK_FOLLOW) == 0) {
            o->tmp = t;
            o->named = 1;
            return 0;
        }
        if (errno != EEXIST)
            break;
    }
    int e = errno;
    free(t);
    return e;
}
#endif

int amcik_outset_commit(amcik_outset *set, amcik_error *err)
{
    int rc = amcik_outset_check(set, err);
    for (int i = 0; i < set->n_out && rc == AMCIK_OK; i++)
        if (set->out[i].kind != AMCIK_OUTPUT_FILE)
            rc = deliver(set, &set->out[i], err);
    if (rc != AMCIK_OK) {
        amcik_outset_abort(set);
        return rc;
    }
    sigset_t old;
    block(&old);
    if (end_pending())
        rc = amcik_fail(err, AMCIK_E_IO, NULL, 0, 0, "interrupted by a signal");
    for (int i = 0; i < set->n_out && rc == AMCIK_OK; i++) {
        amcik_output *o = &set->out[i];
        if (o->kind != AMCIK_OUTPUT_FILE || o->named)
            continue;
#ifdef O_TMPFILE
        int e = link_staged(o);
#else
        int e = EINVAL;
#endif
        if (e)
            rc = amcik_fail(err, AMCIK_E_IO, shown(o->path), 0, 0, "cannot create output: %s",
                            strerror(e));
    }
    for (int i = 0; i < set->n_out && rc == AMCIK_OK; i++) {
        amcik_output *o = &set->out[i];
        if (o->kind != AMCIK_OUTPUT_FILE)
            continue;
        if (rename(o->tmp, o->dest) != 0)
            rc = amcik_fail(err, AMCIK_E_IO, shown(o->path), 0, 0, "cannot create output: %s",
                            strerror(errno));
        else
            o->named = 0;
    }
    amcik_outset_abort(set);
    unblock(&old);
    return rc;
}

void amcik_outset_abort(amcik_outset *set)
{
    for (int i = 0; i < AMCIK_OUTSET_MAX; i++)
        if (set->out[i].path)
            release_output(&set->out[i]);
    for (int i = 0; i < set->n_in; i++) {
        free(set->in[i].path);
        set->in[i].path = NULL;
    }
    set->n_out = 0;
    set->n_in = 0;
}

void amcik_outset_cleanup(const amcik_outset *set)
{
    for (int i = 0; i < AMCIK_OUTSET_MAX; i++)
        if (set->out[i].named)
            unlink(set->out[i].tmp);
}
