#include "nodes/cdl.h"

#include "nodes/color_transform.h"
#include "nodes/pointwise.h"

#include <filesystem>

namespace filmcomp::nodes {

namespace {

constexpr const char* kFile = "file";
constexpr const char* kGrades[] = {"slope", "offset", "power", "saturation"};

// Slope, offset or power: one number for R, G, B or three.
std::array<double, 3> rgbValues(const NodeParams& p, const char* name) {
    const std::vector<double> v = p.numbers(name);
    if (v.size() == 1) return {v[0], v[0], v[0]};
    if (v.size() == 3) return {v[0], v[1], v[2]};
    p.fail(name, "expected one number or 3 (R, G, B), got " + std::to_string(v.size()));
}

// OCIO resolves nothing itself: it wants an absolute path.
std::string cdlPath(const NodeParams& p) { return std::filesystem::absolute(p.path(kFile)).string(); }

OCIO::CDLTransformRcPtr readCdl(const NodeParams& p) {
    for (const char* grade : kGrades)
        if (p.has(grade)) p.fail(grade, "comes from the file; give either a file or the numbers");
    const std::string path = cdlPath(p);
    const std::string id = p.has("cccid") ? p.string("cccid") : std::string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) p.fail(kFile, "no such file: " + path);
    try {
        return OCIO::CDLTransform::CreateFromFile(path.c_str(), id.c_str());
    } catch (const OCIO::Exception& e) {
        p.fail(kFile, "cannot read a CDL from " + path + (id.empty() ? "" : " (cccid '" + id + "')") + ": " + e.what());
    }
}

OCIO::CDLTransformRcPtr givenCdl(const NodeParams& p) {
    if (p.has("cccid")) p.fail("cccid", "names a grade in a .ccc file, but no file is given");
    OCIO::CDLTransformRcPtr cdl = OCIO::CDLTransform::Create();
    cdl->setSlope(rgbValues(p, "slope").data());
    cdl->setOffset(rgbValues(p, "offset").data());
    cdl->setPower(rgbValues(p, "power").data());
    cdl->setSat(p.number("saturation"));
    return cdl;
}

ColorTransform cdlTransform(const NodeParams& p) {
    OCIO::CDLTransformRcPtr cdl = p.has(kFile) ? readCdl(p) : givenCdl(p);
    cdl->setStyle(p.string("style") == "asc" ? OCIO::CDL_ASC : OCIO::CDL_NO_CLAMP);
    cdl->setDirection(p.string("direction") == "inverse" ? OCIO::TRANSFORM_DIR_INVERSE : OCIO::TRANSFORM_DIR_FORWARD);
    return p.at(p.has(kFile) ? kFile : "slope", [&] { return ColorTransform(cdl); });
}

class Cdl final : public RgbNode {
public:
    // The processor is made once: the node never changes, and OCIO's CPU processors may be
    // applied from any number of threads.
    explicit Cdl(const NodeParams& p)
        : RgbNode(p, "to grade", false),
          transform_(cdlTransform(p)),
          file_(p.has(kFile) ? cdlPath(p) : std::string()) {}

    std::vector<std::string> filesRead() const override {
        if (file_.empty()) return {};
        return {file_};
    }

    int identityInput(const Box2i& /*tile*/, const Plan& /*plan*/) const override {
        return transform_.isIdentity() ? 0 : -1;
    }

    void compute(TileContext& ctx, const Plan& plan) const override {
        const RgbaIndices& at = indices(plan);
        ImageBuffer& out = ctx.output();
        out.copyFrom(ctx.inputTile(0));
        transform_.apply(out, ColorChannels{{at.index[0], at.index[1], at.index[2]}, -1});
    }

private:
    ColorTransform transform_;
    std::string file_;
};

}  // namespace

NodeType cdlNodeType() {
    const char* rgb = ": one number or R, G, B";
    return {"CDL",
            "An ASC CDL on R, G, B, applied by OpenColorIO (its CDLTransform), as Nuke's "
            "OCIOCDLTransform: out = (in slope + offset) ^ power, then saturation with Rec. 709 "
            "luma weights. style no_clamp (the default, OCIO's and VFX's: scene-linear values above 1 "
            "survive) leaves negative values out of the power; asc clamps to [0, 1] as the ASC "
            "v1.2 spec says. direction inverse undoes the grade. Or read the grade from a .cdl, .cc "
            "or .ccc file (cccid picks one of a .ccc's by id or index; the first without). Computed "
            "in float by OCIO; alpha and other channels pass through.",
            {ParamSpec::input("in", "input image"),
             ParamSpec::any("slope", 1, std::string("multiplies") + rgb),
             ParamSpec::any("offset", 0, std::string("added after slope") + rgb),
             ParamSpec::any("power", 1, std::string("exponent, after offset") + rgb),
             ParamSpec::number("saturation", 1, "applied last; 0 is grey"),
             ParamSpec::choice("direction", {"forward", "inverse"}, "forward", "inverse undoes the grade"),
             ParamSpec::choice("style", {"no_clamp", "asc"}, "no_clamp", "OCIO's CDL style (above)"),
             ParamSpec::string(kFile, Value(), "a .cdl, .cc or .ccc file instead of the numbers"),
             ParamSpec::string("cccid", Value(), "which grade of a .ccc file: its id or index")},
            [](const NodeParams& p) { return std::make_unique<Cdl>(p); }};
}

}  // namespace filmcomp::nodes
