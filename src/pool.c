/*
 * pool.c - the worker threads of a run (pool.h).
 *
 * A job is handed out by bumping a generation counter under the lock and
 * waking every worker; a worker runs it once it sees the counter move past
 * the last job it ran.  `pending` counts the workers still inside the job,
 * and the caller, its own share done, sleeps on `done` until it is zero.
 * The lock orders every write of the job before its calls and every write
 * of the calls before the caller goes on.  Stopping is a job like the
 * others, with `stop` set.
 */
#define _GNU_SOURCE
#include "amcik/pool.h"

#include <pthread.h>
#include <stdlib.h>

typedef struct pool_worker {
    struct amcik_pool *pool;
    int index;
    pthread_t thread;
} pool_worker;

struct amcik_pool {
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    unsigned long gen;   /* jobs handed out; written under the lock, as the rest */
    int pending;         /* workers not yet done with the job */
    int stop;
    amcik_pool_fn fn;
    void *ctx;
    int n, size;
    pool_worker *workers;
};

static unsigned long next_job(amcik_pool *p, unsigned long seen)
{
    pthread_mutex_lock(&p->lock);
    unsigned long g;
    while ((g = p->gen) == seen)
        pthread_cond_wait(&p->wake, &p->lock);
    pthread_mutex_unlock(&p->lock);
    return g;
}

static void *work(void *arg)
{
    pool_worker *w = arg;
    amcik_pool *p = w->pool;
    unsigned long seen = 0;
    for (;;) {
        seen = next_job(p, seen);
        if (p->stop)
            return NULL;
        if (w->index < p->n)
            p->fn(p->ctx, w->index);
        pthread_mutex_lock(&p->lock);
        if (--p->pending == 0)
            pthread_cond_signal(&p->done);
        pthread_mutex_unlock(&p->lock);
    }
}

/* Hands the stored job to every worker. */
static void hand_out(amcik_pool *p)
{
    pthread_mutex_lock(&p->lock);
    p->pending = p->size - 1;
    p->gen++;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
}

static void wait_workers(amcik_pool *p)
{
    pthread_mutex_lock(&p->lock);
    while (p->pending != 0)
        pthread_cond_wait(&p->done, &p->lock);
    pthread_mutex_unlock(&p->lock);
}

int amcik_pool_new(amcik_pool **pool, int threads, amcik_error *err)
{
    *pool = NULL;
    amcik_pool *p = calloc(1, sizeof *p);
    int want = threads > 1 ? threads - 1 : 0;
    if (!p || !(p->workers = calloc((size_t)(want > 0 ? want : 1), sizeof *p->workers))) {
        free(p);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->done, NULL);
    p->size = 1;
    for (int k = 0; k < want; k++) {
        pool_worker *w = &p->workers[k];
        w->pool = p;
        w->index = k + 1;
        if (pthread_create(&w->thread, NULL, work, w) != 0)
            break;
        p->size++;
    }
    *pool = p;
    return AMCIK_OK;
}

void amcik_pool_free(amcik_pool *p)
{
    if (!p)
        return;
    p->stop = 1;
    hand_out(p);
    for (int k = 0; k < p->size - 1; k++)
        pthread_join(p->workers[k].thread, NULL);
    pthread_cond_destroy(&p->done);
    pthread_cond_destroy(&p->wake);
    pthread_mutex_destroy(&p->lock);
    free(p->workers);
    free(p);
}

unsigned long amcik_pool_jobs(const amcik_pool *p)
{
    return p ? p->gen : 0;   /* written by the caller alone */
}

int amcik_pool_size(const amcik_pool *p)
{
    return p ? p->size : 1;
}

void amcik_pool_run(amcik_pool *p, int n, amcik_pool_fn fn, void *ctx)
{
    int size = amcik_pool_size(p);
    n = n < 1 ? 1 : n > size ? size : n;
    if (n == 1) {
        fn(ctx, 0);
        return;
    }
    p->fn = fn;
    p->ctx = ctx;
    p->n = n;
    hand_out(p);
    fn(ctx, 0);
    wait_workers(p);
}
