/*
 * pool.h - the worker threads of a run, started once and reused.
 *
 * A run that reads a clip on two threads and then solves it on them asks
 * for threads twice within a few milliseconds, and the whole-clip solve
 * once per pass.  A thread made for a job starts late here (on this
 * virtual machine 0.2-2 ms after pthread_create(), an idle virtual CPU
 * woken), so the command line makes the pool as a run starts, before it
 * reads its inputs, and that start is paid while the first thread reads.
 * Each worker starts on another CPU than the caller's, unpinned (pool.c
 * says why).  Between jobs the workers sleep on a condition variable.
 * Spinning instead (a PAUSE loop of 0.2 to 5 ms before sleeping, as OpenMP
 * runtimes wait) was measured twice and never paid.  Before the workers
 * were started elsewhere, 3 ms of it made the run slower (two-thread solve
 * of acrobatics 47.2 ms against 43.9 ms with sleeping workers, 30 rounds
 * in turn: a worker spinning on the caller's CPU takes it from the
 * caller); since then it gains nothing (43.7 ms either way).
 *
 * A job is one function called once for each index 0 .. n - 1, index 0 on
 * the calling thread, the others on whichever thread claims them first: a
 * worker, or the caller once its own index is done (a worker that wakes
 * late then finds them taken).  Indices may therefore run at the same time
 * or one after the other, in any order and on any thread: a job shares out
 * its work through its own state and never waits for another index.
 * amcik_pool_run() returns when every index has run.  A pool runs one job
 * at a time and is used from one thread (the run's).
 */
#ifndef AMCIK_POOL_H
#define AMCIK_POOL_H

#include "amcik/error.h"

typedef struct amcik_pool amcik_pool;

typedef void (*amcik_pool_fn)(void *ctx, int worker);

/* A pool of `threads` (>= 1; the caller is one of them, so threads - 1 are
 * started).  When a thread cannot be started the pool has fewer
 * (amcik_pool_size()); that is not an error.  Returns AMCIK_OK or
 * AMCIK_E_NOMEM (into err). */
int amcik_pool_new(amcik_pool **pool, int threads, amcik_error *err);
void amcik_pool_free(amcik_pool *pool);   /* accepts NULL; stops and joins the workers */

/* No more jobs: the workers leave as soon as they wake, so that
 * amcik_pool_free() finds them gone instead of waking them then (a run
 * stops its pool when its solving is done, before it writes).  A job run
 * after this runs on the caller alone. */
void amcik_pool_stop(amcik_pool *pool);   /* accepts NULL */

/* The threads a job may have: the workers started and the caller (1 once
 * the pool is stopped). */
int amcik_pool_size(const amcik_pool *pool);

/* The jobs amcik_pool_run() has handed to the workers (not those it ran
 * on the caller alone): what a test reads to see that a pool was used. */
unsigned long amcik_pool_jobs(const amcik_pool *pool);

/* fn(ctx, w) for w = 0 .. n - 1 (above), w = 0 on this thread; n is
 * clamped to 1 .. amcik_pool_size(pool).  pool may be NULL: then fn(ctx, 0)
 * alone.  Every write a call made is seen by the caller on return. */
void amcik_pool_run(amcik_pool *pool, int n, amcik_pool_fn fn, void *ctx);

#endif
