#include <filmcomp/image.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <new>

// Under AddressSanitizer an impossible allocation aborts the process unless the allocator may
// return null; these tests expect std::bad_alloc, as a normal build gives (tests/cli_harness.h
// asks the same for the commands it starts).
#if defined(__SANITIZE_ADDRESS__)
extern "C" __attribute__((visibility("default"))) const char* __asan_default_options() {
    return "allocator_may_return_null=1";
}
#endif

namespace filmcomp {
namespace {

using detail::PixelMemory;

constexpr size_t kHugePage = size_t(2) << 20;

bool alignedTo(const void* p, size_t alignment) { return reinterpret_cast<uintptr_t>(p) % alignment == 0; }

// Every size gets a cache-line-aligned block it can fill; from one huge page on, the block starts
// on a huge page boundary (else the kernel could give it no huge page at all).
TEST(PixelMemory, BlocksAreAlignedAndWholeAtEverySize) {
    for (size_t bytes : {size_t(0), size_t(1), size_t(100), kHugePage - 1, kHugePage, 5 * kHugePage + 3}) {
        SCOPED_TRACE(bytes);
        void* p = PixelMemory::allocate(bytes);
        ASSERT_NE(p, nullptr);
        EXPECT_TRUE(alignedTo(p, PixelMemory::kAlignment));
        if (bytes >= kHugePage) {
            EXPECT_TRUE(alignedTo(p, kHugePage));
        }
        std::memset(p, 0xAB, bytes);
        if (bytes > 0) {
            EXPECT_EQ(static_cast<unsigned char*>(p)[bytes - 1], 0xAB);
        }
        PixelMemory::deallocate(p);
    }
}

TEST(PixelMemory, AnImpossibleSizeIsBadAllocNotACrash) {
    EXPECT_THROW(PixelMemory::allocate(~size_t(0) - 4096), std::bad_alloc);
}

}  // namespace
}  // namespace filmcomp
