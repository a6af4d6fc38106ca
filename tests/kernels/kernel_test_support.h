#pragma once
// Shared fixtures of the kernel tests: apertures worth testing, random images and the two ways
// of scattering them (the span accumulator and the brute-force reference).
#include <filmcomp/box.h>

#include "nodes/kernels/aperture.h"
#include "nodes/kernels/exact_accumulator.h"
#include "nodes/kernels/reference_splat.h"
#include "nodes/kernels/stain.h"

#include <cmath>
#include <cstddef>
#include <random>
#include <string>
#include <vector>

namespace filmcomp::kernels::kernel_test {

constexpr double kPi = 3.14159265358979323846;

inline ApertureShape polygon(int blades, double rotation = 0, double roundness = 0) {
    return ApertureShape::fromBezier(polygonAperture(blades, rotation, roundness));
}

// Whether the stain covers offset (dx, dy), read naively from its spans.
inline bool covers(const Stain& stain, int dx, int dy) {
    for (const Span& s : stain.spans)
        if (s.dy == dy && dx >= s.x0 && dx < s.x1) return true;
    return false;
}

// A five-pointed star with straight sides (control points on the chords): non-convex, so most
// rows through its arms hold two spans.
inline BezierPath starPath(int points = 5, double innerRadius = 0.4) {
    BezierPath path;
    const int corners = 2 * points;
    auto corner = [&](int k) {
        const double radius = k % 2 == 0 ? 1.0 : innerRadius;
        const double angle = kPi / 2 + k * 2 * kPi / corners;
        return Vec2{radius * std::cos(angle), radius * std::sin(angle)};
    };
    for (int k = 0; k < corners; ++k) {
        const Vec2 a = corner(k), b = corner(k + 1);
        path.points.push_back(a);
        path.points.push_back({a.x + (b.x - a.x) / 3, a.y + (b.y - a.y) / 3});
        path.points.push_back({a.x + 2 * (b.x - a.x) / 3, a.y + 2 * (b.y - a.y) / 3});
    }
    return path;
}

// An annulus mask: a catadioptric-lens aperture, with a hole in the middle.
inline ApertureShape ringMask(int size, double innerRadius, double outerRadius) {
    std::vector<uint8_t> mask(size_t(size) * size_t(size));
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const double u = -1 + (i + 0.5) * 2 / size, v = 1 - (j + 0.5) * 2 / size;
            const double r = std::hypot(u, v);
            mask[size_t(j) * size_t(size) + size_t(i)] = r >= innerRadius && r <= outerRadius;
        }
    return ApertureShape::fromMask(size, size, std::move(mask));
}

// Interleaved float pixels over a box, as the engine's ImageBuffer lays them out.
struct TestImage {
    Box2i box;
    int channels = 0;
    std::vector<float> pixels;

    TestImage(const Box2i& b, int c) : box(b), channels(c), pixels(size_t(b.area()) * size_t(c)) {}
    float* pixel(int x, int y) {
        return pixels.data() + (size_t(y - box.y0) * size_t(box.width()) + size_t(x - box.x0)) *
                                   size_t(channels);
    }
    const float* pixel(int x, int y) const { return const_cast<TestImage*>(this)->pixel(x, y); }
};

// Uniform [0, 1) values with some exact zeros and rare 1e4 highlights.
inline TestImage randomImage(const Box2i& box, int channels, uint32_t seed) {
    TestImage image(box, channels);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (float& v : image.pixels) {
        const float roll = unit(rng);
        v = roll < 0.1f ? 0.0f : roll > 0.995f ? 1e4f : unit(rng);
    }
    return image;
}

// One source of a scatter: its position and its stain.
struct Source {
    int x, y;
    const Stain* stain;
};

inline TestImage scatterExact(const Box2i& box, const TestImage& image,
                              const std::vector<Source>& sources) {
    ExactAccumulator acc(box, image.channels);
    for (const Source& s : sources) acc.splat(s.x, s.y, *s.stain, image.pixel(s.x, s.y));
    TestImage out(box, image.channels);
    acc.resolve(out.pixels.data(), size_t(image.channels),
                size_t(box.width()) * size_t(image.channels));
    return out;
}

inline std::vector<double> scatterReference(const Box2i& box, const TestImage& image,
                                            const std::vector<Source>& sources) {
    std::vector<double> acc(size_t(box.area()) * size_t(image.channels));
    for (const Source& s : sources)
        referenceSplat(acc.data(), box, image.channels, s.x, s.y, *s.stain, image.pixel(s.x, s.y));
    return acc;
}

}  // namespace filmcomp::kernels::kernel_test
