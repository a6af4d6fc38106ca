#include <filmcomp/animation.h>

#include <algorithm>
#include <cmath>

namespace filmcomp {

namespace {

bool isCurve(const Value& v) { return v.find("keys") != nullptr; }

Curve::Interpolation parseInterpolation(const Value& v) {
    static const std::pair<const char*, Curve::Interpolation> names[] = {
        {"linear", Curve::Interpolation::Linear},
        {"smooth", Curve::Interpolation::Smooth},
        {"step", Curve::Interpolation::Step}};
    if (v.isString())
        for (const auto& [name, interpolation] : names)
            if (v.asString() == name) return interpolation;
    throw Error("unknown interpolation " + v.describe() + " (accepted: linear, smooth, step)", v.where);
}

// Steffen's slope at key i (J. Steffen, A&A 239, 1990): bounded by twice the smaller of the
// neighbouring secants and zero where the keys turn, which is what keeps each piece of the cubic
// between its two keys. Flat at the end keys, so the curve meets the constant extrapolation
// without a kink.
double steffenSlope(const std::vector<std::pair<double, double>>& keys, size_t i) {
    if (i == 0 || i + 1 == keys.size()) return 0;
    const double hBefore = keys[i].first - keys[i - 1].first;
    const double hAfter = keys[i + 1].first - keys[i].first;
    const double sBefore = (keys[i].second - keys[i - 1].second) / hBefore;
    const double sAfter = (keys[i + 1].second - keys[i].second) / hAfter;
    const double parabola = (sBefore * hAfter + sAfter * hBefore) / (hBefore + hAfter);
    if (sBefore * sAfter <= 0) return 0;
    return std::copysign(std::min({2 * std::fabs(sBefore), 2 * std::fabs(sAfter), std::fabs(parabola)}), sAfter);
}

template <class F>
void forEachChild(const Value& v, F&& visit) {
    if (v.isList())
        for (const Value& item : v.asList()) visit(item);
    else if (v.isMap())
        for (const auto& entry : v.asMap()) visit(entry.second);
}

}  // namespace

std::optional<Curve> Curve::parse(const Value& v) {
    if (!isCurve(v)) return std::nullopt;
    Curve curve;
    for (const auto& [key, value] : v.asMap()) {
        if (key == "interpolation") curve.interpolation_ = parseInterpolation(value);
        else if (key != "keys")
            throw Error("unknown key '" + key + "' in a curve (accepted: keys, interpolation)", value.where);
    }
    const Value& keys = *v.find("keys");
    for (const Value& key : keys.asList()) {
        if (!key.isList() || key.asList().size() != 2)
            throw Error("a curve's key is a pair [frame, value], got " + key.str(), key.where);
        const Value& frame = key.asList()[0];
        const double at = frame.asFiniteNumber();
        if (!curve.keys_.empty() && at <= curve.keys_.back().first)
            throw Error("a curve's key frames must increase: " + frame.str() + " after " +
                            Value(curve.keys_.back().first).str(),
                        frame.where);
        curve.keys_.emplace_back(at, key.asList()[1].asFiniteNumber());
    }
    if (curve.keys_.empty()) throw Error("a curve needs at least one key", keys.where);
    return curve;
}

double Curve::at(double frame) const {
    // Written as "not after the first key" so that a NaN frame reads a key, never past the end.
    if (!(frame > keys_.front().first)) return keys_.front().second;
    if (frame >= keys_.back().first) return keys_.back().second;
    const auto next = std::upper_bound(keys_.begin(), keys_.end(), frame,
                                       [](double f, const std::pair<double, double>& key) { return f < key.first; });
    const size_t i = size_t(next - keys_.begin()) - 1;
    const auto [x0, y0] = keys_[i];
    const auto [x1, y1] = keys_[i + 1];
    const double h = x1 - x0;
    const double t = (frame - x0) / h;
    switch (interpolation_) {
        case Interpolation::Step: return y0;
        case Interpolation::Linear: return y0 + (y1 - y0) * t;
        case Interpolation::Smooth: {
            // Cubic Hermite from y0 (t = 0) to y1 (t = 1) with the slopes at both keys.
            const double t2 = t * t, t3 = t2 * t;
            const double y = y0 + (y1 - y0) * (3 * t2 - 2 * t3) +
                             h * (steffenSlope(keys_, i) * (t3 - 2 * t2 + t) + steffenSlope(keys_, i + 1) * (t3 - t2));
            // Rounding must not overshoot the keys either.
            return std::clamp(y, std::min(y0, y1), std::max(y0, y1));
        }
    }
    return y0;
}

bool isAnimated(const Value& v) {
    if (isCurve(v) || v.isPlainWord("frame")) return true;
    bool animated = false;
    forEachChild(v, [&](const Value& child) { animated = animated || isAnimated(child); });
    return animated;
}

void checkCurves(const Value& v) {
    if (isCurve(v)) Curve::parse(v);
    else forEachChild(v, checkCurves);
}

Value atFrame(const Value& v, double frame) {
    Value out;
    if (std::optional<Curve> curve = Curve::parse(v)) {
        out = Value(curve->at(frame));
    } else if (v.isPlainWord("frame")) {
        out = Value(frame);
    } else if (v.isList()) {
        Value::List items;
        for (const Value& item : v.asList()) items.push_back(atFrame(item, frame));
        out = Value(std::move(items));
    } else if (v.isMap()) {
        Value::Map entries;
        for (const auto& [key, value] : v.asMap()) entries.emplace_back(key, atFrame(value, frame));
        out = Value::map(std::move(entries));
    } else {
        return v;
    }
    out.where = v.where;
    return out;
}

}  // namespace filmcomp
