// Scatter speed: a 2048 x 1080 RGB + L frame through a constant hexagon stain, cut into 128 x 128
// output tiles that each own an accumulator (as the engine runs Defocus), on ONE thread.
// Span path (ExactAccumulator) against the brute-force reference (referenceSplat into doubles).
// Reports ms per frame and the time per source pixel.
#include "nodes/kernels/aperture.h"
#include "nodes/kernels/exact_accumulator.h"
#include "nodes/kernels/reference_splat.h"
#include "nodes/kernels/stain.h"

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

using namespace filmcomp;
using namespace filmcomp::kernels;

constexpr int kWidth = 2048, kHeight = 1080, kChannels = 4, kTile = 128;
const Box2i kFrame{0, 0, kWidth, kHeight};

// Random RGB in [0, 1) and its luminance (paper §4) as the fourth channel.
const std::vector<float>& frame() {
    static const std::vector<float> pixels = [] {
        std::vector<float> p(size_t(kWidth) * kHeight * kChannels);
        std::mt19937 rng(2005);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        for (size_t i = 0; i < p.size(); i += kChannels) {
            p[i] = unit(rng), p[i + 1] = unit(rng), p[i + 2] = unit(rng);
            p[i + 3] = 0.3f * p[i] + 0.59f * p[i + 1] + 0.11f * p[i + 2];
        }
        return p;
    }();
    return pixels;
}

const float* sourcePixel(int x, int y) {
    return frame().data() + (size_t(y) * kWidth + size_t(x)) * kChannels;
}

Stain hexagonStain(double diameter) {
    return rasterizeStain(ApertureShape::fromBezier(polygonAperture(6, 0, 0)), diameter);
}

// Calls tileFn(tile, sources) for every output tile, `sources` being the frame pixels whose
// stain can reach the tile.
template <typename TileFn>
void forEachTile(int reach, TileFn&& tileFn) {
    for (int y = 0; y < kHeight; y += kTile)
        for (int x = 0; x < kWidth; x += kTile) {
            const Box2i tile = intersect({x, y, x + kTile, y + kTile}, kFrame);
            tileFn(tile, intersect(tile.padded(reach), kFrame));
        }
}

void reportPerSourcePixel(benchmark::State& state, const Stain& stain) {
    state.counters["per_source_px"] = benchmark::Counter(
        double(kFrame.area()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["stain_px"] = double(stain.pixelCount);
    state.SetLabel("1 thread");
}

void BM_SpanScatter(benchmark::State& state) {
    const Stain stain = hexagonStain(double(state.range(0)));
    std::vector<float> out(frame().size());
    ExactAccumulator acc({0, 0, kTile, kTile}, kChannels);
    for (auto _ : state) {
        forEachTile(stain.reach, [&](const Box2i& tile, const Box2i& sources) {
            acc.reset(tile);
            for (int y = sources.y0; y < sources.y1; ++y)
                for (int x = sources.x0; x < sources.x1; ++x)
                    acc.splat(x, y, stain, sourcePixel(x, y));
            acc.resolve(out.data() + (size_t(tile.y0) * kWidth + size_t(tile.x0)) * kChannels,
                        kChannels, size_t(kWidth) * kChannels);
        });
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    reportPerSourcePixel(state, stain);
}

void BM_ReferenceScatter(benchmark::State& state) {
    const Stain stain = hexagonStain(double(state.range(0)));
    std::vector<float> out(frame().size());
    std::vector<double> acc(size_t(kTile) * kTile * kChannels);
    for (auto _ : state) {
        forEachTile(stain.reach, [&](const Box2i& tile, const Box2i& sources) {
            std::fill(acc.begin(), acc.end(), 0.0);
            for (int y = sources.y0; y < sources.y1; ++y)
                for (int x = sources.x0; x < sources.x1; ++x)
                    referenceSplat(acc.data(), tile, kChannels, x, y, stain, sourcePixel(x, y));
            for (int y = tile.y0; y < tile.y1; ++y)
                for (int x = tile.x0; x < tile.x1; ++x)
                    for (int c = 0; c < kChannels; ++c)
                        out[(size_t(y) * kWidth + size_t(x)) * kChannels + size_t(c)] =
                            float(acc[(size_t(y - tile.y0) * size_t(tile.width()) +
                                       size_t(x - tile.x0)) * kChannels + size_t(c)]);
        });
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    reportPerSourcePixel(state, stain);
}

BENCHMARK(BM_SpanScatter)->ArgName("diameter")->Arg(8)->Arg(16)->Arg(32)->Arg(64)->Arg(128)
    ->Unit(benchmark::kMillisecond)->Iterations(3);
// Brute force grows with the stain area; stop at 64 (about 10 s per frame already).
BENCHMARK(BM_ReferenceScatter)->ArgName("diameter")->Arg(8)->Arg(16)->Arg(32)->Arg(64)
    ->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
