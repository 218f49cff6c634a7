/*
 * test_pool.c - the run's worker threads (pool.h): every index of a job
 * called once, on a worker at the same time as the caller's or on the
 * caller after its own, the job's writes seen by the caller, n clamped to
 * the pool, a NULL pool, a pool of one and a stopped pool running the job
 * on the caller alone, a thousand jobs in a row on one pool, and workers
 * left free to run on every CPU the caller may use.
 */
#define _GNU_SOURCE
#include "helpers.h"
#include "amcik/pool.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>

#define MAX_WORKERS 8   /* the last counts indices out of range */

typedef struct calls {
    int count[MAX_WORKERS];
    long value[MAX_WORKERS];
    long job;
} calls;

static void count_call(void *ctx, int worker)
{
    calls *c = ctx;   /* no cmocka assertion here: this may be a worker's thread */
    if (worker < 0 || worker >= MAX_WORKERS)
        worker = MAX_WORKERS - 1;
    c->count[worker]++;
    c->value[worker] = c->job * 100 + worker;
}

static amcik_pool *new_pool(int threads)
{
    amcik_pool *pool;
    amcik_error err;
    assert_int_equal(amcik_pool_new(&pool, threads, &err), AMCIK_OK);
    return pool;
}

/* The calls of one job of n indices of count_call. */
static calls run_counted(amcik_pool *pool, int n, long job)
{
    calls c;
    memset(&c, 0, sizeof c);
    c.job = job;
    amcik_pool_run(pool, n, count_call, &c);
    return c;
}

static void test_every_index_once(void **state)
{
    (void)state;
    amcik_pool *pool = new_pool(4);
    assert_int_equal(amcik_pool_size(pool), 4);
    for (int n = 1; n <= 4; n++) {
        calls c = run_counted(pool, n, n);
        for (int w = 0; w < MAX_WORKERS; w++) {
            assert_int_equal(c.count[w], w < n);
            assert_int_equal(c.value[w], w < n ? n * 100 + w : 0);
        }
    }
    /* One job went to the workers for each n above 1. */
    assert_int_equal(amcik_pool_jobs(pool), 3);
    amcik_pool_free(pool);
}

static void test_clamped(void **state)
{
    (void)state;
    amcik_pool *pool = new_pool(2);
    calls c = run_counted(pool, 10, 0);
    assert_int_equal(c.count[0], 1);
    assert_int_equal(c.count[1], 1);
    assert_int_equal(c.count[2], 0);
    c = run_counted(pool, 0, 0);
    assert_int_equal(c.count[0], 1);
    assert_int_equal(c.count[1], 0);
    assert_int_equal(amcik_pool_jobs(pool), 1);
    amcik_pool_free(pool);
}

static void test_caller_alone(void **state)
{
    (void)state;
    calls c = run_counted(NULL, 3, 0);
    assert_int_equal(c.count[0], 1);
    assert_int_equal(c.count[1], 0);
    assert_int_equal(amcik_pool_size(NULL), 1);
    assert_int_equal(amcik_pool_jobs(NULL), 0);
    amcik_pool *pool = new_pool(1);
    assert_int_equal(amcik_pool_size(pool), 1);
    c = run_counted(pool, 2, 0);
    assert_int_equal(c.count[0], 1);
    assert_int_equal(c.count[1], 0);
    assert_int_equal(amcik_pool_jobs(pool), 0);
    amcik_pool_free(pool);
    amcik_pool_free(NULL);
    /* threads below one mean one. */
    pool = new_pool(0);
    assert_int_equal(amcik_pool_size(pool), 1);
    amcik_pool_free(pool);
}

/* Each index waits to see the other's mark (which a job must not do:
 * pool.h): with a worker awake, it claims index 1 while the caller is
 * inside index 0 and they meet; run one after the other, the first would
 * wait until the deadline and fail. */
typedef struct meet {
    atomic_int here[2];
    int met[2];
} meet;

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void meet_other(void *ctx, int worker)
{
    meet *m = ctx;
    atomic_store(&m->here[worker], 1);
    double deadline = seconds() + 10.0;
    while (!atomic_load(&m->here[1 - worker]) && seconds() < deadline)
        ;
    m->met[worker] = atomic_load(&m->here[1 - worker]);
}

static void test_at_the_same_time(void **state)
{
    (void)state;
    amcik_pool *pool = new_pool(2);
    for (int k = 0; k < 20; k++) {
        meet m;
        memset(&m, 0, sizeof m);
        amcik_pool_run(pool, 2, meet_other, &m);
        assert_int_equal(m.met[0], 1);
        assert_int_equal(m.met[1], 1);
    }
    amcik_pool_free(pool);
}

/* A job's writes, many of them, seen by the caller; jobs back to back. */
typedef struct sums {
    long part[3];
    long round;
} sums;

static void add_up(void *ctx, int worker)
{
    sums *s = ctx;
    long t = 0;
    for (long i = worker; i < 3000; i += 3)
        t += i * s->round;
    s->part[worker] = t;
}

static void test_many_jobs(void **state)
{
    (void)state;
    amcik_pool *pool = new_pool(3);
    for (long r = 1; r <= 1000; r++) {
        sums s;
        memset(&s, 0, sizeof s);
        s.round = r;
        amcik_pool_run(pool, 3, add_up, &s);
        assert_int_equal(s.part[0] + s.part[1] + s.part[2], r * 2999 * 3000 / 2);
    }
    assert_int_equal(amcik_pool_jobs(pool), 1000);
    amcik_pool_free(pool);
}

/* Index 1 on whichever thread claims it: each index still runs once, on
 * the caller when no worker got there first. */
typedef struct where {
    pthread_t thread[2];
    int count[2];
} where;

static void note_thread(void *ctx, int worker)
{
    where *w = ctx;
    w->thread[worker] = pthread_self();
    w->count[worker]++;
}

static void test_claimed_by_either(void **state)
{
    (void)state;
    amcik_pool *pool = new_pool(2);
    int on_caller = 0;
    for (int k = 0; k < 300; k++) {
        where w;
        memset(&w, 0, sizeof w);
        amcik_pool_run(pool, 2, note_thread, &w);
        assert_int_equal(w.count[0], 1);
        assert_int_equal(w.count[1], 1);
        assert_true(pthread_equal(w.thread[0], pthread_self()));
        on_caller += pthread_equal(w.thread[1], pthread_self()) != 0;
    }
    print_message("index 1 ran on the caller in %d of 300 jobs\n", on_caller);
    amcik_pool_free(pool);
}

/* A worker starts on another CPU than the caller's but is not pinned
 * there: the CPUs it may run on are the caller's, whichever it runs on.
 * Index 1 waits to meet index 0, so it runs on the worker. */
typedef struct masks {
    meet m;
    cpu_set_t mask[2];
    int got[2];
    pthread_t thread[2];
} masks;

static void note_mask(void *ctx, int worker)
{
    masks *k = ctx;
    k->got[worker] = sched_getaffinity(0, sizeof k->mask[worker], &k->mask[worker]) == 0;
    k->thread[worker] = pthread_self();
    meet_other(&k->m, worker);
}

static void test_workers_not_pinned(void **state)
{
    (void)state;
    cpu_set_t mine;
    assert_int_equal(sched_getaffinity(0, sizeof mine, &mine), 0);
    amcik_pool *pool = new_pool(2);
    for (int k = 0; k < 5; k++) {
        masks w;
        memset(&w, 0, sizeof w);
        amcik_pool_run(pool, 2, note_mask, &w);
        assert_int_equal(w.m.met[1], 1);
        assert_false(pthread_equal(w.thread[1], pthread_self()));
        assert_int_equal(w.got[0] && w.got[1], 1);
        assert_true(CPU_EQUAL(&w.mask[0], &mine));
        assert_true(CPU_EQUAL(&w.mask[1], &mine));
    }
    amcik_pool_free(pool);
}

/* A stopped pool runs a job on the caller alone, and frees. */
static void test_stopped(void **state)
{
    (void)state;
    amcik_pool *pool = new_pool(3);
    calls c = run_counted(pool, 3, 0);
    assert_int_equal(c.count[0] + c.count[1] + c.count[2], 3);
    amcik_pool_stop(pool);
    amcik_pool_stop(pool);
    assert_int_equal(amcik_pool_size(pool), 1);
    c = run_counted(pool, 3, 0);
    assert_int_equal(c.count[0], 1);
    assert_int_equal(c.count[1] + c.count[2], 0);
    assert_int_equal(amcik_pool_jobs(pool), 1);
    amcik_pool_free(pool);
    amcik_pool_stop(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_index_once),
        cmocka_unit_test(test_clamped),
        cmocka_unit_test(test_caller_alone),
        cmocka_unit_test(test_at_the_same_time),
        cmocka_unit_test(test_claimed_by_either),
        cmocka_unit_test(test_stopped),
        cmocka_unit_test(test_many_jobs),
        cmocka_unit_test(test_workers_not_pinned),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
