#pragma once
// Diaphragm (aperture) shapes for photographic depth of field (Pichard et al., WSCG 2005, §3):
// an artist draws the diaphragm as a closed Bezier path, or supplies a mask image; the stain
// rasteriser (stain.h) samples the shape at every blur size.
//
// Coordinates here are *screen* coordinates of the unit square [-1,1]^2: x right, y UP (as an
// artist draws). Image coordinates (y down) only appear once a shape is rasterised into a stain.
#include <cstdint>
#include <vector>

namespace filmcomp::kernels {

struct Vec2 {
    double x = 0, y = 0;
};

// A closed piecewise-cubic Bezier path: points = p0, c0a, c0b, p1, c1a, c1b, p2, ...
// Segment k runs from points[3k] through the control points points[3k+1], points[3k+2] to
// points[3k+3]; the last segment ends at p0, closing the path. So points.size() is a multiple of
// 3 and at least 3 (a single segment from p0 back to p0 is a valid loop).
struct BezierPath {
    std::vector<Vec2> points;
};

// The path as a closed polyline (its first point repeated at the end): every cubic split until
// its control points are within `flatness` (unit coordinates) of the chord, so straight segments
// stay one edge. Precondition: a well-formed path (see ApertureShape::fromBezier).
std::vector<Vec2> flattenPath(const BezierPath& path, double flatness);

// The usual iris. blades >= 3: a regular polygon whose corners lie on the unit circle (the
// "diameter" is measured corner to corner) at angles rotationDeg + k * 360 / blades, so at
// rotation 0 a corner points along +x; positive rotation turns counter-clockwise on screen.
// blades == 0: a circle (8 circular-arc segments, rotationDeg and roundness ignored).
// roundness in [0, 1] bends every blade from a straight chord (0) to the circular arc between its
// corners (1), by linear interpolation of the control points.
// Throws std::invalid_argument for blades 1, 2 or negative, a roundness outside [0, 1] or a
// non-finite rotation.
BezierPath polygonAperture(int blades, double rotationDeg, double roundness);

// An immutable point-in-aperture oracle, built once and then safe to query from many threads.
//
// Both kinds of shape are reduced to straight boundary edges (a Bezier path is flattened to
// within 1e-5 of the curve, i.e. 0.01 px at the largest stain; a mask becomes the vertical
// edges between its runs) and answered by the even-odd rule, so non-convex and self-intersecting
// shapes with several spans per row work. The rule is made exact and consistent between
// inside() and rowCrossings(): edge (a, b) crosses row v iff (a.y <= v) != (b.y <= v), and the
// crossings c0 <= c1 <= ... of a row bound the inside intervals [c0, c1), [c2, c3), ...
// Only the closed unit square is ever inside: a path drawn beyond it is clipped, which keeps
// every stain inside its diameter box (the accumulator's headroom relies on it).
class ApertureShape {
public:
    // Throws std::invalid_argument for a malformed path (see BezierPath), a non-finite point, or
    // a shape with no area (no sample of a 4096 x 4096 grid over the square inside it, e.g.
    // collinear points).
    static ApertureShape fromBezier(const BezierPath& path);
    // Mask row 0 is the TOP of the shape (image convention); the mask is stretched over the
    // square, column i covering u in [-1 + 2i/width, -1 + 2(i+1)/width) and row j covering
    // v in [1 - 2(j+1)/height, 1 - 2j/height): nearest sample, each cell owning its left and
    // bottom edges.
    // Non-zero bytes are inside. Throws std::invalid_argument for a size mismatch, a zero size
    // or a mask without any non-zero byte.
    static ApertureShape fromMask(int width, int height, std::vector<uint8_t> inside);

    // Screen coordinates (y up). False outside [-1,1]^2 and for NaN.
    bool inside(double u, double v) const;

    // Sorted u positions where the boundary crosses row v (unclipped, even count): the inside
    // of the row is [c0, c1) u [c2, c3) u ... intersected with [-1, 1]. Reuses `out`.
    void rowCrossings(double v, std::vector<double>& out) const;

    // The inside as disjoint trapezoids with horizontal bottom and top, clipped to the square:
    // the exact even-odd region of the straight edges, for area coverage (coverageStain). Between
    // two consecutive "events" (edge ends, edge intersections, edges meeting u = +-1) the sorted
    // crossings are linear in v, so each inside interval [c2k, c2k+1) sweeps a trapezoid.
    struct Trapezoid {
        double vBottom, vTop;           // vBottom < vTop
        double leftBottom, leftTop;     // u of the left side at vBottom and vTop
        double rightBottom, rightTop;   // u of the right side
    };
    const std::vector<Trapezoid>& trapezoids() const { return trapezoids_; }

private:
    // A boundary edge that is not horizontal (horizontal edges never cross a row). The crossing
    // at row v is u0 + (v - v0) * dudv, evaluated the same way everywhere.
    struct Edge {
        double u0, v0, v1, dudv;
        bool crosses(double v) const { return (v0 <= v) != (v1 <= v); }
        double crossingAt(double v) const { return u0 + (v - v0) * dudv; }
    };

    struct Segment {
        double u0, v0, u1, v1;
    };
    explicit ApertureShape(const std::vector<Segment>& boundary);
    int bucketOf(double v) const;
    const Edge* bucketBegin(int bucket) const { return edges_.data() + bucketStart_[bucket]; }
    const Edge* bucketEnd(int bucket) const { return edges_.data() + bucketStart_[bucket + 1]; }
    bool hasArea() const;
    std::vector<Trapezoid> decompose(std::vector<Edge> edges) const;  // edges: each once

    // Edges bucketed by rows so a query only visits the edges near its row: bucket k holds (a
    // copy of) every edge whose v range touches [vMin_ + k / bucketScale_, ... + 1 / bucketScale_].
    std::vector<Edge> edges_;
    std::vector<int> bucketStart_;  // bucket k is edges_[bucketStart_[k], bucketStart_[k + 1])
    double vMin_ = 0, vMax_ = 0, bucketScale_ = 0;
    std::vector<Trapezoid> trapezoids_;
};

}  // namespace filmcomp::kernels
