/*
 * bigmem.h - large buffers in huge pages.
 *
 * A page touched for the first time costs a page fault, and on a virtual
 * machine with shadow paging a fault costs 10-30 us (measured here: 22 us
 * for each 4 KiB page of a fresh anonymous mapping, 0.25 us per 4 KiB
 * inside a transparent huge page).  A clip's text or a pipeline's buffers
 * touched page by page cost more than parsing them.  amcik_big_alloc()
 * maps buffers of AMCIK_BIG_MIN bytes or more aligned to 2 MiB and asks
 * for transparent huge pages (madvise MADV_HUGEPAGE; Linux's "madvise"
 * setting of /sys/kernel/mm/transparent_hugepage/enabled honours it); a
 * smaller buffer, or a system without them, gets ordinary memory.  The
 * price is memory rounded up to 2 MiB once touched, which is why small
 * buffers stay ordinary.
 */
#ifndef AMCIK_BIGMEM_H
#define AMCIK_BIGMEM_H

#include <stddef.h>

#define AMCIK_BIG_MIN ((size_t)1 << 20)

/* n zeroed bytes, or NULL; release with amcik_big_free(p, n), the same n. */
void *amcik_big_alloc(size_t n);
void amcik_big_free(void *p, size_t n);   /* accepts NULL */

#endif
