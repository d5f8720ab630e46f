// Large decoder buffers in transparent huge pages (2 MiB). A decode writes
// tens of megabytes it has just allocated and reads some of them back at
// scattered places (the neighbours of a point, §6.4.5). With 4 KiB pages the
// first touch of each page is a page fault and the scattered reads miss the
// TLB: on the 2-core VM of our CI a 4 KiB fault costs about 11 us, and a ch2
// skin decode took 84-96 ms in 4 KiB pages against 60-62 ms in huge pages.
//
// glibc places a large block at a page boundary plus its header, not at a
// 2 MiB boundary, and returns it to the system when it is freed, so a hint on
// a std::vector's storage covers only the whole huge pages inside it and the
// next decode starts again in fresh small pages. HugeAllocator therefore maps
// blocks of 1 MiB and more itself, 2 MiB-aligned and rounded up to whole huge
// pages, and asks for huge pages before the first touch. Only a hint: where
// the kernel or the platform does not take it (transparent huge pages
// "never", or not Linux) the memory is ordinary memory.
#ifndef ISC_UTIL_HUGE_PAGES_H
#define ISC_UTIL_HUGE_PAGES_H

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

// Under AddressSanitizer every block comes from operator new, so that its
// redzones guard these buffers too.
#if defined(__SANITIZE_ADDRESS__)
#define ISC_HUGE_ALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ISC_HUGE_ALLOC 0
#endif
#endif
#if !defined(ISC_HUGE_ALLOC) && defined(__linux__) && defined(MADV_HUGEPAGE)
#define ISC_HUGE_ALLOC 1
#endif
#ifndef ISC_HUGE_ALLOC
#define ISC_HUGE_ALLOC 0
#endif

namespace isc::detail {

inline constexpr size_t kHugePage = size_t(1) << 21;
inline constexpr size_t kHugeAllocMin = size_t(1) << 20;  // smaller blocks come from operator new

// The 2 MiB pages inside [p, p + bytes), when there are any.
inline void advise_huge_pages(const void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes < 2 * kHugePage) return;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(p) + kHugePage - 1) & ~uintptr_t(kHugePage - 1);
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(p) + bytes) & ~uintptr_t(kHugePage - 1);
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// Blocks of kCacheMin bytes and more come in power-of-two sizes (from 2 MiB
// mapped, below it from operator new), and a freed one is kept by its thread
// for the next decode, up to kCacheCap bytes in all. Without that, glibc
// hands the freed blocks of a decode back to the system (its dynamic mmap and
// trim thresholds), and the next decode page-faults on all of them again,
// more than half of the decode time of a small surface on the CI's VM (scct:
// 640 faults per decode, 10.0 ms against 4.7 ms with the blocks kept, in a
// loop of decodes).
inline constexpr size_t kCacheMin = size_t(1) << 16;
inline constexpr size_t kCacheCap = size_t(32) << 20;
inline constexpr size_t kCacheSlots = 32;

// The size class of a block of `bytes` >= kCacheMin: the next power of two,
// and at least 2 MiB from kHugeAllocMin on (those are mapped in huge pages).
inline size_t block_class(size_t bytes) {
  size_t c = bytes >= kHugeAllocMin ? kHugePage : kCacheMin;
  while (c < bytes) c <<= 1;
  return c;
}

#if ISC_HUGE_ALLOC
inline void* map_huge(size_t len) {
  // Map one huge page more than needed and cut the unaligned ends off.
  void* m = mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw std::bad_alloc();
  const uintptr_t base = reinterpret_cast<uintptr_t>(m);
  const uintptr_t start = (base + kHugePage - 1) & ~uintptr_t(kHugePage - 1);
  if (start > base) (void)munmap(m, start - base);
  const uintptr_t tail = start + len, end = base + len + kHugePage;
  if (end > tail) (void)munmap(reinterpret_cast<void*>(tail), end - tail);
  (void)madvise(reinterpret_cast<void*>(start), len, MADV_HUGEPAGE);
  return reinterpret_cast<void*>(start);
}

inline void release_block(void* p, size_t cls) noexcept {
  if (cls >= kHugePage)
    (void)munmap(p, cls);
  else
    ::operator delete(p);
}

// The blocks a thread keeps: trivially destructible, so that it can be used
// until the thread ends; BlockCacheReleaser gives the blocks back then.
struct BlockCache {
  void* p[kCacheSlots];
  size_t cls[kCacheSlots];
  size_t n, total;
  bool closed;  // the thread is ending: nothing more is kept
};
inline BlockCache& block_cache() {
  thread_local BlockCache c{};
  return c;
}
struct BlockCacheReleaser {
  ~BlockCacheReleaser() {
    BlockCache& c = block_cache();
    for (size_t i = 0; i < c.n; ++i) release_block(c.p[i], c.cls[i]);
    c.n = c.total = 0;
    c.closed = true;
  }
};
#endif

// The bytes the calling thread keeps for reuse (0 where nothing is kept).
inline size_t cached_block_bytes() {
#if ISC_HUGE_ALLOC
  return block_cache().total;
#else
  return 0;
#endif
}

// A block of `bytes`; from kCacheMin on (Linux, no AddressSanitizer) of its
// size class, reused from the thread's cache when it has one, and from
// kHugeAllocMin on 2 MiB-aligned, whole huge pages, advised. Throws
// std::bad_alloc.
inline void* huge_alloc(size_t bytes) {
#if ISC_HUGE_ALLOC
  if (bytes >= kCacheMin) {
    if (bytes > (SIZE_MAX >> 2)) throw std::bad_alloc();
    const size_t cls = block_class(bytes);
    BlockCache& c = block_cache();
    for (size_t i = 0; i < c.n; ++i)
      if (c.cls[i] == cls) {
        void* p = c.p[i];
        --c.n;
        c.p[i] = c.p[c.n];
        c.cls[i] = c.cls[c.n];
        c.total -= cls;
        return p;
      }
    return cls >= kHugePage ? map_huge(cls) : ::operator new(cls);
  }
#endif
  return ::operator new(bytes);
}

inline void huge_free(void* p, size_t bytes) noexcept {
#if ISC_HUGE_ALLOC
  if (bytes >= kCacheMin) {
    const size_t cls = block_class(bytes);
    BlockCache& c = block_cache();
    if (!c.closed && c.n < kCacheSlots && c.total + cls <= kCacheCap) {
      static thread_local BlockCacheReleaser releaser;  // constructed with the first kept block
      (void)releaser;
      c.p[c.n] = p;
      c.cls[c.n] = cls;
      ++c.n;
      c.total += cls;
      return;
    }
    release_block(p, cls);
    return;
  }
#else
  (void)bytes;
#endif
  ::operator delete(p);
}

// std::allocator's interface over huge_alloc / huge_free.
template <class T>
struct HugeAllocator {
  using value_type = T;
  HugeAllocator() noexcept = default;
  template <class U>
  HugeAllocator(const HugeAllocator<U>&) noexcept {}
  T* allocate(size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(huge_alloc(n * sizeof(T)));
  }
  void deallocate(T* p, size_t n) noexcept { huge_free(p, n * sizeof(T)); }
  // resize(n) and the count constructor default-initialize: trivial elements
  // are left as they are, not zeroed. Every user of these buffers writes an
  // element before it reads it, and zero-filling megabytes first only costs
  // time. Elements given a value (assign(n, 0), push_back) get that value.
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const HugeAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const HugeAllocator<U>&) const noexcept {
    return false;
  }
};

template <class T>
using HugeVector = std::vector<T, HugeAllocator<T>>;

// v.reserve(n) with the hint, before any element is written (for vectors
// whose type is fixed by the public API, such as Mesh's).
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

// v.resize(n) of an empty vector, with the hint before the elements are written.
template <class T, class A>
void resize_huge(std::vector<T, A>& v, size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

// Maps the pages of [p, p + bytes) in one call (MADV_POPULATE_WRITE, Linux
// 5.14 and later; elsewhere nothing), instead of one page fault per page as
// they are first written. For a buffer that is about to be written whole: the
// decoded mesh, whose std::vector storage is fresh memory in a process's first
// decode. On the 2-core VM of our CI this takes 5 ms off the first decode of
// ch2 skin (85 -> 80 ms), whose mesh is 20 MB.
inline void prefault(const void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  if (bytes < kHugeAllocMin) return;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(p) + 4095) & ~uintptr_t(4095);
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(p) + bytes) & ~uintptr_t(4095);
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_POPULATE_WRITE);  // a hint: errors ignored
#else
  (void)p;
  (void)bytes;
#endif
}

// resize_huge() of a buffer that is then written whole, its pages mapped first.
template <class T, class A>
void resize_huge_prefaulted(std::vector<T, A>& v, size_t n) {
  reserve_huge(v, n);
  prefault(v.data(), v.capacity() * sizeof(T));
  v.resize(n);
}

}  // namespace isc::detail

#endif
