#include "nodes/kernels/exact_accumulator.h"

#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace filmcomp::kernels {
namespace {

constexpr int kBandExponents = 17;

constexpr double powerOfTwo(int exponent) {
    double result = 1;
    for (; exponent > 0; --exponent) result *= 2;
    for (; exponent < 0; ++exponent) result /= 2;
    return result;
}

// q = v * kQuantum[b] and v = q * kUnit[b], see the header. Both are exact powers of two.
struct BandScales {
    double quantum[ExactAccumulator::kBands];
    double unit[ExactAccumulator::kBands];
};
constexpr BandScales makeBandScales() {
    BandScales s{};
    for (int b = 0; b < ExactAccumulator::kBands; ++b) {
        s.quantum[b] = powerOfTwo(149 - kBandExponents * b);
        s.unit[b] = powerOfTwo(kBandExponents * b - 149);
    }
    return s;
}
constexpr BandScales kScales = makeBandScales();

// Read straight from the exponent field: frexp is far slower and denormals need no special
// case (E = 0 shares the quantum 2^-149 of E = 1). Inf/NaN (E = 255) would land in band 14,
// so even a broken precondition cannot index out of range.
int bandOf(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    const int biasedExponent = int((bits >> 23) & 0xFF);
    return (std::max(biasedExponent, 1) - 1) / kBandExponents;
}

// The values of `band` in `out`: its group's, a new group of zeros if it has none yet.
uint64_t* groupOf(ExactAccumulator::Quantised& out, int band, int channels) {
    int g = 0;
    while (g < out.groups && out.band[size_t(g)] != band) ++g;
    uint64_t* q = out.q.data() + g * channels;
    if (g == out.groups) {
        out.band[size_t(g)] = band;
        std::fill(q, q + channels, uint64_t(0));
        ++out.groups;
    }
    return q;
}

// The difference-buffer update of one span, for one band group of a quantised value:
// +q at `begin`, -q at `end`. kFixedChannels > 0 lets the compiler unroll the channel loop into
// a couple of vector adds; 0 means "channels known at run time". `q` must not alias the cells
// (callers copy it to the stack, so it stays in registers across all the spans).
template <int kFixedChannels>
inline void addDifference(uint64_t* begin, uint64_t* end, const uint64_t* q, int runtimeChannels) {
    const int channels = kFixedChannels > 0 ? kFixedChannels : runtimeChannels;
    for (int c = 0; c < channels; ++c) begin[c] += q[c];
    for (int c = 0; c < channels; ++c) end[c] -= q[c];
}

// One band buffer of the box, seen from a source at (sx, sy) relative to the box origin.
struct SplatTarget {
    uint64_t* cells;
    ptrdiff_t rowCells;
    int sx, sy, width;
};

// Adds one band group `q` to the spans from `s` on while they share s's weight; returns the
// first span of another weight, or `last`. The rows are inside the box; the columns need
// clipping only when the source's reach crosses a side of it (kClipColumns), so most sources
// of a tile take the loop without any clipping.
template <int kFixedChannels, bool kClipColumns>
const Span* addRun(const SplatTarget& target, const Span* s, const Span* last, const uint64_t* q,
                   int runtimeChannels) {
    const ptrdiff_t channels = kFixedChannels > 0 ? kFixedChannels : runtimeChannels;
    const float weight = s->weight;
    for (; s != last && s->weight == weight; ++s) {
        int x0 = target.sx + s->x0, x1 = target.sx + s->x1;
        if (kClipColumns) {
            x0 = std::max(x0, 0);
            x1 = std::min(x1, target.width);
            if (x0 >= x1) continue;
        }
        assert(x0 >= 0 && x1 <= target.width && "Stain::reach does not bound its spans");
        uint64_t* row = target.cells + (target.sy + s->dy) * target.rowCells;
        addDifference<kFixedChannels>(row + x0 * channels, row + x1 * channels, q, runtimeChannels);
    }
    return s;
}

}  // namespace

ExactAccumulator::ExactAccumulator(const Box2i& box, int channels) : box_(box), channels_(channels) {
    if (channels < 1 || channels > kMaxChannels)
        throw std::invalid_argument("ExactAccumulator: channels must be in [1, 16]");
}

void ExactAccumulator::reset(const Box2i& box) {
    clearUnresolved();  // on the old box's layout
    box_ = box;
    if (slopes_) shearFor(slopes_);
}

void ExactAccumulator::clearUnresolved() {
    for (Band& band : bands_) {
        if (band.used) std::fill_n(band.cells.data(), size_t(box_.height()) * cellsPerRow(), uint64_t(0));
        band.used = false;
    }
    for (Sheared& s : sheared_)
        for (ShearedBand& band : s.bands) {
            if (band.used) std::fill_n(band.cells.data(), size_t(box_.height()) * size_t(s.width) * size_t(channels_), uint64_t(0));
            band.used = false;
        }
}

void ExactAccumulator::shearFor(const std::shared_ptr<const std::vector<double>>& slopes) {
    // Only reset() (after clearUnresolved) and a box's first outline get here: every outline of a
    // box shares one slopes table, so no sheared band is in use.
    assert(std::none_of(sheared_.begin(), sheared_.end(), [](const Sheared& s) {
        return std::any_of(s.bands.begin(), s.bands.end(), [](const ShearedBand& b) { return b.used; });
    }));
    if (slopes_ != slopes) sheared_.resize(slopes->size());  // keeps the buffers' memory
    slopes_ = slopes;
    for (size_t d = 0; d < sheared_.size(); ++d) {
        Sheared& s = sheared_[d];
        s.slope = (*slopes)[d];
        // The shift is monotonic in y: its extremes are at the first and last row. Column u
        // lands in [x0, x1] in some row iff u is in [x0 - highest, x1 - lowest].
        const int first = s.shift(box_.y0), last = s.shift(box_.y1 - 1);
        s.uMin = box_.x0 - std::max(first, last);
        s.width = box_.x1 - std::min(first, last) - s.uMin + 1;
    }
}

ExactAccumulator::ShearedBand& ExactAccumulator::shearedBand(Sheared& sheared, int band) {
    ShearedBand& b = sheared.bands[size_t(band)];
    if (b.used) return b;
    b.used = true;
    b.cells.zeros(size_t(box_.height()) * size_t(sheared.width) * size_t(channels_));
    b.firstRow = box_.height();
    b.iLo = sheared.width;
    b.iHi = -1;
    return b;
}

void ExactAccumulator::CellBuffer::Free::operator()(uint64_t* p) const { detail::PixelMemory::deallocate(p); }

uint64_t* ExactAccumulator::CellBuffer::zeros(size_t count) {
    if (count > capacity_) {
        cells_.reset();  // before the new one: peak memory
        capacity_ = 0;
        cells_.reset(static_cast<uint64_t*>(detail::PixelMemory::allocate(count * sizeof(uint64_t))));
        std::fill_n(cells_.get(), count, uint64_t(0));
        capacity_ = count;
    }
    return cells_.get();
}

uint64_t* ExactAccumulator::bandCells(int band) {
    Band& b = bands_[size_t(band)];
    if (b.used) return b.cells.data();
    b.used = true;
    return b.cells.zeros(size_t(box_.height()) * cellsPerRow());
}

template <int kFixedChannels>
void ExactAccumulator::quantiseInto(const float* values, float weight, Quantised& out) const {
    const int channels = kFixedChannels > 0 ? kFixedChannels : channels_;
    out.groups = 0;
    for (int c = 0; c < channels; ++c) {
        const float v = values[c] * weight;
        assert(std::isfinite(v) && "ExactAccumulator: values must be finite");
        if (v == 0) continue;
        const int band = bandOf(v);
        // Exact: a power-of-two scaling to an integer below 2^40.
        groupOf(out, band, channels)[c] = uint64_t(int64_t(double(v) * kScales.quantum[band]));
    }
}

template <int kFixedChannels>
void ExactAccumulator::quantiseNearLargest(const float* values, Quantised& out) const {
    const int channels = kFixedChannels > 0 ? kFixedChannels : channels_;
    float largest = 0;
    for (int c = 0; c < channels; ++c) largest = std::max(largest, std::fabs(values[c]));
    assert(std::isfinite(largest) && "ExactAccumulator: values must be finite");
    const int top = bandOf(largest);
    // 2^16 quanta: rounded to the nearest, a value is within 2^-17 of itself.
    constexpr double kEnoughQuanta = 65536;
    out.groups = 0;
    uint64_t* q = groupOf(out, top, channels);
    for (int c = 0; c < channels; ++c) {
        const double scaled = double(values[c]) * kScales.quantum[top];
        if (std::fabs(scaled) >= kEnoughQuanta) {
            q[c] = uint64_t(int64_t(scaled + std::copysign(0.5, scaled)));
            continue;
        }
        if (values[c] == 0) continue;
        // Too small for the largest's band (so in a lower one): its own, exact, as quantiseInto
        // puts it.
        const int band = bandOf(values[c]);
        groupOf(out, band, channels)[c] = uint64_t(int64_t(double(values[c]) * kScales.quantum[band]));
    }
}

ExactAccumulator::Quantised ExactAccumulator::quantise(const float* values, float weight) const {
    Quantised q;
    quantiseInto<0>(values, weight, q);
    return q;
}

void ExactAccumulator::addSpan(int y, int x0, int x1, const float* values, float weight) {
    Quantised q;
    quantiseInto<0>(values, weight, q);
    addSpan(y, x0, x1, q);
}

void ExactAccumulator::addSpan(int y, int x0, int x1, const Quantised& value) {
    if (y < box_.y0 || y >= box_.y1) return;
    x0 = std::max(x0, box_.x0);
    x1 = std::min(x1, box_.x1);
    if (x0 >= x1) return;
    const size_t row = size_t(y - box_.y0) * cellsPerRow();
    const size_t channels = size_t(channels_);
    for (int g = 0; g < value.groups; ++g) {
        uint64_t* cells = bandCells(value.band[size_t(g)]) + row;
        addDifference<0>(cells + size_t(x0 - box_.x0) * channels,
                         cells + size_t(x1 - box_.x0) * channels,
                         value.q.data() + size_t(g) * channels, channels_);
    }
}

void ExactAccumulator::splat(int cx, int cy, const Stain& stain, const float* values) {
    const int reach = stain.reach;
    if (cx + reach < box_.x0 || cx - reach >= box_.x1 || cy + reach < box_.y0 ||
        cy - reach >= box_.y1)
        return;
    if (std::all_of(values, values + channels_, [](float v) { return v == 0; })) return;

    // Spans are sorted by dy, so the rows inside the box are one contiguous run; most sources
    // of a tile have all their rows inside and need no search.
    const Span* begin = stain.spans.data();
    const Span* end = begin + stain.spans.size();
    auto rowAbove = [](const Span& s, int dy) { return s.dy < dy; };
    const Span* first =
        cy - reach >= box_.y0 ? begin : std::lower_bound(begin, end, box_.y0 - cy, rowAbove);
    const Span* last =
        cy + reach < box_.y1 ? end : std::lower_bound(first, end, box_.y1 - cy, rowAbove);
    const bool clipColumns = cx - reach < box_.x0 || cx + reach >= box_.x1;
    switch (channels_) {
        case 1: return splatSpans<1>(cx, cy, clipColumns, first, last, values);
        case 2: return splatSpans<2>(cx, cy, clipColumns, first, last, values);
        case 3: return splatSpans<3>(cx, cy, clipColumns, first, last, values);
        case 4: return splatSpans<4>(cx, cy, clipColumns, first, last, values);
        // Film RGB + L (+ A), with the coverage channels of normalisation and occlusion.
        case 5: return splatSpans<5>(cx, cy, clipColumns, first, last, values);
        case 6: return splatSpans<6>(cx, cy, clipColumns, first, last, values);
        case 7: return splatSpans<7>(cx, cy, clipColumns, first, last, values);
        default: return splatSpans<0>(cx, cy, clipColumns, first, last, values);
    }
}

template <int kFixedChannels>
void ExactAccumulator::splatSpans(int cx, int cy, bool clipColumns, const Span* first,
                                  const Span* last, const float* values) {
    const int channels = kFixedChannels > 0 ? kFixedChannels : channels_;
    Quantised value;
    // A run of spans with one weight shares one quantised value (a Defocus stain is one run).
    for (const Span* run = first; run != last;) {
        const float weight = run->weight;
        quantiseInto<kFixedChannels>(values, weight, value);
        const Span* runEnd = run;
        if (value.groups == 0)
            while (runEnd != last && runEnd->weight == weight) ++runEnd;
        // One pass per band group (nearly always one) keeps q in registers and the inner loop
        // free of any per-span branch on bands.
        for (int g = 0; g < value.groups; ++g) {
            uint64_t q[kFixedChannels > 0 ? kFixedChannels : kMaxChannels];
            std::copy_n(value.q.data() + g * channels, channels, q);
            const SplatTarget target{bandCells(value.band[size_t(g)]), ptrdiff_t(cellsPerRow()),
                                     cx - box_.x0, cy - box_.y0, box_.width()};
            runEnd = clipColumns ? addRun<kFixedChannels, true>(target, run, last, q, channels)
                                 : addRun<kFixedChannels, false>(target, run, last, q, channels);
        }
        run = runEnd;
    }
}

void ExactAccumulator::splatOutline(int cx, int cy, const StainOutline& outline, const float* values) {
    if (std::all_of(values, values + channels_, [](float v) { return v == 0; })) return;
    if (outline.slopes != slopes_) shearFor(outline.slopes);
    switch (channels_) {
        case 1: return splatEdges<1>(cx, cy, outline, values);
        case 2: return splatEdges<2>(cx, cy, outline, values);
        case 3: return splatEdges<3>(cx, cy, outline, values);
        case 4: return splatEdges<4>(cx, cy, outline, values);
        case 5: return splatEdges<5>(cx, cy, outline, values);
        case 6: return splatEdges<6>(cx, cy, outline, values);
        case 7: return splatEdges<7>(cx, cy, outline, values);
        default: return splatEdges<0>(cx, cy, outline, values);
    }
}

template <int kFixedChannels>
void ExactAccumulator::splatEdges(int cx, int cy, const StainOutline& outline, const float* values) {
    const int channels = kFixedChannels > 0 ? kFixedChannels : channels_;
    Quantised value;
    quantiseNearLargest<kFixedChannels>(values, value);
    // One pass per band group (nearly always one), as splatSpans does.
    for (int g = 0; g < value.groups; ++g)
        splatEdgesOfBand<kFixedChannels>(cx, cy, outline, value.q.data() + g * channels, value.band[size_t(g)], channels);
}

template <int kFixedChannels>
void ExactAccumulator::splatEdgesOfBand(int cx, int cy, const StainOutline& outline, const uint64_t* q, int band,
                                        int runtimeChannels) {
    const int channels = kFixedChannels > 0 ? kFixedChannels : runtimeChannels;
    // Pixel coordinates stay far inside int, so truncation gives ceil without libm's call.
    const auto ceilToInt = [](double x) {
        const int i = int(x);
        return i + (x > i ? 1 : 0);
    };
    // A span's start adds the value, its end subtracts it: an edge of sign -1 does the opposite.
    const auto add = [channels](uint64_t* cell, const uint64_t* value, int sign) {
        if (sign > 0)
            for (int c = 0; c < channels; ++c) cell[c] += value[c];
        else
            for (int c = 0; c < channels; ++c) cell[c] -= value[c];
    };
    for (const OutlineEdge& e : outline.edges) {
        const int y0 = std::max(cy + e.dy0, box_.y0), y1 = std::min(cy + e.dy1, box_.y1);
        if (y0 >= y1) continue;
        if (e.direction < 0) {
            // Each row at its own crossing. Left of the box a span starts at its edge; right
            // of it (column x1 and beyond) nothing is read.
            uint64_t* cells = bandCells(band);
            for (int y = y0; y < y1; ++y) {
                const int x = std::clamp(cx + ceilToInt(e.c + e.slope * (y - cy)), box_.x0, box_.x1);
                add(cells + size_t(y - box_.y0) * cellsPerRow() + size_t(x - box_.x0) * size_t(channels), q, e.sign);
            }
            continue;
        }
        // Row y's crossing is ceil(a + slope * y), a = cx + c - slope * cy; the buffer takes it
        // as ceil(a) + shift(y), within a pixel of it.
        Sheared& s = sheared_[size_t(e.direction)];
        const int i = std::clamp(cx + ceilToInt(e.c - e.slope * cy), s.uMin, s.uMin + s.width - 1) - s.uMin;
        ShearedBand& b = shearedBand(s, band);
        b.iLo = std::min(b.iLo, i);
        b.iHi = std::max(b.iHi, i);
        b.firstRow = std::min(b.firstRow, y0 - box_.y0);
        const size_t rowCells = size_t(s.width) * size_t(channels);
        const auto cell = [&](int row) { return b.cells.data() + size_t(row) * rowCells + size_t(i) * size_t(channels); };
        add(cell(y0 - box_.y0), q, e.sign);
        if (y1 < box_.y1) add(cell(y1 - box_.y0), q, -e.sign);
    }
}

void ExactAccumulator::foldSheared() {
    const size_t channels = size_t(channels_), rowCells = cellsPerRow();
    const int width = box_.width();
    std::vector<uint64_t> running;
    for (Sheared& s : sheared_)
        for (int b = 0; b < kBands; ++b) {
            ShearedBand& band = s.bands[size_t(b)];
            if (!band.used) continue;
            band.used = false;
            uint64_t* rows = bandCells(b);
            // Columns no edge landed in stay 0 all the way down.
            const int lo = band.iLo, hi = band.iHi + 1;
            running.assign(size_t(s.width) * channels, 0);
            for (int y = band.firstRow; y < box_.height(); ++y) {
                uint64_t* in = band.cells.data() + size_t(y) * size_t(s.width) * channels;
                for (size_t k = size_t(lo) * channels; k < size_t(hi) * channels; ++k) {
                    running[k] += in[k];
                    in[k] = 0;  // read once: the buffer is all zeros again for the next tile
                }
                uint64_t* out = rows + size_t(y) * rowCells;
                // Column u = uMin + i lands at x - x0 = i + toBox. Left of the box a span starts at
                // its first column; right of it (the spare last cell) nothing is read. Integer sums:
                // adding the left ones first changes no bit.
                const int toBox = s.uMin + s.shift(box_.y0 + y) - box_.x0;
                const int inside = std::clamp(1 - toBox, lo, hi), right = std::clamp(width - toBox, inside, hi);
                for (int i = lo; i < inside; ++i)
                    for (size_t c = 0; c < channels; ++c) out[c] += running[size_t(i) * channels + c];
                if (right == inside) continue;
                const uint64_t* r = running.data() + size_t(inside) * channels;
                uint64_t* o = out + size_t(inside + toBox) * channels;
                for (size_t k = 0; k < size_t(right - inside) * channels; ++k) o[k] += r[k];
            }
        }
}

void ExactAccumulator::resolve(float* out, size_t pixelStride, size_t rowStride) {
    foldSheared();
    const size_t width = size_t(box_.width()), channels = size_t(channels_);
    const size_t rowCells = cellsPerRow();
    std::vector<double> sum(width * channels);
    std::vector<uint64_t> running(channels);
    for (int y = 0; y < box_.height(); ++y) {
        std::fill(sum.begin(), sum.end(), 0.0);
        // Ascending band order, fixed, so the double rounding is the same in every tile.
        for (int b = 0; b < kBands; ++b) {
            if (!bands_[size_t(b)].used) continue;
            uint64_t* cells = bands_[size_t(b)].cells.data() + size_t(y) * rowCells;
            const double unit = kScales.unit[b];
            std::fill(running.begin(), running.end(), uint64_t(0));
            for (size_t i = 0; i < width * channels; i += channels)
                for (size_t c = 0; c < channels; ++c) {
                    running[c] += cells[i + c];
                    sum[i + c] += double(int64_t(running[c])) * unit;
                }
            std::fill_n(cells, rowCells, uint64_t(0));  // read: all zeros again for the next tile
        }
        float* row = out + size_t(y) * rowStride;
        for (size_t x = 0; x < width; ++x)
            for (size_t c = 0; c < channels; ++c)
                row[x * pixelStride + c] = float(std::clamp(sum[x * channels + c],
                                                            -double(FLT_MAX), double(FLT_MAX)));
    }
    for (Band& band : bands_) band.used = false;
}

}  // namespace filmcomp::kernels
