// detail::PixelMemory (include/filmcomp/image.h): here, below the graph, so that the kernels'
// accumulators use it too.
#include <filmcomp/image.h>

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>
#include <new>

namespace filmcomp::detail {

void* PixelMemory::allocate(size_t bytes) {
    // A buffer of a huge page or more is put on huge pages: one page fault per 2 MiB instead of
    // 512. Page faults and first-touch zeroing of fresh bands, gathers and accumulators were a
    // third of a 4K film-space round trip's CPU time (docs/benchmarks.md). Smaller buffers stay
    // on the heap, where a 2 MiB page would be mostly waste.
    constexpr size_t kHugePage = size_t(2) << 20;
    const size_t alignment = bytes >= kHugePage ? kHugePage : kAlignment;
    void* p = nullptr;
    if (posix_memalign(&p, alignment, std::max(bytes, size_t(1))) != 0) throw std::bad_alloc();
    // Advice: ignored where transparent huge pages are off, taken as given where always on.
    if (bytes >= kHugePage) madvise(p, bytes / kHugePage * kHugePage, MADV_HUGEPAGE);
    return p;
}

void PixelMemory::deallocate(void* p) noexcept { std::free(p); }

}  // namespace filmcomp::detail
