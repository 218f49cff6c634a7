/*
 * bigmem.h - large buffers in huge pages.
 *
 * A page touched for the first time costs a page fault, and on a virtual
 * machine with shadow paging a fault costs 10-30 us (measured here: 22 us
 * for each 4 KiB page of a fresh anonymous mapping, 0.25 us per 4 KiB
 * inside a transparent huge page).  A clip's text or a pipeline's buffers
 * touched page by page cost more than parsing them.  amcik_big_alloc()
 * gives a buffer of AMCIK_BIG_HUGE bytes or more in memory aligned to
 * 2 MiB with transparent huge pages asked for (madvise MADV_HUGEPAGE;
 * Linux's "madvise" setting of /sys/kernel/mm/transparent_hugepage/enabled
 * honours it), whose rounding up to 2 MiB is then small beside the
 * buffer; one of AMCIK_BIG_MIN bytes or more in 4 KiB pages that the kernel
 * faults in all at once when it is mapped (MAP_POPULATE: no fault per page
 * later, and no rounding, which would double a small clip's memory); a
 * smaller one, or where those are missing, ordinary memory.  Every byte of
 * such a buffer is resident from the start: ask for what is used.
 */
#ifndef AMCIK_BIGMEM_H
#define AMCIK_BIGMEM_H

#include <stddef.h>

#define AMCIK_BIG_MIN ((size_t)1 << 20)
#define AMCIK_BIG_HUGE ((size_t)16 << 20)

/* n zeroed bytes, or NULL; release with amcik_big_free(p, n), the same n. */
void *amcik_big_alloc(size_t n);
void amcik_big_free(void *p, size_t n);   /* accepts NULL */

#endif
