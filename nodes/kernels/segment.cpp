#include "nodes/kernels/segment.h"

#include <cmath>

namespace filmcomp::kernels {

Direction screenDirection(double degrees) {
    const double radians = degrees * 3.14159265358979323846 / 180;
    return {std::cos(radians), -std::sin(radians)};
}

Stain segmentStain(double ax, double ay, double bx, double by, const std::function<float(double t)>& weight) {
    const bool horizontal = std::fabs(bx - ax) >= std::fabs(by - ay);
    const double a = horizontal ? ax : ay, b = horizontal ? bx : by;
    const double a2 = horizontal ? ay : ax, b2 = horizontal ? by : bx;
    const double dir = b >= a ? 1.0 : -1.0;
    std::vector<Span> spans;
    if (a == b) return stainFromSpans(spans);
    // Integer positions m with a <= m < b (or a >= m > b going backwards).
    const long first = long(dir > 0 ? std::ceil(a) : std::floor(a));
    for (long m = first; dir > 0 ? double(m) < b : double(m) > b; m += long(dir)) {
        const double t = (double(m) - a) / (b - a);
        const long minor = std::lround(a2 + t * (b2 - a2));
        const int x = int(horizontal ? m : minor), y = int(horizontal ? minor : m);
        const float w = weight(t);
        // Neighbouring pixels of one row with the same weight become one span.
        if (!spans.empty() && spans.back().dy == y && spans.back().weight == w && spans.back().x1 == x)
            spans.back().x1 = x + 1;
        else if (!spans.empty() && spans.back().dy == y && spans.back().weight == w && spans.back().x0 == x + 1)
            spans.back().x0 = x;
        else
            spans.push_back({y, x, x + 1, w});
    }
    return stainFromSpans(std::move(spans));
}

}  // namespace filmcomp::kernels
