#include "nodes/to_film_space.h"

#include "nodes/film_space.h"
#include "nodes/non_finite.h"
#include "nodes/kernels/film_curve.h"
#include "nodes/pointwise.h"

#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace filmcomp::nodes {

namespace {

using kernels::FilmCurve;

FilmCurve curveParam(const NodeParams& p) {
    const Value& curve = p.value("curve");
    try {
        const Value* gamma = curve.find("gamma");
        const Value* points = curve.find("points");
        if (curve.asMap().size() != 1 || (!gamma && !points))
            p.fail("curve", "expected {gamma: G} or {points: [[x, y], ...]}");
        if (gamma) return FilmCurve::gamma(gamma->asFiniteNumber());
        std::vector<std::pair<double, double>> pts;
        for (const Value& pt : points->asList()) {
            std::vector<double> xy = pt.asNumbers();
            if (xy.size() != 2) throw Error("each point is [x, y]", pt.where);
            pts.emplace_back(xy[0], xy[1]);
        }
        return FilmCurve::points(pts);
    } catch (const std::invalid_argument& e) {
        p.fail("curve", e.what());
    } catch (const Error& e) {
        p.fail("curve", e.message());
    }
}


class ToFilmSpace final : public Node {
public:
    explicit ToFilmSpace(const NodeParams& p) : Node(p.decl()), curve_(curveParam(p)), curveOnHalfs_(curve_) {
        const std::vector<double> w = p.numbers("luminance");
        if (w.size() != 3) p.fail("luminance", "expected 3 weights for R, G, B");
        for (int c = 0; c < 3; ++c) weights_[c] = w[size_t(c)];
        if (!(weights_[0] >= 0 && weights_[1] >= 0 && weights_[2] >= 0) ||
            weights_[0] + weights_[1] + weights_[2] <= 0)
            p.fail("luminance", "weights must be non-negative and not all zero");
    }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        const ImageInfo& src = *in[0];
        if (!src.rgb().valid()) fail("the input has no R, G, B channels");
        if (isFilmSpace(src)) fail("the input is already in film space");
        // A stray film.L (a file written mid-chain, a Shuffle) would be duplicated and the
        // division on the way back would use the wrong one.
        if (src.hasChannel(kFilmLuminance))
            fail(std::string("the input already has a ") + kFilmLuminance +
                 " channel; rename or remove it (Shuffle) before ToFilmSpace");
        ImageInfo out = src;
        out.channels.push_back(kFilmLuminance);
        const ImageInfo::Rgb rgb = src.rgb();
        std::string weighted = src.channels[size_t(rgb.r)] + "," + src.channels[size_t(rgb.g)] + "," +
                               src.channels[size_t(rgb.b)];
        if (src.hasChannel("A")) weighted += ",A";
        out.metadata[kFilmChannelsKey] = weighted + "," + kFilmLuminance;
        out.metadata[kFilmCurveKey] = curve_.describe();
        return out;
    }

    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        const ImageInfo& in = ctx.inputInfo(0);
        const ImageInfo::Rgb rgb = in.rgb();
        const int rgbIndex[3] = {rgb.r, rgb.g, rgb.b};
        const int alpha = in.channelIndex("A");
        const int nin = int(in.channels.size());
        const ImageBuffer& src = ctx.inputTile(0);
        ImageBuffer& out = ctx.output();
        // Inputs are sanitised here, at the door of film space, so every op downstream sees finite
        // values (Inf is then limited like any other highlight).
        NonFiniteSanitiser sanitiser;
        const size_t pixels = out.pixelCount();
        // F of the tile's colours in one call: a half file's values from the table, the others
        // through the curve's batch path (a gamma's is vectorised). Most of this node's time.
        // Per thread, kept across tiles: two fresh 0.4 MB buffers a tile were page faults, not
        // arithmetic (docs/benchmarks.md). Taken only after the input is gathered: a thread
        // waiting for its inputs may compute another tile of this node meanwhile, but nothing
        // from here on waits.
        thread_local std::vector<double> colours, curves;
        colours.resize(std::max(colours.size(), pixels * 3));
        curves.resize(colours.size());
        for (size_t i = 0; i < pixels; ++i)
            for (int k = 0; k < 3; ++k)
                colours[i * 3 + size_t(k)] = sanitiser.finite(src.data()[i * size_t(nin) + size_t(rgbIndex[k])]);
        curveOnHalfs_.applyMany(colours.data(), curves.data(), pixels * 3);
        for (size_t i = 0; i < pixels; ++i) {
            const float* s = src.data() + i * size_t(nin);
            float* d = out.data() + i * size_t(nin + 1);
            for (int c = 0; c < nin; ++c) d[c] = s[c];  // Z and other channels pass through
            double* colour = colours.data() + i * 3;
            double* curved = curves.data() + i * 3;
            // The weight is never negative: a negative luminance (e.g. out-of-gamut ACEScg) would
            // make a pixel subtract light from its neighbours.
            double weight = std::max(0.0, weights_[0] * colour[0] + weights_[1] * colour[1] + weights_[2] * colour[2]);
            const double a = alpha >= 0 ? sanitiser.finite(s[alpha]) : 0.0;
            // F again only for the rare pixel limitBrightness darkens.
            if (!fitsFilmSpace(weight, curved)) {
                limitBrightness(colour, weight);
                for (int k = 0; k < 3; ++k) curved[k] = curve_.apply(colour[k]);
            }
            double film[3];
            for (int k = 0; k < 3; ++k) film[k] = weight * curved[k];
            for (int k = 0; k < 3; ++k) d[rgbIndex[k]] = float(film[k]);
            if (alpha >= 0) d[alpha] = float(weight * a);
            d[nin] = float(weight);
        }
        sanitiser.report(ctx);
    }

private:
    // Whether L and every film value L * F(c) stay within kFilmSpaceLimit.
    static bool fitsFilmSpace(double weight, const double curved[3]) {
        double m = weight;
        for (int k = 0; k < 3; ++k) m = std::max(m, std::fabs(weight * curved[k]));
        return m <= kFilmSpaceLimit;
    }

    // Scales a pixel that does not fit down (keeping its hue) until every film value L * F(c)
    // and L itself stay within kFilmSpaceLimit. Only extreme HDR pixels get here (at gamma 2.2,
    // L above ~2e9); the scale is found by bisection on log(s), which works for any monotone F.
    void limitBrightness(double colour[3], double& weight) const {
        auto peak = [&](double s) {
            double m = weight * s;
            for (int k = 0; k < 3; ++k) m = std::max(m, std::fabs(weight * s * curve_.apply(colour[k] * s)));
            return m;
        };
        double lo = -200, hi = 0;  // log2 of the scale
        for (int i = 0; i < 80; ++i) {
            const double mid = 0.5 * (lo + hi);
            (peak(std::exp2(mid)) <= kFilmSpaceLimit ? lo : hi) = mid;
        }
        const double s = std::exp2(lo);
        for (int k = 0; k < 3; ++k) colour[k] *= s;
        weight *= s;
    }

    FilmCurve curve_;
    kernels::HalfCurveTable curveOnHalfs_;
    double weights_[3];
};

}  // namespace

NodeType toFilmSpaceNodeType() {
    return {"ToFilmSpace",
            "Into film (exposure) space: R, G, B -> L * F(value), A -> L * A, new channel film.L = L "
            "(never negative). NaN inputs become 0, Inf the largest float; pixels whose film values "
            "would exceed 1e30 are darkened (hue kept) to fit. Other channels (Z...) pass through.",
            {ParamSpec::input("in", "input image"),
             ParamSpec::map("curve", Value::map({{"gamma", 2.2}}),
                            "F: {gamma: G} (sign-preserving x^G) or {points: [[x, y], ...]} (monotone curve, linear "
                            "beyond the ends)"),
             ParamSpec::list("luminance", Value::List{kPaperLuminance[0], kPaperLuminance[1], kPaperLuminance[2]},
                             "weights of R, G, B in L")},
            [](const NodeParams& p) { return std::make_unique<ToFilmSpace>(p); }};
}

}  // namespace filmcomp::nodes
