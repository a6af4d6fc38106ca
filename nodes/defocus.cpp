#include "nodes/defocus.h"

#include <filmcomp/graph.h>

#include "nodes/channels.h"
#include "nodes/defocus_camera.h"
#include "nodes/film_space.h"
#include "nodes/image_file.h"
#include "nodes/kernels/depth_edges.h"
#include "nodes/kernels/film_curve.h"
#include "nodes/kernels/lens_shape.h"
#include "nodes/kernels/stain.h"
#include "nodes/kernels/swept_stain.h"
#include "nodes/motion_path.h"
#include "nodes/scatter_op.h"

#include <algorithm>
#include <array>
#include <iomanip>
#include <list>
#include <mutex>
#include <sstream>
#include <cfloat>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace filmcomp::nodes {

namespace {

using kernels::ApertureShape;
using kernels::Stain;
using kernels::StainBank;

// quality: preview's number of stain levels, unless `levels` is given.
constexpr int kPreviewLevels = 32;

// ---- Parameters -------------------------------------------------------------------------

// The resolved path of the aperture image, "" when the aperture is not an image.
std::string apertureImageFile(const NodeParams& p) {
    const Value* a = p.find("aperture");
    const Value* image = a && a->isMap() ? a->find("image") : nullptr;
    if (!image) return "";
    NodeDecl fileDecl = p.decl();
    fileDecl.params = {{"file", *image}};
    return NodeParams(fileDecl).path("file");
}

// A mask image: alpha when there is one, else the first channel; > 0.5 is inside. Read a band
// of rows at a time, so only the mask's bytes are held whole. `colour` 0, 1, 2 (`colour: true`,
// whose Value is `colourKey`): the mask is the R, G or B channel instead.
kernels::ApertureMask apertureFromImage(const std::string& file, const SourceLocation& where, int colour,
                                        const Value* colourKey) {
    const ImageFile image(file, "aperture image ", where);
    const OIIO::ImageSpec& spec = image.spec();
    // Stains are at most kMaxStainDiameter px wide: a finer mask changes nothing but the memory
    // and time it takes (and a hostile header could claim any size).
    const int largest = 2 * int(kernels::kMaxStainDiameter);
    if (spec.width > largest || spec.height > largest)
        image.fail("the image is " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                   " pixels, an aperture image is at most " + std::to_string(largest) + " x " + std::to_string(largest));
    int channel = spec.alpha_channel >= 0 ? spec.alpha_channel : 0;
    if (colour >= 0) {
        const std::vector<std::string>& names = image.channels();
        std::string missing;
        for (const char* name : {"R", "G", "B"})
            if (std::find(names.begin(), names.end(), name) == names.end()) missing += (missing.empty() ? "" : ", ") + std::string(name);
        if (!missing.empty())
            throw Error("colour: true takes the aperture image's R, G and B channels as its masks; it has no " + missing,
                        colourKey->where);
        channel = int(std::find(names.begin(), names.end(), std::string(1, "RGB"[colour])) - names.begin());
    }
    const size_t channels = image.channels().size(), width = size_t(spec.width);
    std::vector<uint8_t> inside(width * size_t(spec.height));
    constexpr int kBand = 64;
    std::vector<float> rows(size_t(kBand) * width * channels);
    for (int y0 = 0; y0 < spec.height; y0 += kBand) {
        const int y1 = std::min(y0 + kBand, spec.height);
        image.readRows(spec.y + y0, spec.y + y1, rows.data());
        for (size_t i = 0; i < size_t(y1 - y0) * width; ++i)
            inside[size_t(y0) * width + i] = rows[i * channels + size_t(channel)] > 0.5f;
    }
    return {spec.width, spec.height, std::move(inside)};
}

// The lens character of the outline (`aspect`, `inner_radius`), for any aperture kind.
constexpr double kMaxAspect = 10;
kernels::LensShape readLensShape(const Value& a) {
    kernels::LensShape lens;
    if (const Value* aspect = a.find("aspect")) {
        lens.aspect = aspect->asFiniteNumber();
        if (!(lens.aspect > 0 && lens.aspect <= kMaxAspect))
            throw Error("aspect (stain height / width) must be in (0, 10], got " + aspect->canonical(), aspect->where);
    }
    if (const Value* inner = a.find("inner_radius")) {
        lens.innerRadius = inner->asFiniteNumber();
        if (!(lens.innerRadius >= 0 && lens.innerRadius < 1))
            throw Error("inner_radius (the mirror's obstruction, a fraction of the aperture's radius) must be in "
                        "[0, 1), got " + inner->canonical(),
                        inner->where);
    }
    return lens;
}

// The outline changed by the lens character: a hole that does not fit is the user's
// inner_radius (or aspect) at fault, so the error points there.
template <class Outline>
Outline shaped(const Outline& outline, const kernels::LensShape& lens, const Value& a) {
    try {
        return kernels::withLensShape(outline, lens);
    } catch (const std::invalid_argument& e) {
        const Value* key = a.find("inner_radius") ? a.find("inner_radius") : a.find("aspect");
        throw Error(e.what(), key ? key->where : a.where);
    }
}

// quality: fast's outlines: curves flattened to 1/256 of the radius (0.25 px at 128 px), or
// more coarsely until they need at most 4 directions (a circle: its 8 chords). Only sources
// dimmer than highlights take them (kFastHighlight).
constexpr double kFastFlatness = 1.0 / 256;
constexpr size_t kFastDirections = 4;
// quality: fast scatters sources brighter than this (film space: the plate's luminance; else any
// scattered channel) through their exact spans: the highlights whose bokeh show.
constexpr float kFastHighlight = 1.0f;

// The aperture; `colour` 0, 1, 2: that channel's mask of a colour aperture image (-1 otherwise).
// With `outline`, also its edges for quality: fast.
ApertureShape readAperture(const NodeParams& p, int colour, kernels::ApertureOutline* outline = nullptr) {
    const Value& a = p.value("aperture");
    const auto fromPath = [&](const kernels::BezierPath& path) {
        if (outline) *outline = kernels::ApertureOutline::fromBezier(path, kFastFlatness, kFastDirections);
        return ApertureShape::fromBezier(path);
    };
    try {
        size_t outlineKeys = 0;  // those of bezier / image, which take only the lens keys beside them
        for (const auto& [key, v] : a.asMap()) {
            // readColourAperture() checks that colour comes with an image.
            if (key == "aspect" || key == "inner_radius" || key == "cats_eye" || key == "chromatic_aberration" ||
                key == "colour" || key == "profile")
                continue;
            ++outlineKeys;
            if (key != "blades" && key != "rotation" && key != "roundness" && key != "bezier" && key != "image")
                throw Error("unknown aperture key '" + key +
                                "' (blades, rotation, roundness | bezier | image, colour; aspect, inner_radius, cats_eye, "
                                "chromatic_aberration, profile with any)",
                            v.where);
        }
        const kernels::LensShape lens = readLensShape(a);
        if (const Value* bezier = a.find("bezier")) {
            if (outlineKeys != 1) throw Error("'bezier' stands alone in an aperture (but for aspect, inner_radius, cats_eye, chromatic_aberration, profile)", bezier->where);
            kernels::BezierPath path;
            for (const Value& pt : bezier->asList()) {
                std::vector<double> xy = pt.asNumbers();
                if (xy.size() != 2) throw Error("each Bezier point is [x, y]", pt.where);
                if (std::fabs(xy[0]) > 1 || std::fabs(xy[1]) > 1)
                    throw Error("Bezier points lie in the unit square [-1, 1]^2", pt.where);
                path.points.push_back({xy[0], xy[1]});
            }
            return fromPath(shaped(path, lens, a));
        }
        if (const Value* image = a.find("image")) {
            if (outlineKeys != 1) throw Error("'image' stands alone in an aperture (but for colour, aspect, inner_radius, cats_eye, chromatic_aberration, profile)", image->where);
            const kernels::ApertureMask mask =
                shaped(apertureFromImage(apertureImageFile(p), image->where, colour, a.find("colour")), lens, a);
            if (outline) *outline = kernels::ApertureOutline::fromMask(mask);
            return ApertureShape::fromMask(mask.width, mask.height, mask.inside);
        }
        // A polygon's keys left out keep the default aperture's values.
        const Value* blades = p.mapKey("aperture", "blades");
        const int n = blades->asInt();
        if (n != 0 && n < 3) throw Error("blades must be 0 (a circle) or at least 3", blades->where);
        const Value* roundness = p.mapKey("aperture", "roundness");
        const double r = roundness->asFiniteNumber();
        if (r < 0 || r > 1) throw Error("roundness goes from 0 (straight blades) to 1 (circle)", roundness->where);
        const double rotation = p.mapKey("aperture", "rotation")->asFiniteNumber();
        return fromPath(shaped(kernels::polygonAperture(n, rotation, r), lens, a));
    } catch (const std::invalid_argument& e) {
        p.fail("aperture", e.what());
    } catch (const Error& e) {
        throw Error("'aperture': " + e.message(), e.where().known() ? e.where() : p.where("aperture"), p.decl().id);
    }
}

// `cats_eye` of the aperture map: 0 (none) .. 1 (at the frame's corners the cut circle is a whole
// radius off, leaving a lens half as wide).
double readCatsEye(const NodeParams& p) {
    const Value* amount = p.value("aperture").find("cats_eye");
    if (!amount) return 0;
    const double x = amount->asFiniteNumber();
    if (!(x >= 0 && x <= 1))
        throw Error("'aperture': cats_eye goes from 0 (no vignetting) to 1, got " + amount->canonical(), amount->where,
                    p.decl().id);
    return x;
}

// `chromatic_aberration` of the aperture map: a, the R stain being (1 + a) and the B stain
// (1 - a) times the diameter of the G stain (the source's); 0 = none.
constexpr double kMaxChromaticAberration = 0.5;
double readChromaticAberration(const NodeParams& p) {
    const Value* amount = p.value("aperture").find("chromatic_aberration");
    if (!amount) return 0;
    const double a = amount->asFiniteNumber();
    if (!(std::fabs(a) <= kMaxChromaticAberration))
        throw Error("'aperture': chromatic_aberration (R's stain 1 + a, B's 1 - a times G's) must be in [-0.5, 0.5], got " +
                        amount->canonical(),
                    amount->where, p.decl().id);
    return a;
}

// `colour: true` of the aperture map: the image's R, G and B channels are the masks of their colours.
bool readColourAperture(const NodeParams& p) {
    const Value& a = p.value("aperture");
    const Value* colour = a.find("colour");
    if (!colour || !colour->asBool()) return false;
    if (!a.find("image"))
        throw Error("'aperture': colour: true needs an image (its R, G and B channels are the masks)", colour->where,
                    p.decl().id);
    return true;
}

// `profile` of the aperture map: a preset's name or [[r, w], ...] (stain_profile.h); flat without it.
kernels::StainProfile readProfile(const NodeParams& p) {
    const Value* profile = p.value("aperture").find("profile");
    if (!profile) return {};
    try {
        if (!profile->isList()) return kernels::StainProfile::preset(profile->asString());
        std::vector<kernels::ProfilePoint> points;
        for (const Value& point : profile->asList()) {
            const std::vector<double> rw = point.asNumbers();
            if (rw.size() != 2) throw Error("each profile point is [r, w]", point.where);
            if (!(rw[0] >= 0 && rw[0] <= 1)) throw Error("a profile's r goes from 0 (the centre) to 1 (the outline)", point.where);
            points.push_back({rw[0], rw[1]});
        }
        return kernels::StainProfile::fromPoints(std::move(points));
    } catch (const kernels::BadProfile& e) {
        const bool atPoint = profile->isList() && e.point < profile->asList().size();
        throw Error("'aperture': " + std::string(e.what()), atPoint ? profile->asList()[e.point].where : profile->where,
                    p.decl().id);
    } catch (const Error& e) {
        throw Error("'aperture': " + e.message(), e.where().known() ? e.where() : profile->where, p.decl().id);
    }
}

// The cat's-eye cut stains of one render, shared by its tiles. A source's cut depends only on
// its zone of the frame (up to 32 x 32 px; the offset is that of the zone's centre), so every tile that
// scatters a source gets the same stain, whatever the tiling and thread. The offset points from
// the source towards the frame's centre and grows linearly with the distance, to `amount` radii
// at the corners of the display window (beyond them it stays at `amount`).
class CatsEyeStains {
public:
    CatsEyeStains(double amount, const Box2i& frame)
        : amount_(amount),
          frame_(frame),
          halfDiagonal_(std::hypot(frame.width(), frame.height()) / 2),
          // Zones of at most 1/64 of the half diagonal, so a zone's offset is within 1.1% of the
          // amount of its pixels' own; 32 px at most (4K), as shared stains are what make it cheap.
          zone_(std::clamp(int(halfDiagonal_ / 64), 1, 32)) {}

    struct Key {
        const Stain* stain;  // the bank's, uncut
        int64_t zoneX, zoneY;
        bool operator==(const Key& o) const { return stain == o.stain && zoneX == o.zoneX && zoneY == o.zoneY; }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            const size_t zone = std::hash<int64_t>()(k.zoneX) * 0x9e3779b97f4a7c15ull ^ std::hash<int64_t>()(k.zoneY);
            return std::hash<const void*>()(k.stain) ^ (zone * 0x9e3779b97f4a7c15ull);
        }
    };

    // What one tile's sources have taken already: they go to the shared, locked store once per
    // zone and stain, not once per pixel, so threads do not queue on its lock.
    class TileMemo {
    public:
        explicit TileMemo(CatsEyeStains& shared) : shared_(shared) {}
        const Stain& cut(const Stain& stain, double diameter, int x, int y, bool flipped) {
            const Key key{&stain, shared_.floorDiv(x - shared_.frame_.x0), shared_.floorDiv(y - shared_.frame_.y0)};
            const Stain*& seen = seen_[key];
            if (!seen) seen = &shared_.cut(key, diameter, flipped);
            return *seen;
        }

    private:
        CatsEyeStains& shared_;
        std::unordered_map<Key, const Stain*, KeyHash> seen_;
    };

private:
    const Stain& cut(const Key& key, double diameter, bool flipped) {
        std::lock_guard<std::mutex> lock(mutex_);
        std::unique_ptr<Stain>& made = stains_[key];
        if (!made) {
            kernels::Vec2 offset = offsetOf(key.zoneX, key.zoneY);
            // A stain in front of the focus plane is the point reflection of one behind it: so is its cut.
            if (flipped) offset = {-offset.x, -offset.y};
            made = std::make_unique<Stain>(kernels::cutByCircle(*key.stain, diameter, offset));
        }
        return *made;
    }

    int64_t floorDiv(int64_t v) const { return v >= 0 ? v / zone_ : -((-v + zone_ - 1) / zone_); }

    // From the zone's centre (pixel centres at +0.5) to the frame's centre.
    kernels::Vec2 offsetOf(int64_t zoneX, int64_t zoneY) const {
        const double cx = (double(zoneX) + 0.5) * zone_ - frame_.width() / 2.0;
        const double cy = (double(zoneY) + 0.5) * zone_ - frame_.height() / 2.0;
        const double r = std::hypot(cx, cy) / halfDiagonal_;
        if (!(r > 0)) return {0, 0};
        const double scale = amount_ * std::min(r, 1.0) / (r * halfDiagonal_);
        return {-cx * scale, cy * scale};  // towards the centre; screen y is up
    }

    double amount_;
    Box2i frame_;
    double halfDiagonal_;
    int zone_;  // px
    std::mutex mutex_;
    std::unordered_map<Key, std::unique_ptr<Stain>, KeyHash> stains_;
};

// ---- The node -----------------------------------------------------------------------------

class Defocus final : public ScatterOp {
public:
    explicit Defocus(const NodeParams& p)
        : ScatterOp(p, OrdinaryInput::Normalise),
          apertureFile_(apertureImageFile(p)),
          apertureVersion_(apertureFile_.empty() ? "" : fileVersion(apertureFile_)),
          fast_(quality() == "fast"),
          shape_(readAperture(p, readColourAperture(p) ? 1 : -1, fast_ ? &outline_ : nullptr)),
          apertureKey_(p.value("aperture").canonical() + "|" + apertureVersion_),
          mapping_(p) {
        chromaticAberration_ = readChromaticAberration(p);
        const bool colourAperture = readColourAperture(p);
        // R, G, B through their own stains: a colour image's own masks, each scaled by its aberration.
        if (chromaticAberration_ != 0 || colourAperture)
            for (int c = 0; c < 3; ++c) {
                colourOutlines_.push_back(outline_);
                colourShapes_.push_back(c == 1 || !colourAperture
                                            ? shape_
                                            : readAperture(p, c, fast_ ? &colourOutlines_.back() : nullptr));
            }
        occlusionLayers_ = p.boolean("occlusion") ? p.integer("depth_layers") : 1;
        catsEye_ = readCatsEye(p);
        profile_ = readProfile(p);
        depthEdges_ = kernels::depthEdgesFromName(p.string("depth_edges"));
        stainEdge_ = p.boolean("antialias") ? kernels::StainEdge::Coverage : kernels::StainEdge::Binary;
        // Preview's fewer levels are its own default; levels given are kept.
        levels_ = quality() == "preview" && !p.has("levels") ? kPreviewLevels : p.integer("levels");
        // Diameters from which stains are scattered at 1/2 and 1/4 resolution.
        if (quality() == "multires") coarseFrom_ = {32, 96};
        if (quality() == "preview") coarseFrom_ = {8, 24};
        if (p.has("max_size")) maxSize_ = p.number("max_size");
        if (p.has("size")) size_ = p.number("size");
        mappingLargest_ = mapping_.largestCurveDiameter();
        const bool mapsDepth = mapping_.mapsDepth();
        if (p.has("size") && (mapsDepth || p.has("depth")))
            p.fail("size", "size is the constant diameter used without depth; with depth give curve or camera");
        if (p.has("depth") && !mapsDepth) p.fail("depth", "needs curve or camera to turn depth into a diameter");
        if (!p.has("size") && !mapsDepth) fail("needs size (constant blur) or curve/camera (depth-driven blur)");
        readMotion(p);
        if (fast_) refuseWhatFastCannotHonour(p);
    }

    // Tiles at least twice as wide as the largest stain the parameters ask for (up to 512 px).
    // The scatter handles each source once per tile its stain reaches and cuts the stain's rows
    // at tile columns: with 128-px tiles a 128-px stain is handled in about four tiles. At 4K
    // with stains up to 128 px, 256-px tiles take 28% less Defocus time; with stains up to 64 or
    // 16 px they take 13% and 35% more, so those keep the render's (docs/benchmarks.md).
    int tileSize(int renderTileSize) const override {
        constexpr int kLargestTile = 512;
        std::optional<double> largest = maxSize_;
        if (!largest) largest = mapping_.mapsDepth() ? mappingLargest_ : std::optional<double>(size_);
        if (!largest) return renderTileSize;
        const double widest = *largest * (1 + std::fabs(chromaticAberration_));
        int edge = renderTileSize;
        while (edge < 2 * widest && 2 * edge <= kLargestTile) edge *= 2;
        return edge;
    }

    std::vector<std::string> inputSlots() const override { return {"in", "depth", "vectors"}; }
    std::vector<std::string> filesRead() const override {
        return apertureFile_.empty() ? std::vector<std::string>{} : std::vector<std::string>{apertureFile_};
    }
    bool inputOptional(size_t slot) const override { return slot >= 1; }
    // The aperture image as it was decoded, at construction: tiles made from an older shape
    // must not be found by a graph built after the file changed (whose key has the same live
    // file version).
    std::string renderIdentity(const RenderSettings& settings) const override {
        return mapping_.renderIdentity(settings) + "|" + apertureVersion_;
    }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        const ImageInfo& src = *in[0];
        if (src.channels.empty()) fail("the input has no channels");
        mapping_.locate(src, in[1]);
        return src;
    }

    // Stains of one resolution: the bank, and its point reflections for a camera's near field.
    struct StainSet {
        StainBank bank;
        std::vector<Stain> flipped;  // empty without a lens
        // quality: fast: each level's outline and flipped's, without edges where the level's
        // spans cost less; empty otherwise.
        std::vector<kernels::StainOutline> outlines, flippedOutlines;
        const kernels::StainOutline* outlineOf(int level, bool flip) const {
            if (outlines.empty()) return nullptr;
            const kernels::StainOutline& o = (flip ? flippedOutlines : outlines)[size_t(level)];
            return o.edges.empty() ? nullptr : &o;
        }
        // The smallest level scattered through its outline (levels beyond it are larger, and
        // outlines pay from a size on); bank.levels() when none is.
        int firstOutlinedLevel() const {
            int level = 0;
            while (level < bank.levels() && !outlineOf(level, false)) ++level;
            return level;
        }
    };

    // The stain set of this aperture at `diameter`, from the few kept across renders: the frames of
    // a shot ask for the same ones (unless their depths change the largest stain), and building
    // them is a fixed cost per render (about 0.1 s for 256 levels up to 128 px). `colour` 0, 1, 2:
    // that colour's shape (colourShapes_), -1 the aperture's.
    std::shared_ptr<const StainSet> stainSet(double diameter, bool withLens, bool& kept, int colour = -1) const {
        static std::mutex mutex;
        static std::list<std::pair<std::string, std::shared_ptr<const StainSet>>> recent;  // most recent first
        // A render of a chromatic multires Defocus alone asks for 9 (3 colours x 3 resolutions):
        // room for two such nodes, so a shot's frames find theirs instead of rebuilding one a frame.
        constexpr size_t kKept = 18;
        std::ostringstream key;
        key << apertureKey_ << "|" << std::hexfloat << diameter << "|" << levels_ << "|" << withLens << "|"
            << int(stainEdge_) << "|" << colour << "|" << fast_;
        {
            std::lock_guard<std::mutex> lock(mutex);
            for (auto it = recent.begin(); it != recent.end(); ++it)
                if (it->first == key.str()) {
                    recent.splice(recent.begin(), recent, it);
                    kept = true;
                    return it->second;
                }
        }
        // Built without the lock: another render may build the same set meanwhile, which only
        // costs time.
        StainSet set{StainBank(colour < 0 ? shape_ : colourShapes_[size_t(colour)], diameter, levels_, stainEdge_, profile_),
                     {}, {}, {}};
        if (withLens) set.flipped = flipAll(set.bank);
        if (fast_) addOutlines(set, colour < 0 ? outline_ : colourOutlines_[size_t(colour)], withLens);
        auto made = std::make_shared<const StainSet>(std::move(set));
        std::lock_guard<std::mutex> lock(mutex);
        recent.emplace_front(key.str(), made);
        if (recent.size() > kKept) recent.pop_back();
        kept = false;
        return made;
    }

    // What this render's frame asks for: where depth is, the lens, the stains, the layers.
    struct DefocusPlan : ScatterPlan {
        int depthSlot = -1, depthIndex = -1;  // -1: no depth (constant size)
        defocus::DepthToDiameter map;         // depth -> diameter: the lens (the node's, or settings.camera's) or curve
        using StainSets = std::array<std::shared_ptr<const StainSet>, StainField::kResolutions>;
        StainSets stainSets;  // null: not used
        std::array<StainSets, 3> colourSets;  // per colour pass (R, G, B) when perColour; G's are stainSets
        const StainBank* bank = nullptr;  // stainSets[0]->bank: levels and full-resolution stains
        int layers = 1;
        double layerFrom = 0, layerTo = 1;  // layer coordinates of the farthest and nearest depth
        std::shared_ptr<CatsEyeStains> catsEye;  // null: no optical vignetting
        // Motion (a vectors input with some path longer than a pixel): every stain swept along its source's path.
        bool moving = false;
        Shutter shutter;
        int u = -1, v = -1;  // the vector channels
        int pathReach = 0;   // the longest path's reach, px at full resolution
        int luminanceChannel = -1;  // film space: the input's film.L (quality: fast's highlights)
        bool outlines = false;      // quality: fast, and some level is scattered through its outline
        bool depthDriven() const { return depthSlot >= 0; }
    };

    PlanPtr prepare(PrepareContext& ctx) const override {
        auto plan = std::make_shared<DefocusPlan>();
        DefocusPlan& p = *plan;
        const ImageInfo& src = ctx.inputInfo(0);
        resolveDepthAndChannels(ctx, p);
        if (p.filmSpace) p.luminanceChannel = src.channelIndex(kFilmLuminance);
        if (!colourShapes_.empty())
            scatterPerColour(p, src, chromaticAberration_ != 0 ? "aperture: chromatic_aberration" : "aperture: colour");
        if (p.depthDriven()) p.map = mapping_.resolve(ctx, {p.depthSlot, p.depthIndex});
        double maxDiameter = size_;
        if (p.depthDriven()) {
            // One pass over the frame's depths: the largest diameter of each cell, of the frame
            // (the default max_size) and the depth range the occlusion layers divide.
            p.cells = ReachGrid(src.dataWindow);
            double largest = 0;
            double nearest = INFINITY, farthest = -INFINITY;
            // What the camera produced, for render -v: the diameters' range and the depths in focus.
            double smallest = INFINITY, sharpNearest = INFINITY, sharpFarthest = -INFINITY;
            scanInput(ctx, size_t(p.depthSlot), [&](int x, int y, const float* px) {
                const double z = p.map.encoding.depth(px[p.depthIndex]);
                const double diameter = std::fabs(p.map.signedDiameter(z));
                // With depth in the image itself its values are seen too; else they are not.
                p.cells.add(x, y, diameter, p.depthSlot == 0 && scatteredFinite(p, px));
                if (depthEdges_ != kernels::DepthEdges::None) addToNeighbourCells(p.cells, src.dataWindow, x, y, diameter);
                largest = std::max(largest, diameter);
                smallest = std::min(smallest, diameter);
                if (std::isfinite(z) && (!p.map.lens || z > 0)) {
                    nearest = std::min(nearest, z);
                    farthest = std::max(farthest, z);
                    if (diameter <= 1) sharpNearest = std::min(sharpNearest, z), sharpFarthest = std::max(sharpFarthest, z);
                }
            });
            ctx.note(producedNote(smallest, largest, sharpNearest, sharpFarthest));
            if (occlusionLayers_ > 1 && nearest < farthest) {
                p.layers = occlusionLayers_;
                p.layerFrom = layerCoordinate(p, farthest);
                p.layerTo = layerCoordinate(p, nearest);
            }
            maxDiameter = maxSize_ ? *maxSize_ : largest;
            if (maxDiameter > kernels::kMaxStainDiameter) {
                ctx.note("stains clamped to the " + std::to_string(int(kernels::kMaxStainDiameter)) +
                         " px maximum (the depths ask for " + std::to_string(int(maxDiameter)) + " px)");
                maxDiameter = kernels::kMaxStainDiameter;
            }
        }
        // The widest colour's stains must fit too.
        const double widest = 1 + std::fabs(chromaticAberration_);
        if (maxDiameter * widest > kernels::kMaxStainDiameter) {
            maxDiameter = kernels::kMaxStainDiameter / widest;
            ctx.note("stains clamped so that chromatic_aberration's widest fits the " +
                     std::to_string(int(kernels::kMaxStainDiameter)) + " px maximum");
        }
        for (int shift = 0; shift <= StainField::kMaxScaleShift; ++shift) {
            const double from = shift > 0 ? coarseFrom_[size_t(shift - 1)] : 0;
            if (shift > 0 && (from <= 0 || from > maxDiameter)) continue;
            // In front of the focus plane a thin lens images the aperture upside down (point-reflected).
            bool kept = false;
            const double diameter = maxDiameter / double(1 << shift);
            p.stainSets[size_t(shift)] = stainSet(diameter, p.map.lens.has_value(), kept);
            if (kept && shift == 0) ctx.note("stains kept from an earlier render");
            // A colour's level i is G's level i scaled by its aberration: a source takes the same
            // levels (and blend) in every colour.
            for (int c = 0; c < 3 && p.perColour; ++c)
                p.colourSets[size_t(c)][size_t(shift)] =
                    c == 1 ? p.stainSets[size_t(shift)]
                           : stainSet(diameter * colourScale(c), p.map.lens.has_value(), kept, c);
        }
        p.bank = &p.stainSets[0]->bank;
        if (fast_) {
            ctx.note(fastNote(*p.stainSets[0]));
            for (const DefocusPlan::StainSets* sets : passSets(p))
                for (const auto& set : *sets)
                    p.outlines = p.outlines || (set && set->firstOutlinedLevel() < set->bank.levels());
        }
        if (catsEye_ > 0) p.catsEye = std::make_shared<CatsEyeStains>(catsEye_, src.format);
        // Coarse stains land on a cell up to 2^shift px from their source and are read back
        // bilinearly: the reach grows by 3 coarse cells.
        p.reach = 0;
        for (const DefocusPlan::StainSets* sets : passSets(p)) {
            p.reach = std::max(p.reach, (*sets)[0]->bank.maxReach());
            for (int shift = 1; shift <= StainField::kMaxScaleShift; ++shift)
                if ((*sets)[size_t(shift)])
                    p.reach = std::max(p.reach, ((*sets)[size_t(shift)]->bank.maxReach() + 3) << shift);
        }
        const bool stainsReach = p.reach > 0;
        prepareMotion(ctx, p);
        if (p.depthDriven() && !p.moving) resolveCells(p);
        if (!stainsReach && !p.moving) {
            std::ostringstream largest;
            largest << std::setprecision(3) << maxDiameter;
            ctx.note(p.depthDriven() ? "every depth is within the depth of field (largest stain " + largest.str() +
                                           " px), skipped"
                                     : "stain size " + largest.str() + " px is a single pixel, skipped");
        }
        return plan;
    }

    // A source's depth-edge rule looks at its 3 x 3 neighbourhood: depth and colour one pixel
    // beyond the sources. The ring's own rule sees fewer neighbours, but its stains cannot reach
    // the tile (the cells' reach counts their neighbours' depths, see prepare()).
    Box2i inputRegion(size_t slot, const Box2i& tile, const Plan& plan) const override {
        const Box2i sources = ScatterOp::inputRegion(slot, tile, plan);
        const bool edges = depthEdges_ != kernels::DepthEdges::None && planAs<DefocusPlan>(plan).depthDriven();
        return edges ? sources.padded(1) : sources;
    }

    void stains(TileContext& ctx, const Plan& opPlan, const ImageBuffer& src, StainField& field) const override {
        const DefocusPlan& p = planAs<DefocusPlan>(opPlan);
        const Box2i& region = field.region;
        const bool coarse = p.stainSets[1] != nullptr;
        if (coarse) field.scaleShift.assign(field.perPixel.size(), 0);
        std::optional<CatsEyeStains::TileMemo> catsEye;
        if (p.catsEye) catsEye.emplace(*p.catsEye);
        if (p.outlines) field.outline.assign(field.perPixel.size(), nullptr);
        // quality: fast keeps the spans of highlights: their bokeh are what the eye sees, a pixel
        // off on their rims is what PSNR and IoU against exact measure, and they are few.
        const auto isHighlight = [&](size_t i) {
            const float* px = src.pixel(region.x0 + int(i % size_t(region.width())), region.y0 + int(i / size_t(region.width())));
            if (p.luminanceChannel >= 0) return px[p.luminanceChannel] > kFastHighlight;
            return std::any_of(p.scattered.begin(), p.scattered.end(), [&](int c) { return px[c] > kFastHighlight; });
        };
        auto assign = [&](size_t i, double signedDiameter) {
            const kernels::LevelBlend blend = p.bank->blendFor(std::fabs(signedDiameter));
            // Hot: once per source pixel per tile, so the level's diameter is looked up only when
            // a coarse resolution could take it. A blend scatters both levels at the lower's.
            const int shift = coarse ? shiftOf(p, blend.level) : 0;
            const StainSet& set = *(field.colour < 0 ? p.stainSets : p.colourSets[size_t(field.colour)])[size_t(shift)];
            const bool flipped = signedDiameter < 0 && !set.flipped.empty();
            auto stainOf = [&](int level) -> const Stain& {
                const Stain& stain = flipped ? set.flipped[size_t(level)] : set.bank.stain(level);
                if (!catsEye) return stain;
                const int x = region.x0 + int(i % size_t(region.width())), y = region.y0 + int(i / size_t(region.width()));
                return catsEye->cut(stain, set.bank.diameter(level), x, y, flipped);
            };
            const Stain& lower = stainOf(blend.level);
            field.perPixel[i] = &lower;
            if (!field.outline.empty())
                if (const kernels::StainOutline* outline = set.outlineOf(blend.level, flipped))
                    if (!isHighlight(i)) field.outline[i] = outline;
            // Two single-pixel levels blend to the pixel itself: left unblended, in-focus tiles pass through.
            if (blend.next > 0 && !(kernels::isIdentity(lower) && kernels::isIdentity(stainOf(blend.level + 1))))
                field.blendInto(i, stainOf(blend.level + 1), blend.next);
            if (coarse) field.scaleShift[i] = uint8_t(shift);
        };
        if (!p.depthDriven()) {
            for (size_t i = 0; i < field.perPixel.size(); ++i) assign(i, size_);
            if (p.moving) sweep(ctx, p, field);
            return;
        }
        const ImageBuffer depthBuf = p.depthSlot == 0 ? ImageBuffer() : ctx.input(size_t(p.depthSlot), region);
        const ImageBuffer& depth = p.depthSlot == 0 ? src : depthBuf;
        if (p.layers > 1) {
            field.layers = p.layers;
            field.layer.assign(field.perPixel.size(), 0);
        }
        const DepthChoice chosen = depthSources(ctx, p, src, depth, region);
        for (size_t i = 0; i < field.perPixel.size(); ++i) {
            const size_t j = chosen.from.empty() ? i : chosen.from[i];
            const int w = region.width();
            const float z = depth.pixel(region.x0 + int(j % size_t(w)), region.y0 + int(j / size_t(w)))[p.depthIndex];
            // The rule already knows every pixel's diameter: the same number signedDiameter gives.
            assign(i, chosen.diameter.empty() ? signedDiameter(p, z) : chosen.diameter[j]);
            if (p.layers > 1) field.layer[i] = uint8_t(layerOf(p, z));
        }
        if (p.moving) sweep(ctx, p, field);
    }

private:
    // quality: fast scatters the paper's binary, flat stains through their outlines: a parameter
    // asking for more is an error, never a quiet fallback.
    void refuseWhatFastCannotHonour(const NodeParams& p) const {
        const std::string why = " needs quality: exact (or multires, preview); quality: fast scatters flat, binary "
                                "stains through their outlines";
        if (stainEdge_ == kernels::StainEdge::Coverage) p.fail("antialias", "antialias: true" + why);
        if (p.has("vectors")) p.fail("vectors", "motion along vectors" + why);
        const Value& a = p.value("aperture");
        if (!profile_.isFlat()) throw Error("'aperture': a profile" + why, a.find("profile")->where, p.decl().id);
        if (catsEye_ > 0) throw Error("'aperture': cats_eye" + why, a.find("cats_eye")->where, p.decl().id);
    }

    // For render -v and --stats: "quality fast: stains from 21.5 px through their outline (2 edge
    // directions); highlights keep their spans".
    std::string fastNote(const StainSet& set) const {
        std::ostringstream os;
        os << std::setprecision(3) << "quality fast: ";
        const int level = set.firstOutlinedLevel();
        if (level == set.bank.levels()) os << "every stain is small enough for its spans";
        else
            os << "stains from " << set.bank.diameter(level) << " px through their outline (" << outline_.slopes().size()
               << " edge directions)";
        os << "; highlights (luminance > " << kFastHighlight << ") keep their spans";
        return os.str();
    }

    // Each level's outline where it costs less than the level's spans (the default hexagon: from
    // about 24 px on), the level's reach widened to cover it.
    static void addOutlines(StainSet& set, const kernels::ApertureOutline& shape, bool withLens) {
        for (int level = 0; level < set.bank.levels(); ++level) {
            const double diameter = set.bank.diameter(level);
            const size_t spanUpdates = 2 * set.bank.stain(level).spans.size();
            // Worth it while kOutlineCost * (updates + directions) < spanUpdates, so never with
            // more updates than this.
            const size_t budget = spanUpdates / kOutlineCost > shape.slopes().size()
                                      ? spanUpdates / kOutlineCost - shape.slopes().size()
                                      : 0;
            kernels::StainOutline outline = shape.at(diameter, false, budget);
            kernels::StainOutline flipped = withLens ? shape.at(diameter, true, budget) : kernels::StainOutline{};
            if (!outline.edges.empty() && kOutlineCost * (outline.updates() + shape.slopes().size()) < spanUpdates) {
                set.bank.widenReach(level, std::max(outline.reach, flipped.reach));
                if (withLens) set.flipped[size_t(level)].reach = std::max(set.bank.stain(level).reach, set.flipped[size_t(level)].reach);
            } else {
                outline.edges.clear();
                flipped.edges.clear();
            }
            set.outlines.push_back(std::move(outline));
            if (withLens) set.flippedOutlines.push_back(std::move(flipped));
        }
    }
    // An outline's update costs about 4 span updates (it lands in a buffer sheared along its
    // edge, not in the row the last one touched), and so does each direction's integration once
    // per tile, shared by the tile's sources (measured at 128-px stains, docs/benchmarks.md).
    static constexpr size_t kOutlineCost = 4;

    // `vectors`, `vector_channels`, `shutter`: the two keys only mean something with vectors.
    void readMotion(const NodeParams& p) {
        if (!p.has("vectors")) {
            for (const char* key : {"vector_channels", "shutter"})
                if (p.has(key)) p.fail(key, std::string(key) + " needs vectors (the motion to sweep the stains along)");
            return;
        }
        vectorChannels_ = readVectorChannels(p);
        const Value* camera = p.find("camera");
        shutterFromScene_ = camera && camera->isString() && camera->asString() == "scene" && !p.has("shutter");
        shutter_ = p.at("shutter", [&] { return readShutter(p.value("shutter")); });
    }

    // The shutter (the node's, or settings.camera's with camera: scene), the vector channels and
    // the longest path of the frame. Paths are shortened so a swept stain reaches at most
    // kMaxSweptReach px: the exact accumulator's headroom holds 2 * (2 * 1000 + 1)^2 < 2^23
    // contributions per pixel (exact_accumulator.h; 2: an antialias blend splats a source twice). The per-cell reach grid is dropped: a cell's reach would
    // be its largest stain plus its longest path, which one measure per cell cannot say; every
    // tile reads as far as the frame's largest swept stain (docs/defocus_motion.md).
    void prepareMotion(PrepareContext& ctx, DefocusPlan& p) const {
        if (!ctx.hasInput(2)) return;
        p.shutter = shutter_;
        if (shutterFromScene_)
            if (const Value* s = ctx.settings().camera.find("shutter")) p.shutter = readShutter(*s);
        const std::string missing = findVectorChannels(ctx.inputInfo(2), vectorChannels_, p.u, p.v);
        if (!missing.empty()) fail(missing);
        double longest = 0;
        scanInput(ctx, 2, [&](int, int, const float* px) {
            const double speed = std::hypot(double(px[p.u]), double(px[p.v]));
            if (std::isfinite(speed)) longest = std::max(longest, speed);  // broken vectors: no motion
        });
        constexpr int kMaxSweptReach = 1000;
        p.pathReach = std::min(pathReach(p.shutter, longest), std::max(1, kMaxSweptReach - p.reach));
        if (pathReach(p.shutter, longest) == 0) {
            ctx.note("every path is shorter than a pixel: no motion, the stains alone");
            return;
        }
        p.moving = true;
        p.cells = ReachGrid();
        // A coarse path is shortened to pathReach >> shift, rounded up by a coarse pixel.
        p.reach += p.pathReach + (1 << StainField::kMaxScaleShift);
    }

    // Each source's stain (and its blend's) swept along the path the source travels. A source
    // whose path is under a pixel keeps its stain. Coarse sources move in coarse pixels. Shared
    // per tile: one path per distinct rasterised path (a renderer's vectors differ in their
    // last bits from pixel to pixel, but rasterise to few paths), one swept stain per (stain,
    // path): so the swept stains held grow with the distinct paths, not with the pixels.
    void sweep(TileContext& ctx, const DefocusPlan& p, StainField& field) const {
        const Box2i& region = field.region;
        const ImageBuffer vectors = ctx.input(2, region);
        struct PairHash {
            size_t operator()(const std::pair<const void*, const void*>& k) const {
                return std::hash<const void*>()(k.first) * 0x9e3779b97f4a7c15ull ^ std::hash<const void*>()(k.second);
            }
        };
        std::unordered_map<uint64_t, const Stain*> paths[StainField::kResolutions];  // by the vector's bits
        std::unordered_map<std::string, const Stain*> distinct;  // by the path's spans
        const auto intern = [&](kernels::Stain path) -> const Stain* {
            std::string key;
            for (const kernels::Span& span : path.spans) {
                const int cells[3] = {span.dy, span.x0, span.x1};
                key.append(reinterpret_cast<const char*>(cells), sizeof cells);
            }
            const Stain*& kept = distinct[key];
            if (!kept) kept = &field.keep(std::move(path));
            return kept;
        };
        std::unordered_map<std::pair<const void*, const void*>, const Stain*, PairHash> swept;
        const auto sweptAlong = [&](const Stain* stain, const Stain& path) {
            const Stain*& made = swept[{stain, &path}];
            if (!made) made = &field.keep(kernels::sweptStain(*stain, path));
            return made;
        };
        size_t i = 0;
        for (int y = region.y0; y < region.y1; ++y)
            for (int x = region.x0; x < region.x1; ++x, ++i) {
                const PixelMotion m = pixelMotion(vectors.pixel(x, y), p.u, p.v);
                const int shift = field.scaleShift.empty() ? 0 : field.scaleShift[i];
                const Stain*& path = paths[shift][m.key];
                if (!path) {
                    const double scale = 1.0 / double(1 << shift);
                    // +v is up on screen.
                    path = intern(pathStain(p.shutter, m.u * scale, -double(m.v) * scale, p.pathReach * scale));
                }
                if (path->pixelCount <= 1) continue;
                field.perPixel[i] = sweptAlong(field.perPixel[i], *path);
                if (!field.blend.empty() && field.blend[i].next) field.blend[i].next = sweptAlong(field.blend[i].next, *path);
            }
    }

    // Where each source of `region` takes its depth from (an index into the region), by the
    // depth_edges rule, and the signed diameter of every pixel's own depth. Both empty without
    // a rule: every source keeps its depth.
    struct DepthChoice {
        std::vector<uint32_t> from;
        std::vector<double> diameter;
    };
    DepthChoice depthSources(const TileContext& ctx, const DefocusPlan& p, const ImageBuffer& src,
                             const ImageBuffer& depth, const Box2i& region) const {
        if (depthEdges_ == kernels::DepthEdges::None) return {};
        kernels::EdgePixels px;
        px.width = region.width();
        px.height = region.height();
        px.nearness.reserve(size_t(region.area()));
        px.diameter.reserve(size_t(region.area()));
        for (int y = region.y0; y < region.y1; ++y)
            for (int x = region.x0; x < region.x1; ++x) {
                const float value = depth.pixel(x, y)[p.depthIndex];
                const double z = p.map.encoding.depth(value);
                // Nearer is larger: disparity with a lens (no depth behind it), -z on a curve.
                px.nearness.push_back(std::isnan(z) ? NAN : p.map.lens ? (z > 0 ? 1.0 / z : NAN) : -z);
                px.diameter.push_back(signedDiameter(p, value));
            }
        const auto at = [&](size_t i) {
            return src.pixel(region.x0 + int(i % size_t(px.width)), region.y0 + int(i / size_t(px.width)));
        };
        const ImageInfo& in = ctx.inputInfo(0);
        const int weight = in.channelIndex(kFilmLuminance);
        if (!p.filmSpace || weight < 0) {
            px.channels = int(p.scattered.size());
            px.colour = [&](size_t i, float* c) {
                for (int k : p.scattered) *c++ = at(i)[k];
            };
            return {kernels::depthSources(depthEdges_, px), std::move(px.diameter)};
        }
        // Film space holds L * F(I) (ToFilmSpace): an edge mixes the plate's I linearly, not these.
        const kernels::FilmCurve curve = kernels::FilmCurve::parse(in.metadata.at(kFilmCurveKey));
        std::vector<int> rgb;
        for (const char* name : {"R", "G", "B"})
            if (in.channelIndex(name) >= 0) rgb.push_back(in.channelIndex(name));
        px.channels = int(rgb.size());
        px.colour = [&](size_t i, float* c) {
            const float* v = at(i);
            for (int k : rgb) {
                const double f = double(v[k]) / v[weight];
                *c++ = std::isfinite(f) ? float(curve.invert(f)) : NAN;  // L = 0: no colour
            }
        };
        return {kernels::depthSources(depthEdges_, px), std::move(px.diameter)};
    }

    // A source on a cell's border may take the depth of a neighbour in the next cell: that cell
    // must reach as far as this source's stain too.
    static void addToNeighbourCells(ReachGrid& cells, const Box2i& window, int x, int y, double diameter) {
        const auto onBorder = [](int offset) { return offset % ReachGrid::kCell == 0 || offset % ReachGrid::kCell == ReachGrid::kCell - 1; };
        if (!onBorder(x - window.x0) && !onBorder(y - window.y0)) return;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (dx != 0 || dy != 0) cells.add(x + dx, y + dy, diameter, true);
    }

    // The stain sets of each colour pass: the one set, or R's, G's and B's.
    static std::vector<const DefocusPlan::StainSets*> passSets(const DefocusPlan& p) {
        if (!p.perColour) return {&p.stainSets};
        return {&p.colourSets[0], &p.colourSets[1], &p.colourSets[2]};
    }
    // A colour's stain diameter over the source's: R (1 + a), G 1, B (1 - a).
    double colourScale(int colour) const { return 1 + chromaticAberration_ * (1 - colour); }

    // The resolution a level's stains are scattered at.
    int shiftOf(const DefocusPlan& p, int level) const {
        int shift = 0;
        for (int k = 1; k <= StainField::kMaxScaleShift; ++k)
            if (p.stainSets[size_t(k)] && p.bank->diameter(level) >= coarseFrom_[size_t(k - 1)]) shift = k;
        return shift;
    }

    // Each cell's reach from its largest diameter. A cell's pixels take levels up to that of its
    // largest diameter (blendFor grows with the diameter), so it reaches as far as the farthest
    // of those levels' stains, coarse ones by 3 cells more (see reach above). A blend reaches as
    // far as its upper level: scattered at the lower's resolution, which reaches no farther.
    void resolveCells(DefocusPlan& p) const {
        std::vector<ReachGrid::CellStains> upTo(size_t(p.bank->levels()));
        ReachGrid::CellStains widest;
        for (int level = 0; level < p.bank->levels(); ++level) {
            const int shift = shiftOf(p, level);
            for (const DefocusPlan::StainSets* sets : passSets(p)) {
                const Stain& stain = (*sets)[size_t(shift)]->bank.stain(level);
                widest.reach = std::max(widest.reach, shift == 0 ? stain.reach : (stain.reach + 3) << shift);
                widest.identity = widest.identity && shift == 0 && kernels::isIdentity(stain);
            }
            upTo[size_t(level)] = widest;
        }
        p.cells.resolve([&](double diameter) {
            const kernels::LevelBlend blend = p.bank->blendFor(diameter);
            return upTo[size_t(blend.level + (blend.next > 0 ? 1 : 0))];
        });
    }

    // "stains 0.2..35.6 px over the frame; in focus (stain <= 1 px): depths 1.9..2.1 m".
    std::string producedNote(double smallest, double largest, double sharpNearest, double sharpFarthest) const {
        std::ostringstream os;
        os << std::fixed << std::setprecision(1) << "stains " << (smallest <= largest ? smallest : 0) << ".." << largest
           << " px over the frame; in focus (stain <= 1 px): ";
        if (sharpNearest <= sharpFarthest)
            os << std::defaultfloat << std::setprecision(4) << "depths " << sharpNearest << ".." << sharpFarthest << " "
               << mapping_.depthUnits();
        else
            os << "no depth of the frame";
        return os.str();
    }

    // Which slot holds depth, which channel is depth, what is scattered, whether to normalise.
    void resolveDepthAndChannels(PrepareContext& ctx, DefocusPlan& p) const {
        const ImageInfo& src = ctx.inputInfo(0);
        const defocus::DepthSource depth = mapping_.locate(src, ctx.hasInput(1) ? &ctx.inputInfo(1) : nullptr);
        p.depthSlot = depth.slot;
        p.depthIndex = depth.index;
        std::vector<std::string> keep{"Z"};
        if (p.depthSlot == 0) keep.push_back(src.channels[size_t(p.depthIndex)]);
        resolveChannels(p, src, keep);
    }

    // Of a depth channel's value (depth_mode says what it holds).
    static double signedDiameter(const DefocusPlan& p, float value) { return p.map.signedDiameterOf(value); }

    // Occlusion layers divide the frame's depth range evenly in disparity (1 / z, which is what
    // defocus follows) with a camera, evenly in depth with an artist curve (whose depth units
    // are the artist's). Layer 0 is the farthest: +Inf and depths without meaning (NaN, <= 0
    // with a camera) go to it.
    static double layerCoordinate(const DefocusPlan& p, double z) { return p.map.lens ? 1.0 / z : -z; }
    static int layerOf(const DefocusPlan& p, float value) {
        const double z = p.map.encoding.depth(value);
        if (!std::isfinite(z) || (p.map.lens && !(z > 0))) return 0;
        const double t = (layerCoordinate(p, z) - p.layerFrom) / (p.layerTo - p.layerFrom);
        return std::clamp(int(t * p.layers), 0, p.layers - 1);
    }

    static std::vector<Stain> flipAll(const StainBank& bank) {
        std::vector<Stain> out;
        for (int level = 0; level < bank.levels(); ++level) {
            std::vector<kernels::Span> spans;
            for (const kernels::Span& s : bank.stain(level).spans) spans.push_back({-s.dy, 1 - s.x1, 1 - s.x0, s.weight});
            out.push_back(kernels::stainFromSpans(std::move(spans)));
        }
        return out;
    }

    std::string apertureFile_;     // "" unless the aperture is an image
    std::string apertureVersion_;  // fileVersion() of it when shape_ was read
    bool fast_;  // quality: fast
    kernels::ApertureOutline outline_;  // shape_'s edges, for quality: fast
    std::vector<kernels::ApertureOutline> colourOutlines_;  // colourShapes_'s, for quality: fast
    ApertureShape shape_;  // G's mask of a colour aperture image
    std::vector<ApertureShape> colourShapes_;  // R, G, B's when each colour has its own stains; else empty
    double chromaticAberration_ = 0;
    std::string apertureKey_;  // what makes shape_ and profile_ (the whole aperture map), for stainSet()
    int levels_;
    double size_ = 0;
    std::optional<double> maxSize_;
    std::optional<double> mappingLargest_;  // the curve's largest diameter; none with a camera
    int occlusionLayers_;  // 1 = no occlusion (the paper)
    double catsEye_ = 0;   // optical vignetting, 0 = none
    kernels::StainProfile profile_;  // the stains' brightness profile, flat = none
    kernels::DepthEdges depthEdges_;
    kernels::StainEdge stainEdge_;
    defocus::DepthMapping mapping_;
    std::vector<std::string> vectorChannels_;  // empty without vectors
    Shutter shutter_;
    bool shutterFromScene_ = false;  // camera: scene and no shutter of its own: settings.camera's, if it has one

    std::array<double, StainField::kMaxScaleShift> coarseFrom_{};  // 0: never at that coarser resolution
};

}  // namespace

NodeType defocusNodeType() {
    const std::string preview = std::to_string(kPreviewLevels);
    std::vector<ParamSpec> params{
        ParamSpec::input("in", "image to blur"),
        ParamSpec::number("size", {}, "constant stain diameter (corner to corner), when there is no depth")
            .range(0, kernels::kMaxStainDiameter, "px"),
        ParamSpec::map("aperture", Value::map({{"blades", 6}, {"rotation", 0}, {"roundness", 0}}),
                       "{blades: N (0 = circle), rotation: deg CCW, roundness: 0..1; a key left out keeps its "
                       "default} | {bezier: [[x, y], ...]} | {image: FILE}; each also takes aspect: stain height / width "
                       "(anamorphic ovals, 1), inner_radius: 0..1 of the radius (a mirror lens's rings, 0), cats_eye: "
                       "0..1 (optical vignetting: cut by a circle moved towards the frame's centre, 0), "
                       "chromatic_aberration: -0.5..0.5 (R's stain 1 + a, B's 1 - a times G's: coloured rims, 0) and "
                       "profile: flat | rim | soft | [[r, w], ...] (brightness from the centre, r 0, to the outline, r 1: "
                       "linear between points, r increasing from 0 to 1, w >= 0 not all 0; scaled to a largest "
                       "of 1, in steps of 1/16; rim = soap bubble, soft = bright centre; flat); "
                       "image also takes colour: true (its R, G, B channels, > 0.5 inside, are each colour's mask, "
                       "false). chromatic_aberration and colour scatter R, G, B in their own passes"),
        ParamSpec::optionalInput("depth", "node whose Z (or only) channel is depth").note("the input's Z"),
        ParamSpec::string("depth_channel", {}, "channel holding depth").note("Z, or the depth input's only channel"),
        ParamSpec::map("curve", {}, "depth -> diameter: {points: [[depth, diameter_px], ...]} (linear)"),
        ParamSpec::any("camera", {},
                       "thin lens {focal_length_mm, fstop, focus_distance, sensor_width_mm, projection: pinhole | "
                       "focused}, every key but projection (pinhole) required, focus_point standing for "
                       "focus_distance; or 'scene' (settings.camera)"),
        ParamSpec::choice("depth_units", {"m", "cm", "mm", "in", "ft"}, "m", "units of depth and focus_distance"),
        ParamSpec::number("max_size", {}, "largest stain diameter; larger ones are clamped")
            .range(0, kernels::kMaxStainDiameter, "px")
            .note("frame's largest"),
        ParamSpec::integer("levels", 256, "number of precomputed stains over [0, max_size] (quality preview: " +
                                              preview + ")")
            .range(2, 4096),
        ParamSpec::boolean("occlusion", true,
                           "with depth: sources are scattered in depth layers composited front to back, so in-focus "
                           "objects hide the blur of what is behind them; false = the paper (all light mixes)"),
        ParamSpec::integer("depth_layers", 16, "number of occlusion layers over the frame's depth range").range(1, 64),
        ParamSpec::choice("depth_edges", kernels::depthEdgeNames(), "colour",
                          "with depth: the depth a pixel at a depth edge (its colour a mix of two surfaces) is "
                          "scattered at, from its 3 x 3 neighbours. colour: the near depth where the near surface is "
                          "the blurrier (its blur starts at the silhouette), else the near or far depth by how much of "
                          "the near surface its colour shows (from 0.2 on); also snaps an anti-aliased Z's in-between "
                          "depths. nearest: the nearest depth around (a 1 px min-filter). none: its own depth "
                          "(docs/depth_edges.md)"),
        ParamSpec::optionalInput("vectors",
                                 "motion: node with u, v in px per frame (+v up on screen); each pixel's stain is swept "
                                 "along the path it travels while the shutter is open (docs/defocus_motion.md)"),
        vectorChannelsSpec(),
        shutterSpec("; with camera: scene and no shutter, settings.camera.shutter when it has one"),
        ParamSpec::boolean("antialias", false,
                           "stain edges weigh each pixel's area coverage of the aperture and diameters between "
                           "levels blend the two nearest (docs/antialias.md); false = the paper's binary masks, "
                           "snapped to the nearest level")};
    for (ParamSpec& spec : ScatterOp::scatterParamSpecs(
             OrdinaryInput::Normalise,
             "exact: span scatter (default); reference: brute-force splat; fast: dim sources' large stains "
             "through their outline's edges, a cost per source that does not grow with the stain (crossings within "
             "a pixel of exact's), highlights (luminance > 1) through exact's spans; binary, flat stains: no "
             "antialias, profile, cats_eye or vectors (docs/kernels.md); multires: stains >= 32 px at "
             "1/2, >= 96 px at 1/4 resolution; preview: " + preview + " levels, stains >= 8 px at 1/2, >= 24 px at 1/4",
             {"fast", "multires", "preview"}))
        params.push_back(std::move(spec));
    // The camera and focus controls, after depth_units in `filmcomp help Defocus`.
    const auto units = std::find_if(params.begin(), params.end(), [](const ParamSpec& s) { return s.name == "depth_units"; });
    const std::vector<ParamSpec> focus = defocus::DepthMapping::paramSpecs();
    params.insert(units + 1, focus.begin(), focus.end());
    return {"Defocus",
            "Photographic depth-of-field blur: every pixel scatters through an aperture stain. On film-space "
            "input every weighted channel (incl. film.L) is scattered; on ordinary input the result is divided "
            "by the coverage that arrived. Z passes through unblurred.",
            std::move(params),
            [](const NodeParams& p) -> std::unique_ptr<Node> {
                if (p.string("output") == "focal_plane_setup") return defocus::focalPlaneSetup(p);
                return std::make_unique<Defocus>(p);
            }};
}

}  // namespace filmcomp::nodes
