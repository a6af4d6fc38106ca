#include "nodes/defocus_camera.h"

#include "nodes/channels.h"
#include "nodes/film_space.h"
#include "nodes/kernels/film_curve.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace filmcomp::nodes::defocus {

namespace {

// The focus point's depth is the median over this many pixels either side of it: one stray
// depth (a speck, an anti-aliased edge) does not move the focus.
constexpr int kFocusRadius = 2;

// The setup's tint over the image: a floor so that dark areas show their zone too.
constexpr double kSetupFloor = 0.25;

std::string number(double x) {
    std::ostringstream os;
    os << x;
    return os.str();
}

// A lens dimension, checked where it is given (in the file, or by --set settings.camera.KEY).
double positive(const std::string& key, const Value& v) {
    const double x = v.asFiniteNumber();
    if (!(x > 0)) throw Error(key + " must be positive, got " + v.canonical(), v.where);
    return x;
}

double unitsToMetres(const std::string& u) {
    return u == "m" ? 1 : u == "cm" ? 0.01 : u == "mm" ? 0.001 : u == "in" ? 0.0254 : 0.3048;
}

}  // namespace

// ---- Thin lens ------------------------------------------------------------------------------

ThinLens ThinLens::fromMap(const Value& camera, double metresPerUnit, bool focusFromPoint) {
    ThinLens lens;
    lens.metresPerUnit = metresPerUnit;
    bool focal = false, fstop = false, focus = false, sensor = false;
    for (const auto& [key, v] : camera.asMap()) {
        if (key == "focal_length_mm") lens.focalMm = positive(key, v), focal = true;
        else if (key == "fstop") lens.fstop = positive(key, v), fstop = true;
        else if (key == "focus_distance") lens.focus = positive(key, v), focus = true;
        else if (key == "sensor_width_mm") lens.sensorWidthMm = positive(key, v), sensor = true;
        else if (key == "projection") {
            const std::string p = v.isString() ? v.asString() : "";
            if (p != "pinhole" && p != "focused")
                throw Error("unknown projection " + v.str() +
                                " (pinhole: a CG render, the default; focused: a plate shot through the lens)",
                            v.where);
            lens.projection = p == "pinhole" ? Projection::Pinhole : Projection::Focused;
        } else if (key != "shutter")  // the scene camera's shutter is for MotionBlur and Defocus with vectors
            throw Error("unknown camera key '" + key +
                            "' (focal_length_mm, fstop, focus_distance, sensor_width_mm, projection)",
                        v.where);
    }
    // No silent defaults: a lens left half-described would blur by a lens nobody chose.
    std::vector<std::string> missing;
    if (!focal) missing.push_back("focal_length_mm");
    if (!fstop) missing.push_back("fstop");
    if (!focus && !focusFromPoint) missing.push_back("focus_distance (or the node's focus_point)");
    if (!sensor) missing.push_back("sensor_width_mm");
    if (!missing.empty()) throw Error("the camera lacks " + listed(missing), camera.where);
    if (!focusFromPoint) lens.checkFocus(camera.where);
    return lens;
}

void ThinLens::checkFocus(const SourceLocation& where) const {
    const double f = focalMm / 1000, d = focus * metresPerUnit;
    if (f >= d)
        throw Error("the focal length (" + number(f) + " m) must be shorter than the focus distance (" + number(d) +
                        " m): nothing could be in focus",
                    where);
}

double ThinLens::signedDiameter(double depth, double imageWidth) const {
    const double f = focalMm / 1000, d = focus * metresPerUnit;
    const double imageDistanceRatio = projection == Projection::Pinhole ? d : d - f;
    const double scale = f * f / (fstop * imageDistanceRatio) * 1000 / sensorWidthMm * imageWidth;
    if (std::isinf(depth) && depth > 0) return scale;  // the limit z -> infinity
    const double z = depth * metresPerUnit;
    return scale * (z - d) / z;
}

// ---- Curve ----------------------------------------------------------------------------------

double DepthCurve::diameter(double depth) const {
    if (depth <= points.front().first) return points.front().second;
    if (depth >= points.back().first) return points.back().second;
    auto it = std::upper_bound(points.begin(), points.end(), depth,
                               [](double z, const auto& pt) { return z < pt.first; });
    const auto& [z1, d1] = *it;
    const auto& [z0, d0] = *(it - 1);
    return d0 + (d1 - d0) * (depth - z0) / (z1 - z0);
}

std::optional<double> DepthMapping::largestCurveDiameter() const {
    if (!curve_) return std::nullopt;
    double largest = 0;
    for (const auto& point : curve_->points) largest = std::max(largest, std::fabs(point.second));
    return largest;
}

double DepthCurve::focalPlane() const {
    return std::min_element(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.second < b.second; })
        ->first;
}

double DepthToDiameter::signedDiameter(double depth) const {
    if (std::isnan(depth) || (lens && !(depth > 0))) return 0;
    // The range kept sharp is collapsed onto the focal plane: beyond it a depth is read R/2
    // nearer to the plane, so the blur grows from the range's edges and stays continuous.
    if (depth > focalPlane + halfRange) depth -= halfRange;
    else if (depth < focalPlane - halfRange) depth += halfRange;
    else depth = focalPlane;
    if (lens) return lens->signedDiameter(depth, imageWidth);
    return curve->diameter(depth - curveShift);
}

// ---- Parameters -----------------------------------------------------------------------------

DepthMapping::DepthMapping(const NodeParams& p) : id_(p.decl().id), where_(p.decl().where) {
    depthChannel_ = p.has("depth_channel") ? p.string("depth_channel") : "";
    depthChannelWhere_ = p.where("depth_channel");
    depthUnits_ = p.string("depth_units");
    metresPerUnit_ = unitsToMetres(depthUnits_);
    if (const Value* curve = p.find("curve")) {
        const Value* points = curve->find("points");
        if (!points || curve->asMap().size() != 1) p.fail("curve", "expected {points: [[depth, diameter], ...]}");
        DepthCurve c;
        try {
            for (const Value& pt : points->asList()) {
                std::vector<double> zd = pt.asNumbers();
                if (zd.size() != 2 || !std::isfinite(zd[0]) || !std::isfinite(zd[1]) || zd[1] < 0)
                    throw Error("each point is [depth, diameter >= 0]", pt.where);
                if (!c.points.empty() && zd[0] <= c.points.back().first)
                    throw Error("depths must increase from point to point", pt.where);
                c.points.emplace_back(zd[0], zd[1]);
            }
        } catch (const Error& e) {
            throw Error("'curve': " + e.message(), e.where(), id_);
        }
        if (c.points.empty()) p.fail("curve", "needs at least one point");
        curve_ = c;
    }
    if (const Value* point = p.find("focus_point")) {
        const std::vector<double> xy = p.numbers("focus_point");
        if (xy.size() != 2 || !std::isfinite(xy[0]) || !std::isfinite(xy[1]))
            p.fail("focus_point", "expected [x, y], a pixel of the image");
        focusPoint_ = std::array<double, 2>{xy[0], xy[1]};
        focusPointWhere_ = point->where;
    }
    if (const Value* camera = p.find("camera")) {
        if (curve_) p.fail("camera", "give either curve or camera, not both");
        if (camera->isString()) {
            if (camera->asString() != "scene") p.fail("camera", "expected a camera map or 'scene'");
            cameraFromScene_ = true;
        } else {
            if (focusPoint_ && camera->isMap() && camera->find("focus_distance"))
                p.fail("focus_point", "give the camera's focus_distance or focus_point, not both");
            try {
                lens_ = ThinLens::fromMap(*camera, metresPerUnit_, focusPoint_.has_value());
            } catch (const Error& e) {
                throw Error("'camera': " + e.message(), e.where(), id_);
            }
        }
    }
    depthOfField_ = p.number("depth_of_field");
    if (!mapsDepth()) {
        // Without depth there is no focal plane to place or to widen.
        for (const char* key : {"focus_point", "depth_of_field"})
            if (p.has(key)) p.fail(key, std::string(key) + " needs depth: give curve or camera (size is a constant blur)");
    }
    const std::string mode = p.string("depth_mode");
    encoding_.mode = mode == "inverse" ? DepthEncoding::Inverse : mode == "normalised" ? DepthEncoding::Normalised
                                                                                         : DepthEncoding::Z;
    if (encoding_.mode == DepthEncoding::Normalised) {
        if (!p.has("near") || !p.has("far"))
            p.fail("depth_mode", "normalised depth needs near and far (the depths that 0 and 1 stand for)");
        encoding_.near = p.number("near");
        encoding_.far = p.number("far");
        if (!(encoding_.near < encoding_.far))
            p.fail("near", "near (" + number(encoding_.near) + ") must be less than far (" + number(encoding_.far) + ")");
        if ((lens_ || cameraFromScene_) && !(encoding_.near > 0))
            p.fail("near", "with a camera depths are distances from the lens: near must be positive");
    } else {
        for (const char* key : {"near", "far"})
            if (p.has(key)) p.fail(key, std::string(key) + " is for depth_mode: normalised");
    }
}

std::pair<int, int> DepthMapping::focusPixel(const Box2i& window) const {
    // Compared as doubles first: a point far outside would not fit an int.
    const double fx = std::floor((*focusPoint_)[0]), fy = std::floor((*focusPoint_)[1]);
    if (!(fx >= window.x0 && fx < window.x1 && fy >= window.y0 && fy < window.y1)) {
        std::ostringstream os;
        os << "'focus_point': [" << (*focusPoint_)[0] << ", " << (*focusPoint_)[1]
           << "] is outside the image's data window " << window;
        throw Error(os.str(), focusPointWhere_, id_);
    }
    return {int(fx), int(fy)};
}

DepthSource DepthMapping::locate(const ImageInfo& src, const ImageInfo* depthInput) const {
    if (focusPoint_) focusPixel(src.dataWindow);  // found by `validate` too, not only by a render
    // Depth outside its data window would read 0, a depth the artist never gave.
    if (depthInput && !depthInput->dataWindow.contains(src.dataWindow)) {
        std::ostringstream os;
        os << "the depth input's data window " << depthInput->dataWindow << " does not cover the image's "
           << src.dataWindow;
        throw Error(os.str(), where_, id_);
    }
    const int slot = depthInput ? 1 : mapsDepth() ? 0 : -1;
    if (slot < 0) return {};
    const ImageInfo& d = depthInput ? *depthInput : src;
    const std::string wanted = depthChannel_.empty() ? "Z" : depthChannel_;
    const int index = d.channelIndex(wanted);
    if (index >= 0) return {slot, index};
    if (depthChannel_.empty() && slot == 1 && d.channels.size() == 1) return {slot, 0};
    std::string message = noChannel(slot == 1 ? "the depth input" : "curve/camera given but the input", wanted, d);
    if (!depthChannel_.empty()) message += ": depth_channel names the one holding depth";
    else if (slot == 0) message += ": connect depth:, or name the channel holding depth with depth_channel";
    else if (!d.channels.empty())
        message += ": name the channel holding depth with depth_channel, e.g. depth_channel: " + d.channels.front();
    throw Error(message, depthChannelWhere_, id_);
}

DepthToDiameter DepthMapping::resolve(PrepareContext& ctx, const DepthSource& depth) const {
    DepthToDiameter m;
    m.imageWidth = ctx.inputInfo(0).format.width();
    m.encoding = encoding_;
    m.halfRange = depthOfField_ / 2;
    m.lens = lens_;
    m.curve = curve_;
    if (cameraFromScene_) {
        const Value& camera = ctx.settings().camera;
        if (!camera.isMap()) throw Error("camera: scene, but the scene has no settings.camera", where_, id_);
        try {
            m.lens = ThinLens::fromMap(camera, metresPerUnit_, focusPoint_.has_value());
        } catch (const Error& e) {
            throw Error("settings.camera: " + e.message(), e.where());
        }
    }
    if (focusPoint_) {
        const double focus = sampleFocusPoint(ctx, depth, m.lens.has_value());
        std::ostringstream note;
        note << "focus distance " << std::setprecision(4) << focus << " " << depthUnits_ << ", the depth at focus_point ["
             << (*focusPoint_)[0] << ", " << (*focusPoint_)[1] << "]";
        ctx.note(note.str());
        if (m.lens) {
            m.lens->focus = focus;
            try {
                m.lens->checkFocus(focusPointWhere_);
            } catch (const Error& e) {
                throw Error("'focus_point': " + e.message(), e.where(), id_);
            }
        } else {
            m.curveShift = focus - m.curve->focalPlane();
        }
    }
    m.focalPlane = m.lens ? m.lens->focus : m.curve->focalPlane() + m.curveShift;
    return m;
}

double DepthMapping::sampleFocusPoint(PrepareContext& ctx, const DepthSource& depth, bool withLens) const {
    const Box2i window = ctx.inputInfo(0).dataWindow;
    const auto [x, y] = focusPixel(window);
    auto fail = [&](const std::string& message) { throw Error("'focus_point': " + message, focusPointWhere_, id_); };
    // A depth the mapping can focus on: finite, and in front of the lens with one.
    auto usable = [&](double z) { return std::isfinite(z) && (!withLens || z > 0); };
    const Box2i around = intersect(Box2i{x, y, x + 1, y + 1}.padded(kFocusRadius), window);
    const ImageBuffer pixels = ctx.input(size_t(depth.slot), around);
    const double under = encoding_.depth(pixels.pixel(x, y)[depth.index]);
    if (!usable(under))
        fail("the depth under [" + number((*focusPoint_)[0]) + ", " + number((*focusPoint_)[1]) + "] is " + number(under) +
             (withLens ? ": focus on a pixel with a finite positive depth" : ": focus on a pixel with a finite depth"));
    std::vector<double> depths;
    for (int j = around.y0; j < around.y1; ++j)
        for (int i = around.x0; i < around.x1; ++i) {
            const double z = encoding_.depth(pixels.pixel(i, j)[depth.index]);
            if (usable(z)) depths.push_back(z);
        }
    // The lower median: a depth that is there, the nearer of the two middle ones.
    const auto median = depths.begin() + std::ptrdiff_t((depths.size() - 1) / 2);
    std::nth_element(depths.begin(), median, depths.end());
    return *median;
}

std::vector<ParamSpec> DepthMapping::paramSpecs() {
    return {
        ParamSpec::list("focus_point", {},
                        "[x, y]: focus on the depth at this pixel (the image's pixel coordinates: x right, y down, "
                        "pixel (0, 0) at the frame's top left; [x, y] picks the pixel holding it): the lower median of "
                        "the finite depths of the 5 x 5 pixels around it. Replaces the camera's focus_distance; moves a "
                        "curve so its smallest diameter lies there"),
        ParamSpec::number("depth_of_field", 0,
                          "depth range around the focal plane kept sharp (depth units): depths within R/2 of it take "
                          "the focal plane's diameter, farther ones that of a depth R/2 nearer to it")
            .atLeast(0),
        ParamSpec::choice("depth_mode", {"z", "inverse", "normalised"}, "z",
                          "what the depth channel holds: z (distance), inverse (1 / z; 0 is infinitely far), "
                          "normalised (0 = near, 1 = far, linear between)"),
        ParamSpec::number("near", {}, "depth_mode normalised: the depth a value of 0 stands for (depth units)"),
        ParamSpec::number("far", {}, "depth_mode normalised: the depth a value of 1 stands for (depth units)"),
        ParamSpec::choice("output", {"result", "focal_plane_setup"}, "result",
                          "result: the blur; focal_plane_setup: the image's luminance tinted red in front of focus, "
                          "green in focus (stain <= 1 px), blue behind"),
    };
}

// ---- Focal plane setup ----------------------------------------------------------------------

namespace {

// The tint of a pixel: 0 red (in front of focus), 1 green (in focus), 2 blue (behind).
int zoneOf(const DepthToDiameter& m, float value) {
    const double z = m.encoding.depth(value);
    if (std::fabs(m.signedDiameter(z)) <= 1) return 1;
    return z < m.focalPlane ? 0 : 2;
}

// What the image's luminance becomes in the setup: its brightness over a floor, up to white.
double shade(double r, double g, double b) {
    const double y = kPaperLuminance[0] * r + kPaperLuminance[1] * g + kPaperLuminance[2] * b;
    return kSetupFloor + (1 - kSetupFloor) * (y > 0 ? std::min(y, 1.0) : 0.0);  // NaN: the floor
}

class FocalPlaneSetup final : public Node {
public:
    explicit FocalPlaneSetup(const NodeParams& p) : Node(p.decl()), mapping_(p) {
        if (!mapping_.mapsDepth()) p.fail("output", "focal_plane_setup needs depth: give curve or camera");
    }

    std::vector<std::string> inputSlots() const override { return {"in", "depth"}; }
    bool inputOptional(size_t slot) const override { return slot == 1; }
    std::string renderIdentity(const RenderSettings& settings) const override {
        return mapping_.renderIdentity(settings);
    }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        const ImageInfo& src = *in[0];
        if (!src.rgb().valid()) fail("focal_plane_setup tints R, G, B: the input has none " + channelsItHas(src));
        if (isFilmSpace(src)) kernels::FilmCurve::parse(src.metadata.at(kFilmCurveKey));
        mapping_.locate(src, in[1]);
        return src;
    }

    struct SetupPlan : Plan {
        DepthSource depth;
        DepthToDiameter mapping;
        std::optional<kernels::FilmCurve> film;  // film-space input: its curve
        int luminance = -1, alpha = -1;
    };

    PlanPtr prepare(PrepareContext& ctx) const override {
        auto plan = std::make_shared<SetupPlan>();
        const ImageInfo& src = ctx.inputInfo(0);
        plan->depth = mapping_.locate(src, ctx.hasInput(1) ? &ctx.inputInfo(1) : nullptr);
        plan->mapping = mapping_.resolve(ctx, plan->depth);
        if (isFilmSpace(src)) {
            plan->film = kernels::FilmCurve::parse(src.metadata.at(kFilmCurveKey));
            plan->luminance = src.channelIndex(kFilmLuminance);
            plan->alpha = src.channelIndex("A");
        }
        return plan;
    }

    void compute(TileContext& ctx, const Plan& opPlan) const override {
        const SetupPlan& p = planAs<SetupPlan>(opPlan);
        const ImageInfo& info = ctx.inputInfo(0);
        const ImageInfo::Rgb rgb = info.rgb();
        const int rgbIndex[3] = {rgb.r, rgb.g, rgb.b};
        const size_t n = info.channels.size();
        const ImageBuffer src = ctx.input(0, ctx.tile());
        const ImageBuffer depthBuf = p.depth.slot == 1 ? ctx.input(1, ctx.tile()) : ImageBuffer();
        const ImageBuffer& depth = p.depth.slot == 1 ? depthBuf : src;
        ImageBuffer& out = ctx.output();
        const Box2i& tile = ctx.tile();
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const float* s = src.pixel(x, y);
                float* d = out.pixel(x, y);
                std::copy(s, s + n, d);
                double colour[3];
                for (int k = 0; k < 3; ++k) colour[k] = s[rgbIndex[k]];
                double weight = 1;
                if (p.film) {
                    // Film space: shown as FromFilmSpace would decode it, encoded back with weight 1
                    // so that it decodes to the setup's colours exactly.
                    weight = s[p.luminance];
                    const bool lit = weight >= double(FLT_MIN);
                    for (double& c : colour) c = lit ? p.film->invert(c / weight) : 0.0;
                    if (p.alpha >= 0) d[p.alpha] = lit ? float(s[p.alpha] / weight) : 0.f;
                    d[p.luminance] = 1.f;
                }
                const double v = shade(colour[0], colour[1], colour[2]);
                const int zone = zoneOf(p.mapping, depth.pixel(x, y)[p.depth.index]);
                for (int k = 0; k < 3; ++k) {
                    const double c = k == zone ? v : 0.0;
                    d[rgbIndex[k]] = float(p.film ? p.film->apply(c) : c);
                }
            }
    }

private:
    DepthMapping mapping_;
};

}  // namespace

std::unique_ptr<Node> focalPlaneSetup(const NodeParams& p) { return std::make_unique<FocalPlaneSetup>(p); }

}  // namespace filmcomp::nodes::defocus
