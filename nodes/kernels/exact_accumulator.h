#pragma once
// The exact scatter accumulator: the paper's accumulation buffer (§5, "first stage") for one
// output tile, where every source pixel adds its value through a stain.
//
// Cost. A span [x0, x1) of row y is recorded as +q at x0 and -q at x1 of a per-row difference
// buffer; resolve() prefix-sums each row once. A splat therefore costs O(stain height), not
// O(stain area).
//
// Exactness. Sums are kept in integer fixed point, so they are associative: the result is
// bit-identical however the output is cut into tiles and in whatever order sources arrive, and
// the +q / -q of a span cancel exactly (a 1e30 highlight leaves no residue outside its stain,
// which plain floating point cannot promise: 1e30 + 1e-3 - 1e30 == 0). No single fixed-point
// scale holds both 1e-30 and 1e30, so the fixed point is BANDED BY MAGNITUDE:
//  * a finite float v = M * 2^(E - 150) (M < 2^24 its integer significand, E in [1, 254] its
//    biased exponent; denormals have E = 0 but the same quantum as E = 1, so they use E = 1)
//    falls into band b = (E - 1) / 17, one of kBands = 15 bands of 17 exponents;
//  * it is stored as the integer q = v * 2^(149 - 17 b) = M * 2^(E - 1 - 17 b): exact (the
//    shift is >= 0) and |q| < 2^24 * 2^16 = 2^40;
//  * a band's per-pixel total is therefore exact while a pixel receives fewer than 2^23
//    contributions, which holds when every source position is splatted once per accumulator
//    with stains from rasterizeStain (at most (kMaxStainDiameter + 1)^2 < 2^23 offsets can
//    reach a pixel; weights do not matter, value * weight is a float again). The difference
//    cells themselves are uint64 and may wrap: modular addition is exact and associative, and
//    a prefix sum, i.e. a per-pixel total, is back in range.
// Each channel of a source is quantised in its own band, so 1e-30 in one channel stays exact
// beside 1.0 in another, and a 1e-30 pixel stays exact beside a 1.0 pixel.
// Resolve sums, per pixel and channel, the bands in ascending order in double
// (sum_b S_b * 2^(17 b - 149)) and rounds to float, saturating to +-FLT_MAX. Every band total
// is exact; the only rounding is that final double sum (absolute error ~15 * 2^-53 of the
// largest band total: far below float resolution unless band totals of opposite signs cancel)
// and the conversion to float. Adding a band whose total is exactly 0 changes no bit, so which bands a
// tile happened to allocate cannot show in its output.
//
// Memory. A band's buffer ([row][x][channel], channels of a cell contiguous, width + 1 cells
// per row for the -q of spans ending at the right edge) is allocated only when a value of that
// band arrives in the current tile: most tiles use 1 to 3 bands. reset() keeps the memory.
//
// Not thread-safe: one accumulator per tile and thread; a scatter without races gives each
// output tile its own accumulator.
#include <filmcomp/box.h>

#include "nodes/kernels/stain.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace filmcomp::kernels {

class ExactAccumulator {
public:
    static constexpr int kBands = 15;
    static constexpr int kMaxChannels = 16;

    // A source value (all its channels, times a weight) quantised once, to be added to many
    // rows. Its non-zero channels are grouped by band; group g adds, to every channel of a cell
    // of band `band[g]`, q[g * channels + c] (0 for channels of other bands), so adding a span
    // is one branch-free loop over channels per group. Only meaningful for accumulators with
    // the channel count of the one that quantised it.
    struct Quantised {
        int groups = 0;  // 0: every channel is zero, nothing to add
        std::array<int, kMaxChannels> band;
        std::array<uint64_t, kMaxChannels * kMaxChannels> q;  // two's complement
    };

    // Throws std::invalid_argument unless 1 <= channels <= kMaxChannels.
    ExactAccumulator(const Box2i& box, int channels);

    // Empties the accumulator and moves it to another box (same channel count), keeping memory.
    void reset(const Box2i& box);

    const Box2i& box() const { return box_; }
    int channels() const { return channels_; }

    // values[c] * weight (product in float, once per channel), quantised. Precondition: the
    // products are finite (callers sanitise NaN/Inf; checked by assert in debug builds only).
    Quantised quantise(const float* values, float weight = 1.0f) const;

    // Adds values[c] * weight to row y, columns [x0, x1), clipped to the box.
    void addSpan(int y, int x0, int x1, const float* values, float weight = 1.0f);
    void addSpan(int y, int x0, int x1, const Quantised& value);

    // Adds values[c] * span.weight to every pixel the stain covers around (cx, cy), clipped to
    // the box. Quantises once per run of spans with equal weight (once for a Defocus stain),
    // skips rows outside the box without visiting them and returns at once when the stain's
    // reach misses the box or all values are zero. Relies on stain.reach bounding its spans
    // (rasterizeStain and stainFromSpans guarantee it; checked by assert in debug builds).
    void splat(int cx, int cy, const Stain& stain, const float* values);

    // Writes the sums: channels() floats per pixel, pixel (x, y) of the box at
    // out + (y - box.y0) * rowStride + (x - box.x0) * pixelStride (strides in floats).
    void resolve(float* out, size_t pixelStride, size_t rowStride) const;

private:
    // Cell storage on 64-byte boundaries, so a 4-channel cell (32 bytes) never straddles a
    // cache line. Grows, never shrinks: reset() and the next tile reuse it.
    class CellBuffer {
    public:
        uint64_t* zeroed(size_t count);  // the first `count` cells, set to 0
        uint64_t* data() { return cells_.get(); }
        const uint64_t* data() const { return cells_.get(); }

    private:
        struct AlignedDelete {
            void operator()(uint64_t* p) const;
        };
        std::unique_ptr<uint64_t[], AlignedDelete> cells_;
        size_t capacity_ = 0;
    };
    struct Band {
        CellBuffer cells;  // only meaningful while `used`
        bool used = false;
    };

    size_t cellsPerRow() const { return (size_t(box_.width()) + 1) * size_t(channels_); }
    uint64_t* bandCells(int band);  // allocates and zeroes the band for this tile on first use
    // quantise() without a 2 KiB return copy; kFixedChannels > 0 unrolls it for the hot path.
    template <int kFixedChannels>
    void quantiseInto(const float* values, float weight, Quantised& out) const;
    // splat() for the spans [first, last), whose rows are inside the box.
    template <int kFixedChannels>
    void splatSpans(int cx, int cy, bool clipColumns, const Span* first, const Span* last,
                    const float* values);

    Box2i box_;
    int channels_ = 0;
    std::array<Band, kBands> bands_;
};

}  // namespace filmcomp::kernels
