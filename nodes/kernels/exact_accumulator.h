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
// band arrives in the current tile: most tiles use 1 to 3 bands. reset() keeps the memory, and
// every buffer is all zeros between tiles: resolve() clears each cell as it reads it (the cell
// is in cache then), so a tile's buffers need no zero-filling pass of their own, which wrote the
// whole tile's cells once more. reset() clears what a tile abandoned unresolved.
//
// Not thread-safe: one accumulator per tile and thread; a scatter without races gives each
// output tile its own accumulator.
#include <filmcomp/box.h>
#include <filmcomp/image.h>

#include "nodes/kernels/stain.h"
#include "nodes/kernels/stain_outline.h"

#include <array>
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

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

    // quality: fast (stain_outline.h): adds values[c] to the pixels between the outline's
    // crossings around (cx, cy), clipped to the box, at a cost per edge. A sheared edge adds its
    // value where it enters the box's rows and subtracts it where it leaves, in its direction's
    // sheared difference buffer (one per direction and band, allocated on first use in a tile);
    // resolve() integrates those along their directions into the rows. A channel is rounded to
    // within 2^-17 of itself where that keeps a pixel's channels in one band (else exact, as in
    // splat()); the sums are integers, so the same bits come for any order of sources and any
    // tiling. Every outline splatted into one box must share one slopes table.
    void splatOutline(int cx, int cy, const StainOutline& outline, const float* values);

    // Writes the sums: channels() floats per pixel, pixel (x, y) of the box at
    // out + (y - box.y0) * rowStride + (x - box.x0) * pixelStride (strides in floats). Folds
    // the sheared buffers into the rows first, so it is called once per box.
    void resolve(float* out, size_t pixelStride, size_t rowStride);

private:
    // Cell storage on 64-byte boundaries, so a 4-channel cell (32 bytes) never straddles a
    // cache line, and on huge pages when large (PixelMemory). Grows, never shrinks: reset() and
    // the next tile reuse it. Its cells are all 0 except while a tile uses them (see Memory above).
    class CellBuffer {
    public:
        uint64_t* zeros(size_t count);  // room for `count` cells, all 0: zero-filled only when it grows
        uint64_t* data() { return cells_.get(); }

    private:
        struct Free {
            void operator()(uint64_t* p) const;
        };
        std::unique_ptr<uint64_t[], Free> cells_;
        size_t capacity_ = 0;
    };
    struct Band {
        CellBuffer cells;
        bool used = false;  // by this tile, not resolved yet
    };

    size_t cellsPerRow() const { return (size_t(box_.width()) + 1) * size_t(channels_); }
    uint64_t* bandCells(int band);  // the band's cells for this tile, allocated on first use
    // quantise() without a 2 KiB return copy; kFixedChannels > 0 unrolls it for the hot path.
    template <int kFixedChannels>
    void quantiseInto(const float* values, float weight, Quantised& out) const;
    // splat() for the spans [first, last), whose rows are inside the box.
    template <int kFixedChannels>
    void splatSpans(int cx, int cy, bool clipColumns, const Span* first, const Span* last,
                    const float* values);

    // One direction's sheared difference buffer: cell (u, y) stands for column u + shift(y) of
    // row y, shift(y) = ceil(slope * y - 1/2) in global rows, so an edge is one column u all
    // along. An edge whose row-y crossing is ceil(a + slope * y) is put at u = ceil(a): one
    // crossing in four is then a pixel off (stain_outline.h). Columns u in [uMin, uMin + width)
    // reach from left of the box to right of it in every row; an edge beyond them is clamped to
    // the first or last (it lies left of the box, starting its spans at the box's left edge, or
    // right of it, where nothing is kept).
    // One band of it. resolve() integrates it only from the first row and over the columns
    // edges landed in, clearing them as it goes: a tile's layer or band that few sources reach
    // costs little.
    struct ShearedBand {
        CellBuffer cells;
        bool used = false;                   // by this tile, not folded yet
        int firstRow = 0, iLo = 0, iHi = 0;  // rows and columns (u - uMin) edges landed in
    };
    struct Sheared {
        double slope = 0;
        int uMin = 0, width = 0;
        std::array<ShearedBand, kBands> bands;
        int shift(int y) const { return int(std::ceil(slope * y - 0.5)); }
    };
    ShearedBand& shearedBand(Sheared& sheared, int band);  // allocated on first use in a box
    // quality: fast's quantisation: every channel within 2^-17 of itself in the band of the
    // largest where that band holds it to 2^16 quanta or more (in film space L * F(I) and L differ
    // by F(I), which would often put them in two bands and double the updates); the others
    // exact in their own bands.
    template <int kFixedChannels>
    void quantiseNearLargest(const float* values, Quantised& out) const;
    template <int kFixedChannels>
    void splatEdges(int cx, int cy, const StainOutline& outline, const float* values);
    template <int kFixedChannels>
    void splatEdgesOfBand(int cx, int cy, const StainOutline& outline, const uint64_t* q, int band, int runtimeChannels);
    void shearFor(const std::shared_ptr<const std::vector<double>>& slopes);  // sets up sheared_ for box_
    void foldSheared();  // adds every sheared buffer, integrated, into the band rows, and clears them
    void clearUnresolved();  // zeroes the buffers a tile left (an exception between splat and resolve)

    Box2i box_;
    int channels_ = 0;
    std::array<Band, kBands> bands_;
    std::shared_ptr<const std::vector<double>> slopes_;  // what sheared_ is for; null = no outline yet
    std::vector<Sheared> sheared_;
};

}  // namespace filmcomp::kernels
