/* Allocation counting for the programs that show a real-time loop allocates nothing
 * (03_controller_loop, the C test of tpj_cycle_step). Include it in one file of a
 * program, after defining _GNU_SOURCE (for RTLD_NEXT): it defines the process's
 * malloc, calloc, realloc, free, posix_memalign and aligned_alloc.
 *
 * Set `counting = 1` on a thread to count that thread's allocations and frees into
 * `counted_allocations` and `counted_frees`, `counting = 0` to stop. */
#ifndef TPJ_EXAMPLES_ALLOC_COUNT_H
#define TPJ_EXAMPLES_ALLOC_COUNT_H

#include <dlfcn.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---- Allocation counting -------------------------------------------------------------
 * The definitions below replace the C library's allocator entry points for the whole
 * process (the executable's symbols come first in the dynamic lookup). They forward to the
 * next definitions, the C library's, found with dlsym(RTLD_NEXT). While dlsym itself needs
 * memory, before the real functions are known, requests are served from a static arena
 * that is never freed. Other entry points (memalign, valloc, reallocarray) are not
 * counted; Rust's allocator, which libtpj uses, calls only the ones here. */
typedef void *(*MallocFn)(size_t);
typedef void *(*CallocFn)(size_t, size_t);
typedef void *(*ReallocFn)(void *, size_t);
typedef void (*FreeFn)(void *);
typedef int (*PosixMemalignFn)(void **, size_t, size_t);
typedef void *(*AlignedAllocFn)(size_t, size_t);

static MallocFn real_malloc;
static CallocFn real_calloc;
static ReallocFn real_realloc;
static FreeFn real_free;
static PosixMemalignFn real_posix_memalign;
static AlignedAllocFn real_aligned_alloc;

static _Thread_local volatile int counting; /* this thread is inside a counted region */
static atomic_long counted_allocations, counted_frees;

static _Alignas(max_align_t) unsigned char arena[8192];
static size_t arena_used;
static int resolving;

static void *arena_alloc(size_t size) {
    size_t rounded = (size + sizeof(max_align_t) - 1) / sizeof(max_align_t) * sizeof(max_align_t);
    if (rounded < size || rounded > sizeof arena - arena_used) return NULL;
    void *p = arena + arena_used; /* zero: the arena is static and never reused */
    arena_used += rounded;
    return p;
}

static int in_arena(const void *p) {
    uintptr_t a = (uintptr_t)p, lo = (uintptr_t)arena;
    return a >= lo && a < lo + sizeof arena;
}

static void load(void *slot, const char *name) {
    void *symbol = dlsym(RTLD_NEXT, name);
    if (!symbol) abort(); /* no stdio here: it may allocate */
    memcpy(slot, &symbol, sizeof symbol); /* POSIX: object and function pointers convert */
}

/* Called on the first allocation (before main, single-threaded). */
static void resolve(void) {
    resolving = 1;
    load(&real_calloc, "calloc");
    load(&real_realloc, "realloc");
    load(&real_free, "free");
    load(&real_posix_memalign, "posix_memalign");
    load(&real_aligned_alloc, "aligned_alloc");
    load(&real_malloc, "malloc"); /* last: a non-NULL real_malloc means all are known */
    resolving = 0;
}

static void note_allocation(void) {
    if (counting) atomic_fetch_add_explicit(&counted_allocations, 1, memory_order_relaxed);
}

void *malloc(size_t size) {
    if (!real_malloc) {
        if (resolving) return arena_alloc(size);
        resolve();
    }
    note_allocation();
    return real_malloc(size);
}

void *calloc(size_t n, size_t size) {
    if (!real_malloc) {
        if (resolving) return size && n > SIZE_MAX / size ? NULL : arena_alloc(n * size);
        resolve();
    }
    note_allocation();
    return real_calloc(n, size);
}

void *realloc(void *p, size_t size) {
    if (!real_malloc && !resolving) resolve();
    if (in_arena(p) || resolving) { /* arena memory moves to the heap (or to more arena) */
        void *q = malloc(size);
        size_t left = p ? (size_t)(arena + sizeof arena - (unsigned char *)p) : 0;
        if (q && p) memcpy(q, p, size < left ? size : left);
        return q;
    }
    note_allocation();
    return real_realloc(p, size);
}

void free(void *p) {
    if (!p || in_arena(p)) return;
    if (counting) atomic_fetch_add_explicit(&counted_frees, 1, memory_order_relaxed);
    real_free(p); /* non-NULL p came from an allocation, so the functions are known */
}

int posix_memalign(void **out, size_t alignment, size_t size) {
    if (!real_malloc) resolve();
    note_allocation();
    return real_posix_memalign(out, alignment, size);
}

void *aligned_alloc(size_t alignment, size_t size) {
    if (!real_malloc) resolve();
    note_allocation();
    return real_aligned_alloc(alignment, size);
}

#endif
