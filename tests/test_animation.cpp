// Keyframed parameters: curves, the word `frame`, and a value resolved at a frame.
#include <filmcomp/animation.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using filmcomp::atFrame;
using filmcomp::checkCurves;
using filmcomp::Curve;
using filmcomp::Error;
using filmcomp::isAnimated;
using filmcomp::Value;
using ::testing::HasSubstr;

namespace {

using Keys = std::vector<std::pair<double, double>>;

// `v` as if written on `line` of scene.yaml.
Value on(int line, Value v) {
    v.where = {"scene.yaml", line, 1};
    return v;
}

Value key(double frame, double value) { return Value(Value::List{Value(frame), Value(value)}); }

Value keyList(const Keys& keys) {
    Value::List list;
    for (const auto& [frame, value] : keys) list.push_back(key(frame, value));
    return Value(list);
}

Value curveValue(const Keys& keys, const std::string& interpolation = "") {
    Value::Map map{{"keys", keyList(keys)}};
    if (!interpolation.empty()) map.emplace_back("interpolation", Value::scalar(interpolation));
    return Value::map(map);
}

Curve curve(const Keys& keys, const std::string& interpolation = "") {
    return *Curve::parse(curveValue(keys, interpolation));
}

// The error Curve::parse throws for `v`; fails the test when it parses.
Error parseError(const Value& v) {
    try {
        Curve::parse(v);
    } catch (const Error& e) {
        return e;
    }
    ADD_FAILURE() << "parsed: " << v.str();
    return Error("");
}

const Keys kWiggle = {{0, 0}, {10, 1}, {12, 5}, {20, 5}, {30, -2}, {31, 0}, {60, 0.5}};

// Values of `c` at `steps` evenly spaced frames from `from` to `to`.
std::vector<double> sampled(const Curve& c, double from, double to, int steps = 1000) {
    std::vector<double> values;
    for (int i = 0; i <= steps; ++i) values.push_back(c.at(from + (to - from) * i / steps));
    return values;
}

// --- Parsing ---

TEST(Curve, ParsesKeysAndInterpolation) {
    const Curve c = curve({{1, 2}, {10, 20}}, "smooth");
    EXPECT_EQ(c.keys(), (Keys{{1, 2}, {10, 20}}));
    EXPECT_EQ(c.interpolation(), Curve::Interpolation::Smooth);
    EXPECT_EQ(curve({{1, 2}}, "step").interpolation(), Curve::Interpolation::Step);
    EXPECT_EQ(curve({{1, 2}}, "linear").interpolation(), Curve::Interpolation::Linear);
}

TEST(Curve, LinearByDefault) { EXPECT_EQ(curve({{1, 2}}).interpolation(), Curve::Interpolation::Linear); }

TEST(Curve, NumbersWrittenAsPlainScalars) {
    const Value keys(Value::List{Value(Value::List{Value::scalar("1001"), Value::scalar("-0.5")})});
    EXPECT_EQ(Curve::parse(Value::map({{"keys", keys}}))->keys(), (Keys{{1001, -0.5}}));
}

TEST(Curve, NotACurve) {
    EXPECT_FALSE(Curve::parse(Value(3.0)));
    EXPECT_FALSE(Curve::parse(Value::scalar("frame")));
    EXPECT_FALSE(Curve::parse(Value(Value::List{key(1, 2)})));
    EXPECT_FALSE(Curve::parse(Value::map({{"interpolation", Value::scalar("smooth")}})));
    EXPECT_FALSE(Curve::parse(Value::map({{"key", keyList({{1, 2}})}})));
    EXPECT_FALSE(Curve::parse(Value()));
}

TEST(Curve, NoKeys) {
    const Error e = parseError(Value::map({{"keys", on(4, Value(Value::List{}))}}));
    EXPECT_EQ(e.message(), "a curve needs at least one key");
    EXPECT_EQ(e.where().line, 4);
}

TEST(Curve, KeysNotAList) {
    const Error e = parseError(Value::map({{"keys", on(4, Value::scalar("1"))}}));
    EXPECT_THAT(e.message(), HasSubstr("expected a list"));
    EXPECT_EQ(e.where().line, 4);
}

TEST(Curve, KeyNotAPair) {
    for (const Value& bad : {Value(Value::List{Value(1.0)}), Value(Value::List{Value(1.0), Value(2.0), Value(3.0)}),
                             Value(7.0), Value::map({{"frame", Value(1.0)}})}) {
        const Error e = parseError(Value::map({{"keys", Value(Value::List{key(0, 0), on(5, bad)})}}));
        EXPECT_THAT(e.message(), HasSubstr("a curve's key is a pair [frame, value], got " + bad.str()));
        EXPECT_EQ(e.where().line, 5);
    }
}

TEST(Curve, FrameOrValueNotAFiniteNumber) {
    const double inf = std::numeric_limits<double>::infinity();
    for (bool badFrame : {true, false})
        for (const Value& bad : {Value::scalar("x"), Value(inf), Value(std::nan("")), Value::scalar(".nan"),
                                 Value(Value::List{})}) {
            const Value pair = badFrame ? Value(Value::List{on(6, bad), Value(1.0)})
                                        : Value(Value::List{Value(1.0), on(6, bad)});
            const Error e = parseError(Value::map({{"keys", Value(Value::List{pair})}}));
            EXPECT_THAT(e.message(), HasSubstr("expected a"));
            EXPECT_EQ(e.where().line, 6) << bad.str();
        }
}

TEST(Curve, FramesMustIncrease) {
    for (double frame : {5.0, 4.0}) {
        const Value keys(Value::List{key(1, 0), key(5, 1), Value(Value::List{on(7, Value(frame)), Value(2.0)})});
        const Error e = parseError(Value::map({{"keys", keys}}));
        EXPECT_EQ(e.message(), "a curve's key frames must increase: " + Value(frame).str() + " after 5");
        EXPECT_EQ(e.where().line, 7);
    }
}

TEST(Curve, UnknownInterpolation) {
    for (const Value& bad : {Value::scalar("cubic"), Value(1.0), Value(Value::List{})}) {
        const Error e = parseError(Value::map({{"keys", keyList({{1, 2}})}, {"interpolation", on(8, bad)}}));
        EXPECT_EQ(e.message(), "unknown interpolation " + bad.describe() + " (accepted: linear, smooth, step)");
        EXPECT_EQ(e.where().line, 8);
    }
}

TEST(Curve, UnknownKey) {
    const Error e = parseError(Value::map({{"keys", keyList({{1, 2}})}, {"interpolaton", on(9, Value::scalar("step"))}}));
    EXPECT_EQ(e.message(), "unknown key 'interpolaton' in a curve (accepted: keys, interpolation)");
    EXPECT_EQ(e.where().line, 9);
}

// --- Evaluation ---

TEST(Curve, SingleKeyIsConstant) {
    for (const char* interpolation : {"linear", "smooth", "step"}) {
        const Curve c = curve({{10, 3.5}}, interpolation);
        for (double frame : {-1e9, 0.0, 10.0, 10.5, 1e9}) EXPECT_EQ(c.at(frame), 3.5) << interpolation;
    }
}

TEST(Curve, ConstantOutsideTheKeys) {
    for (const char* interpolation : {"linear", "smooth", "step"}) {
        const Curve c = curve({{10, 2}, {20, 8}, {30, -1}}, interpolation);
        for (double frame : {-1e300, 0.0, 9.999}) EXPECT_EQ(c.at(frame), 2) << interpolation;
        for (double frame : {30.001, 31.0, 1e300}) EXPECT_EQ(c.at(frame), -1) << interpolation;
    }
}

TEST(Curve, EveryInterpolationPassesThroughEveryKey) {
    for (const char* interpolation : {"linear", "smooth", "step"}) {
        const Curve c = curve(kWiggle, interpolation);
        for (const auto& [frame, value] : kWiggle) EXPECT_EQ(c.at(frame), value) << interpolation << " " << frame;
    }
}

TEST(Curve, Linear) {
    const Curve c = curve({{0, 0}, {10, 100}, {20, 50}});
    EXPECT_DOUBLE_EQ(c.at(2.5), 25);
    EXPECT_DOUBLE_EQ(c.at(15), 75);
    EXPECT_DOUBLE_EQ(c.at(19), 55);
}

TEST(Curve, StepHoldsTheLastKey) {
    const Curve c = curve({{0, 1}, {10, 2}, {20, 3}}, "step");
    EXPECT_EQ(c.at(0), 1);
    EXPECT_EQ(c.at(9.999), 1);
    EXPECT_EQ(c.at(10), 2);
    EXPECT_EQ(c.at(19.5), 2);
    EXPECT_EQ(c.at(20), 3);
}

TEST(Curve, SmoothStaysBetweenTheKeysOfEachSpan) {
    const Curve c = curve(kWiggle, "smooth");
    for (size_t i = 0; i + 1 < kWiggle.size(); ++i) {
        const auto [lo, hi] = std::minmax(kWiggle[i].second, kWiggle[i + 1].second);
        for (double v : sampled(c, kWiggle[i].first, kWiggle[i + 1].first)) {
            EXPECT_GE(v, lo) << "span " << i;
            EXPECT_LE(v, hi) << "span " << i;
        }
    }
}

TEST(Curve, SmoothIsFlatBetweenEqualKeys) {
    const Curve c = curve(kWiggle, "smooth");
    for (double v : sampled(c, 12, 20)) EXPECT_EQ(v, 5);
}

TEST(Curve, SmoothOfMonotoneKeysIsMonotone) {
    // Uneven spacing and steps that would make a natural spline overshoot.
    const Keys rising = {{0, 0}, {1, 0.1}, {2, 10}, {2.5, 10.2}, {10, 11}, {11, 30}, {40, 31}};
    for (double sign : {1.0, -1.0}) {
        Keys keys = rising;
        for (auto& k : keys) k.second *= sign;
        const std::vector<double> values = sampled(curve(keys, "smooth"), -1, 41, 20000);
        for (size_t i = 1; i < values.size(); ++i) EXPECT_GE(sign * (values[i] - values[i - 1]), 0) << i;
    }
}

TEST(Curve, SmoothEasesInAndOut) {
    // Flat at both keys, so slower than the straight line near each of them.
    const Curve c = curve({{0, 0}, {10, 10}, {20, 10}}, "smooth");
    EXPECT_GT(c.at(2.5), 0);
    EXPECT_LT(c.at(2.5), 2.5);
    EXPECT_GT(c.at(7.5), 7.5);
    EXPECT_LT(c.at(7.5), 10);
}

TEST(Curve, SmoothFollowsAStraightLineOfKeys) {
    // Interior keys on a line get that line's slope, so the curve is the line there.
    const Curve c = curve({{0, 0}, {10, 10}, {20, 20}, {30, 30}}, "smooth");
    EXPECT_NEAR(c.at(15), 15, 1e-12);
    EXPECT_NEAR(c.at(12.5), 12.5, 1e-12);
}

TEST(Curve, SmoothHasAContinuousSlopeAtInteriorKeys) {
    const Curve c = curve(kWiggle, "smooth");
    const double h = 1e-6;
    for (size_t i = 1; i + 1 < kWiggle.size(); ++i) {
        const double x = kWiggle[i].first;
        const double before = (c.at(x) - c.at(x - h)) / h;
        const double after = (c.at(x + h) - c.at(x)) / h;
        EXPECT_NEAR(before, after, 1e-3 * std::max(1.0, std::fabs(after))) << "key " << i;
    }
}

TEST(Curve, SmoothMeetsTheExtrapolationFlat) {
    const Curve c = curve({{0, 0}, {10, 10}}, "smooth");
    const double h = 1e-6;
    EXPECT_NEAR((c.at(h) - c.at(0)) / h, 0, 1e-3);
    EXPECT_NEAR((c.at(10) - c.at(10 - h)) / h, 0, 1e-3);
}

TEST(Curve, NanFrameReadsAKey) { EXPECT_EQ(curve({{0, 4}, {10, 10}}, "smooth").at(std::nan("")), 4); }

// --- Values with curves inside ---

TEST(Animation, IsAnimated) {
    EXPECT_TRUE(isAnimated(curveValue({{1, 2}})));
    EXPECT_TRUE(isAnimated(Value::scalar("frame")));
    EXPECT_TRUE(isAnimated(Value(Value::List{Value(1.0), Value(Value::List{Value::scalar("frame")})})));
    EXPECT_TRUE(isAnimated(Value::map({{"size", Value(2.0)}, {"center", Value(Value::List{curveValue({{1, 2}})})}})));
    // Malformed curves are curves too: checkCurves reports them.
    EXPECT_TRUE(isAnimated(Value::map({{"keys", Value(Value::List{})}})));
}

TEST(Animation, NotAnimated) {
    EXPECT_FALSE(isAnimated(Value()));
    EXPECT_FALSE(isAnimated(Value(3.0)));
    EXPECT_FALSE(isAnimated(Value("frame")));  // quoted: a string, not the word
    EXPECT_FALSE(isAnimated(Value::scalar("frames")));
    EXPECT_FALSE(isAnimated(Value(Value::List{Value(1.0), Value::scalar("auto")})));
    EXPECT_FALSE(isAnimated(Value::map({{"frame", Value(1.0)}, {"key", Value(2.0)}})));
}

TEST(Animation, CheckCurvesFindsABadCurveAnywhere) {
    const Value bad = Value::map({{"keys", on(11, Value(Value::List{}))}});
    const Value v = Value::map({{"a", Value(1.0)}, {"b", Value(Value::List{curveValue({{1, 2}}), bad})}});
    try {
        checkCurves(v);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.message(), "a curve needs at least one key");
        EXPECT_EQ(e.where().line, 11);
    }
}

TEST(Animation, CheckCurvesAcceptsGoodValues) {
    EXPECT_NO_THROW(checkCurves(Value(1.0)));
    EXPECT_NO_THROW(checkCurves(Value::scalar("frame")));
    EXPECT_NO_THROW(checkCurves(Value(Value::List{curveValue({{1, 2}, {3, 4}}, "smooth"), Value("x")})));
}

TEST(Animation, AtFrameResolvesCurvesAndTheWordFrame) {
    const Value v = on(1, Value::map({{"gain", on(2, curveValue({{0, 0}, {10, 1}}))},
                                      {"offset", on(3, Value(Value::List{on(4, Value::scalar("frame")), Value(7.0)}))},
                                      {"name", on(5, Value("frame"))}}));
    const Value r = atFrame(v, 5);
    EXPECT_EQ(r.str(), "{gain: 0.5, offset: [5, 7], name: frame}");
    EXPECT_TRUE(r.find("gain")->isNumber());
    EXPECT_EQ(r.find("gain")->asNumber(), 0.5);
    EXPECT_EQ(r.find("offset")->asList()[0].asNumber(), 5);
    EXPECT_TRUE(r.find("name")->isString());
    EXPECT_FALSE(isAnimated(r));
    // Every value keeps where it was written.
    EXPECT_EQ(r.where.line, 1);
    EXPECT_EQ(r.find("gain")->where.line, 2);
    EXPECT_EQ(r.find("offset")->where.line, 3);
    EXPECT_EQ(r.find("offset")->asList()[0].where.line, 4);
    EXPECT_EQ(r.find("name")->where.line, 5);
}

TEST(Animation, AtFrameKeepsFractionalFrames) {
    EXPECT_EQ(atFrame(Value::scalar("frame"), 12.25).asNumber(), 12.25);
}

TEST(Animation, AtFrameCopiesOtherValuesUnchanged) {
    for (const Value& v : {Value(), Value(true), Value(2.5), Value::scalar("auto"), Value::scalar("0.18"), Value("frame"),
                           Value(Value::List{Value(1.0), Value::scalar("x")}), Value::map({{"a", Value::scalar("b")}})}) {
        const Value r = atFrame(on(3, v), 100);
        EXPECT_EQ(r.canonical(), v.canonical());
        EXPECT_EQ(r.kind(), v.kind());
        EXPECT_EQ(r.isNumber(), v.isNumber());
        EXPECT_EQ(r.where.line, 3);
    }
}

TEST(Animation, AtFrameReportsABadCurve) {
    EXPECT_THROW(atFrame(Value(Value::List{Value::map({{"keys", Value(Value::List{})}})}), 1), Error);
}

}  // namespace
