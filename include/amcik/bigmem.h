/*
 * bigmem.h - large buffers in huge pages.
 *
 * A page touched for the first time costs a page fault, and on a virtual
 * machine with shadow paging a fault costs 10-30 us (measured here: 22 us
 * for each 4 KiB page of a fresh anonymous mapping, 0.25 us per 4 KiB
 * inside a transparent huge page).  Faulting the pages in when the buffer
 * is mapped (MAP_POPULATE) does not help there: the first touch from user
 * space still costs about 8 us a page (a 2 MiB buffer: 0.7 ms to map, then
 * 4.0-4.5 ms to write once; in a huge page, 0.2 ms for both).  A clip's
 * text or a pipeline's buffers touched page by page cost more than parsing
 * them.  amcik_big_alloc() therefore gives every buffer of AMCIK_BIG_MIN
 * bytes or more in memory aligned to 2 MiB with transparent huge pages
 * asked for (madvise MADV_HUGEPAGE; Linux's "madvise" setting of
 * /sys/kernel/mm/transparent_hugepage/enabled honours it), its size
 * rounded up to whole huge pages (less than 2 MiB more than asked); a
 * smaller one, or where those are missing, ordinary memory.  Ask for what
 * is used: every huge page the buffer reaches is resident once touched.
 */
#ifndef AMCIK_BIGMEM_H
#define AMCIK_BIGMEM_H

#include <stddef.h>

#define AMCIK_BIG_MIN ((size_t)1 << 20)

/* n zeroed bytes, or NULL; release with amcik_big_free(p, n), the same n. */
void *amcik_big_alloc(size_t n);
void amcik_big_free(void *p, size_t n);   /* accepts NULL */

#endif
