#pragma once
// Integer pixel rectangles. Half-open ([x0, x1) x [y0, y1)) and y-down, like EXR data windows
// and OpenImageIO ROIs, so widths are plain differences and empty boxes need no special case.
#include <filmcomp/api.h>

#include <algorithm>
#include <cstdint>
#include <ostream>

namespace filmcomp {

// a / b rounded towards minus infinity (b > 0): the tile or coarse cell holding coordinate a,
// negative coordinates included.
constexpr int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

struct FILMCOMP_API Box2i {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    constexpr Box2i() = default;
    constexpr Box2i(int ax0, int ay0, int ax1, int ay1) : x0(ax0), y0(ay0), x1(ax1), y1(ay1) {}

    constexpr int width() const { return x1 > x0 ? x1 - x0 : 0; }
    constexpr int height() const { return y1 > y0 ? y1 - y0 : 0; }
    constexpr bool empty() const { return x1 <= x0 || y1 <= y0; }
    constexpr int64_t area() const { return int64_t(width()) * height(); }
    constexpr bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
    constexpr bool contains(const Box2i& b) const {
        return b.empty() || (b.x0 >= x0 && b.x1 <= x1 && b.y0 >= y0 && b.y1 <= y1);
    }
    constexpr Box2i padded(int px, int py) const { return {x0 - px, y0 - py, x1 + px, y1 + py}; }
    constexpr Box2i padded(int p) const { return padded(p, p); }
    constexpr Box2i translated(int dx, int dy) const { return {x0 + dx, y0 + dy, x1 + dx, y1 + dy}; }

    friend constexpr bool operator==(const Box2i& a, const Box2i& b) {
        return (a.empty() && b.empty()) ||
               (a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1);
    }
    friend constexpr bool operator!=(const Box2i& a, const Box2i& b) { return !(a == b); }
};

// Intersection; an empty result is normalised to the zero box so that equality is simple.
constexpr Box2i intersect(const Box2i& a, const Box2i& b) {
    Box2i r{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
    return r.empty() ? Box2i{} : r;
}

// Smallest box holding both; an empty operand does not widen the result.
constexpr Box2i unite(const Box2i& a, const Box2i& b) {
    if (a.empty()) return b;
    if (b.empty()) return a;
    return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

inline std::ostream& operator<<(std::ostream& os, const Box2i& b) {
    return os << "[" << b.x0 << "," << b.y0 << " - " << b.x1 << "," << b.y1 << ")";
}

}  // namespace filmcomp
