/*
 * pool.c - the worker threads of a run (pool.h).
 *
 * A job is its function, its context and n indices.  The caller runs index
 * 0; the others are claimed, one at a time and under the lock, by whichever
 * thread gets to them first: a worker woken for the job, or the caller once
 * its own index is done.  So a worker that wakes late (an idle virtual CPU
 * woken 0.2-2 ms after it is signalled, on this machine) delays nothing:
 * the caller runs what it has not claimed, waits only for the indices
 * workers are inside, and closes the job, after which a worker waking for
 * it finds nothing to claim and never touches its context.  The lock orders
 * the job's set-up before every call and every call's writes before the
 * caller goes on.  Stopping wakes every worker with `stop` set.
 */
#define _GNU_SOURCE
#include "amcik/pool.h"

#include <pthread.h>
#include <stdlib.h>

struct amcik_pool {
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    /* The job, under the lock: indices next .. n - 1 are unclaimed, and
     * `running` of the claimed ones are still inside fn on a worker. */
    amcik_pool_fn fn;
    void *ctx;
    int next, n, running;
    int stop;              /* set by the caller under the lock */
    unsigned long jobs;    /* handed to the workers; the caller's */
    int size;              /* the caller and the workers started */
    pthread_t *threads;
};

static void *work(void *arg)
{
    amcik_pool *p = arg;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->stop && p->next >= p->n)
            pthread_cond_wait(&p->wake, &p->lock);
        if (p->stop)
            break;
        int i = p->next++;
        amcik_pool_fn fn = p->fn;
        void *ctx = p->ctx;
        p->running++;
        pthread_mutex_unlock(&p->lock);
        fn(ctx, i);
        pthread_mutex_lock(&p->lock);
        if (--p->running == 0)
            pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

int amcik_pool_new(amcik_pool **pool, int threads, amcik_error *err)
{
    *pool = NULL;
    amcik_pool *p = calloc(1, sizeof *p);
    int want = threads > 1 ? threads - 1 : 0;
    if (!p || !(p->threads = calloc((size_t)(want > 0 ? want : 1), sizeof *p->threads))) {
        free(p);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->done, NULL);
    p->size = 1;
    for (int k = 0; k < want && pthread_create(&p->threads[k], NULL, work, p) == 0; k++)
        p->size++;
    *pool = p;
    return AMCIK_OK;
}

void amcik_pool_stop(amcik_pool *p)
{
    if (!p || p->stop)
        return;
    pthread_mutex_lock(&p->lock);
    p->stop = 1;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
}

void amcik_pool_free(amcik_pool *p)
{
    if (!p)
        return;
    amcik_pool_stop(p);
    for (int k = 0; k < p->size - 1; k++)
        pthread_join(p->threads[k], NULL);
    pthread_cond_destroy(&p->done);
    pthread_cond_destroy(&p->wake);
    pthread_mutex_destroy(&p->lock);
    free(p->threads);
    free(p);
}

unsigned long amcik_pool_jobs(const amcik_pool *p)
{
    return p ? p->jobs : 0;
}

int amcik_pool_size(const amcik_pool *p)
{
    return p && !p->stop ? p->size : 1;   /* stop: written by the caller alone */
}

void amcik_pool_run(amcik_pool *p, int n, amcik_pool_fn fn, void *ctx)
{
    int size = amcik_pool_size(p);
    n = n < 1 ? 1 : n > size ? size : n;
    if (n == 1) {
        fn(ctx, 0);
        return;
    }
    pthread_mutex_lock(&p->lock);
    p->fn = fn;
    p->ctx = ctx;
    p->next = 1;
    p->n = n;
    p->jobs++;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    fn(ctx, 0);
    pthread_mutex_lock(&p->lock);
    while (p->next < p->n) {   /* what no worker has claimed yet */
        int i = p->next++;
        pthread_mutex_unlock(&p->lock);
        fn(ctx, i);
        pthread_mutex_lock(&p->lock);
    }
    while (p->running > 0)
        pthread_cond_wait(&p->done, &p->lock);
    p->n = 0;   /* closed: a worker waking for it claims nothing */
    pthread_mutex_unlock(&p->lock);
}
