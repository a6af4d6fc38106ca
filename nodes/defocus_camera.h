#pragma once
// How Defocus turns a depth into a stain diameter (docs/camera.md): a thin-lens camera (pinhole or
// focused plate) or an artist curve, with Nuke's and Blender's controls around them: a focus
// point sampled from the depth, a depth of field kept sharp, depth given as z, 1 / z or
// normalised. Also Defocus's `output: focal_plane_setup`, the tinted view of where focus lies.
#include <filmcomp/node.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace filmcomp::nodes::defocus {

// What image the plate is, for the stain's scale in its pixels.
enum class Projection {
    Pinhole,  // a CG render: pinhole projection at image distance f
    Focused,  // shot through the focused lens: the sensor at the focus's image distance
};

// Thin-lens camera: diameter_px = f^2 |z - D| / (N z D') * W_px / sensor_width, with D' = D
// (pinhole plate) or D - f (focused plate); f, z, D in metres.
struct ThinLens {
    double focalMm = 0, fstop = 0, sensorWidthMm = 0;
    double focus = 0;  // D, in depth units (0 until a focus point sets it)
    Projection projection = Projection::Pinhole;
    double metresPerUnit = 1;  // depth_units

    // A camera map, complete: every key missing is named in one Error. `focusFromPoint`: a
    // focus_point gives D, so focus_distance is not needed (and is ignored when there).
    static ThinLens fromMap(const Value& camera, double metresPerUnit, bool focusFromPoint);
    // Nothing is in focus unless D > f.
    void checkFocus(const SourceLocation& where) const;
    // Signed: positive behind the focus plane, negative in front (where the stain is inverted).
    double signedDiameter(double depth, double imageWidth) const;
};

// Artist curve: piecewise linear through [depth, diameter] points, constant beyond the ends.
struct DepthCurve {
    std::vector<std::pair<double, double>> points;

    double diameter(double depth) const;
    // Its focal plane: the depth of its smallest diameter (the first, if several points share it).
    double focalPlane() const;
};

// How the depth channel's values read as depth.
struct DepthEncoding {
    enum Mode { Z, Inverse, Normalised } mode = Z;
    double near = 0, far = 0;  // normalised: 0 is near, 1 is far

    double depth(float value) const {
        if (mode == Inverse) return 1.0 / double(value);  // 0 -> +Inf, the far field
        if (mode == Normalised) return near + double(value) * (far - near);
        return value;
    }
};

// One render's mapping, settled in prepare(): the lens (settings.camera's, focused where the
// focus point says) or the curve (moved by it), and the range kept sharp.
struct DepthToDiameter {
    std::optional<ThinLens> lens;
    std::optional<DepthCurve> curve;
    DepthEncoding encoding;
    double focalPlane = 0;  // depth units: the lens's D, or the curve's focal plane
    double curveShift = 0;  // a focus point moves the curve: it is read at depth - curveShift
    double halfRange = 0;   // depth_of_field / 2
    double imageWidth = 0;

    // Signed diameter of a depth (not a raw value: see encoding). NaN, and depth <= 0 with a
    // lens (behind it: no image), are sharp; +Inf is the far-field limit.
    double signedDiameter(double depth) const;
    double signedDiameterOf(float value) const { return signedDiameter(encoding.depth(value)); }
};

// Where depth is for a node: slot 1 (the depth input), 0 (the input itself), -1 (none), and its
// channel's index.
struct DepthSource {
    int slot = -1, index = -1;
};

// What the parameters say; resolved per render into a DepthToDiameter.
class DepthMapping {
public:
    explicit DepthMapping(const NodeParams& p);

    bool mapsDepth() const { return curve_ || lens_ || cameraFromScene_; }
    bool fromSceneCamera() const { return cameraFromScene_; }
    std::string renderIdentity(const RenderSettings& settings) const {
        return cameraFromScene_ ? settings.camera.canonical() : "";
    }
    // Which slot and channel hold depth; checks that the depth covers the image and the focus
    // point lies on it.
    DepthSource locate(const ImageInfo& src, const ImageInfo* depthInput) const;
    // This render's mapping; reads settings.camera and the depth under the focus point.
    DepthToDiameter resolve(PrepareContext& ctx, const DepthSource& depth) const;
    const std::string& depthUnits() const { return depthUnits_; }
    // The largest diameter an artist curve gives (it is constant beyond its ends); none with a
    // camera, whose diameters depend on the depths.
    std::optional<double> largestCurveDiameter() const;

    // Defocus's parameters read here, for its NodeType.
    static std::vector<ParamSpec> paramSpecs();

private:
    // The pixel holding the focus point, which must lie in `window`.
    std::pair<int, int> focusPixel(const Box2i& window) const;
    // The focus point's depth: the lower median of the usable depths around it.
    double sampleFocusPoint(PrepareContext& ctx, const DepthSource& depth, bool withLens) const;

    std::string id_;
    SourceLocation where_;  // the node's
    std::string depthChannel_;          // "" = Z, or the depth input's only channel
    SourceLocation depthChannelWhere_;  // of depth_channel, else of the node
    std::string depthUnits_;
    double metresPerUnit_ = 1;
    std::optional<DepthCurve> curve_;
    std::optional<ThinLens> lens_;
    bool cameraFromScene_ = false;
    DepthEncoding encoding_;
    double depthOfField_ = 0;
    std::optional<std::array<double, 2>> focusPoint_;
    SourceLocation focusPointWhere_;
};

// Defocus with `output: focal_plane_setup`: the plate tinted red in front of focus, green in
// focus, blue behind.
std::unique_ptr<Node> focalPlaneSetup(const NodeParams& p);

}  // namespace filmcomp::nodes::defocus
