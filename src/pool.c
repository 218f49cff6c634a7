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
 *
 * Where a worker runs (start_elsewhere()): the kernel wakes a sleeping
 * thread on the CPU it last ran on or on its waker's, and on this machine
 * (no shared cache described to the guest, so it looks no further) a new
 * worker last ran on the caller's: it starts there and goes to sleep at
 * once.  Its first job then woke it onto the caller's CPU while the other
 * stayed idle: in 9 of 10 traced index reads of acrobatics every part ran
 * on one CPU (2.9-3.3 ms, against 1.8 ms in the tenth), in 5 of them the
 * woken worker taking the CPU from the caller, in 4 never running before
 * the caller had read every part.  So each worker, as it starts, moves
 * itself to the next CPU the process may use after the one the pool was
 * made on, then gives itself back all of them: it is started elsewhere,
 * not pinned.  The next sixteen reads (ten of them with a first form,
 * the caller moving each worker) ran on both CPUs, in 2.2-2.9 ms; a
 * worker whose virtual CPU the host runs late still leaves the caller
 * most parts, as in 5 of 16 reads after those.
 */
#define _GNU_SOURCE
#include "amcik/pool.h"

#include <pthread.h>
#include <sched.h>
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
    int cpu;               /* the caller's, then the last worker's; under the lock */
    pthread_t *threads;
};

/* The calling worker moved to the CPU after p->cpu among those it may use,
 * and let run on all of them again (above).  With one CPU, or when the
 * masks cannot be read or set, it stays where it is. */
static void start_elsewhere(amcik_pool *p)
{
    cpu_set_t all, one;
    if (sched_getaffinity(0, sizeof all, &all) != 0 || CPU_COUNT(&all) < 2)
        return;
    pthread_mutex_lock(&p->lock);
    int c = p->cpu;
    do
        c = (c + 1) % CPU_SETSIZE;
    while (!CPU_ISSET(c, &all));
    p->cpu = c;
    pthread_mutex_unlock(&p->lock);
    CPU_ZERO(&one);
    CPU_SET(c, &one);
    if (sched_setaffinity(0, sizeof one, &one) == 0)
        sched_setaffinity(0, sizeof all, &all);
}

static void *work(void *arg)
{
    amcik_pool *p = arg;
    start_elsewhere(p);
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
    p->cpu = sched_getcpu();   /* -1 if unknown: the workers start from CPU 0 */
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
