#include "nodes/kernels/reference_splat.h"

#include <cstddef>

namespace filmcomp::kernels {

void referenceSplat(double* acc, const Box2i& box, int channels, int cx, int cy,
                    const Stain& stain, const float* values) {
    for (const Span& span : stain.spans) {
        const int y = cy + span.dy;
        for (int x = cx + span.x0; x < cx + span.x1; ++x) {
            if (!box.contains(x, y)) continue;
            double* pixel =
                acc + (size_t(y - box.y0) * size_t(box.width()) + size_t(x - box.x0)) * size_t(channels);
            for (int c = 0; c < channels; ++c) pixel[c] += double(values[c] * span.weight);
        }
    }
}

}  // namespace filmcomp::kernels
