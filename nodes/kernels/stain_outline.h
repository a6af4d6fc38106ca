#pragma once
// quality: fast's stains (issue 16): an aperture as a few straight edges, so that a source's stain
// costs a constant per edge instead of a span per row.
//
// A binary stain is the rows between its boundary crossings: span [x0, x1) of row dy starts
// where the boundary enters the inside and ends where it leaves (stain.h's rule: a pixel is in
// when its centre is). Along one straight edge the crossings of successive rows move by the
// edge's slope, so the accumulator records only where the edge enters and leaves the rows of a
// box, in a difference buffer sheared along that slope; integrating that buffer once per tile
// gives every row's crossing (exact_accumulator.h). Edges of one direction share one buffer, and
// scaling an aperture keeps its directions: a hexagon needs two buffers at every diameter.
//
// Approximation. The sheared buffer rounds a crossing as the sum of two roundings (the edge's
// offset and the row's shift), so about a quarter of the crossings land one pixel off the
// outline's own, as often left as right; the rows are exact, and rows where that could reverse a
// span (under 2 px wide, near a corner) take their exact crossings, so every pixel is lit 0 or 1
// times. Curves are flattened to `flatness`.
#include "nodes/kernels/aperture.h"
#include "nodes/kernels/lens_shape.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace filmcomp::kernels {

// One edge of a stain at one diameter, in pixel offsets from the source (image coordinates,
// y down): it crosses rows dy in [dy0, dy1), row dy at column ceil(c + slope * dy), where a span
// starts (sign +1) or ends (sign -1). `direction` indexes the outline's slopes; -1 marks rows
// added one by one at their exact crossing: a shallow edge (|slope| > kMaxSlope: a sheared
// buffer would be wider than the tile by that factor; it spans few rows, being shallow) and the
// rows near a corner where a span or gap is under 2 px wide (see ApertureOutline::at).
struct OutlineEdge {
    int direction = -1;
    int dy0 = 0, dy1 = 0;
    double c = 0, slope = 0;
    int sign = 1;
};

// A stain as its outline's edges. `slopes` are the aperture's directions (ApertureOutline), the
// same object for every stain of it, so an accumulator sets its sheared buffers up once.
struct StainOutline {
    std::vector<OutlineEdge> edges;
    std::shared_ptr<const std::vector<double>> slopes;
    int reach = 0;  // bounds |dx| and |dy| of every pixel it can light (crossings a pixel off included)
    // What a scatter through it costs, in difference-buffer updates: 2 per sheared edge, 1 per
    // row of a shallow one. Compare with 2 per span of the rasterised stain.
    size_t updates() const;
};

class ApertureOutline {
public:
    static constexpr double kMaxSlope = 4;

    // The path flattened to `flatness` (unit coordinates), or more coarsely, down to its chords,
    // until it has at most `maxDirections` directions: an accumulator integrates one buffer per
    // direction and tile, so a curve's many directions would cost more than they save. Which side
    // of each edge is inside follows the even-odd rule, like ApertureShape's; an edge traversed
    // once each way (the bridge to an inner_radius hole) cancels. Throws std::invalid_argument as
    // ApertureShape::fromBezier does for a malformed path.
    static ApertureOutline fromBezier(const BezierPath& path, double flatness, size_t maxDirections);
    // The vertical edges between a mask's runs (ApertureShape::fromMask's cells), each run of
    // rows with an edge at the same column merged into one edge.
    static ApertureOutline fromMask(const ApertureMask& mask);

    // The stain of `diameter` px; `flipped`: its point reflection (a thin lens's near field).
    // An outline that would cost more than `maxUpdates` (StainOutline::updates) comes back
    // without edges, its spans being the cheaper.
    StainOutline at(double diameter, bool flipped, size_t maxUpdates = SIZE_MAX) const;
    const std::vector<double>& slopes() const { return *slopes_; }

private:
    // In unit coordinates of image orientation (x right, y down), top (smaller y) first.
    struct Edge {
        double xTop, yTop, yBottom, slope;  // slope: dx / dy
        int direction;                      // into slopes_, -1 shallow
        int sign;                           // +1: the inside is to the right
    };
    // Edges (a, b) of closed loops, image orientation: horizontal ones dropped, directions
    // shared. `signs` (+1: the inside is to the right of segment k): given by a mask's runs;
    // null: from the even-odd rule, after removing pairs traversed both ways.
    static ApertureOutline fromSegments(const std::vector<std::pair<Vec2, Vec2>>& segments,
                                        const std::vector<int>* signs);

    std::vector<Edge> edges_;
    std::shared_ptr<const std::vector<double>> slopes_;
};

}  // namespace filmcomp::kernels
