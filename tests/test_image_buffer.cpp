#include <filmcomp/image.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>

namespace filmcomp {
namespace {

// ImageBuffer keeps its promises on this memory: zero-filled, copied and moved whole.
TEST(ImageBuffer, OnHugePagesItIsZeroedCopiedAndMoved) {
    ImageBuffer big({-3, 0, 1021, 700}, 4);  // 11 MiB: huge pages
    ASSERT_EQ(reinterpret_cast<uintptr_t>(big.data()) % (size_t(2) << 20), 0u);
    for (size_t i = 0; i < big.pixelCount() * 4; ++i) ASSERT_EQ(big.data()[i], 0.0f) << i;
    big.pixel(1020, 699)[3] = 7;
    const ImageBuffer copy = big;
    EXPECT_EQ(copy.pixel(1020, 699)[3], 7);
    ImageBuffer moved = std::move(big);
    EXPECT_EQ(moved.pixel(1020, 699)[3], 7);
    EXPECT_EQ(moved.pixel(-3, 0)[0], 0);
}

}  // namespace
}  // namespace filmcomp
