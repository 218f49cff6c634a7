/*
 * bigmem.c - large buffers in huge pages (bigmem.h).
 *
 * A buffer: a mapping of the size rounded up to 2 MiB plus 2 MiB, trimmed
 * to the aligned part, so that every 2 MiB of it can be one huge page.
 */
#define _GNU_SOURCE
#include "amcik/bigmem.h"

#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>

#define HUGE_PAGE ((size_t)2 << 20)

static size_t mapped_size(size_t n)
{
    return (n + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
}

void *amcik_big_alloc(size_t n)
{
    if (n < AMCIK_BIG_MIN)
        return calloc(n ? n : 1, 1);
    size_t size = mapped_size(n);
    if (size < n || size + HUGE_PAGE < size)
        return NULL;
    char *p = mmap(NULL, size + HUGE_PAGE, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
        return NULL;
    char *a = (char *)(((uintptr_t)p + HUGE_PAGE - 1) & ~(uintptr_t)(HUGE_PAGE - 1));
    if (a > p)
        munmap(p, (size_t)(a - p));
    if (a + size < p + size + HUGE_PAGE)
        munmap(a + size, (size_t)(p + size + HUGE_PAGE - (a + size)));
#ifdef MADV_HUGEPAGE
    madvise(a, size, MADV_HUGEPAGE);   /* a hint: without it the pages are ordinary */
#endif
    return a;
}

void amcik_big_free(void *p, size_t n)
{
    if (!p)
        return;
    if (n < AMCIK_BIG_MIN)
        free(p);
    else
        munmap(p, mapped_size(n));
}
