// The gamma film curve computes x^g as 2^(g log2 x), faster than std::pow: its error against
// std::pow over every float magnitude (and the ratios to film.L FromFilmSpace inverts), and how
// rarely the float a film value is stored as differs from the one std::pow would give.
#include "nodes/kernels/film_curve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace {

using filmcomp::kernels::FilmCurve;

// The default 2.2 first; the inverse curve raises to 1 / g.
const double kGammas[] = {2.2, 1.0, 2.0, 0.5, 1.8, 3.7, 0.1, 7.0};

TEST(FilmCurveGamma, WithinOneIn1e11OfStdPowOverTheFloatRange) {
    std::mt19937_64 random(16);
    // log-uniform magnitudes from 2^-150 to 2^128, both signs: subnormal floats to FLT_MAX, and
    // the ratios of one float to another around them.
    std::uniform_real_distribution<double> exponent(-150, 128);
    long long roundedDifferently = 0, values = 0;
    for (double g : kGammas) {
        const FilmCurve curve = FilmCurve::gamma(g);
        double worst = 0;
        for (int i = 0; i < 100000; ++i) {
            const double x = (i % 2 ? -1 : 1) * std::exp2(exponent(random));
            // Results below double's normal range (x^7 of a tiny x) have ulps far above 1e-11.
            if (std::fabs(g * std::log2(std::fabs(x))) > 1000 || std::fabs(std::log2(std::fabs(x)) / g) > 1000) continue;
            for (const auto& [value, exact] : {std::pair{curve.apply(x), std::copysign(std::pow(std::fabs(x), g), x)},
                                              std::pair{curve.invert(x), std::copysign(std::pow(std::fabs(x), 1 / g), x)}}) {
                if (exact == 0 || std::isinf(exact)) {
                    EXPECT_EQ(value, exact) << x << " with gamma " << g;
                    continue;
                }
                worst = std::max(worst, std::fabs(value - exact) / std::fabs(exact));
                ++values;
                if (float(value) != float(exact)) ++roundedDifferently;
            }
        }
        EXPECT_LT(worst, 1e-11) << "gamma " << g;
    }
    // Float steps are 6e-8 relative: a float differs only where the exact value lies within
    // the error of a rounding boundary, a few in a million.
    EXPECT_LT(double(roundedDifferently) / double(values), 1e-5) << roundedDifferently << " of " << values;
}

TEST(FilmCurveGamma, ZeroOneInfAndNanAreStdPows) {
    const double inf = std::numeric_limits<double>::infinity();
    for (double g : kGammas) {
        SCOPED_TRACE(g);
        const FilmCurve curve = FilmCurve::gamma(g);
        for (double x : {0.0, -0.0, 1.0, -1.0, inf, -inf}) {
            EXPECT_EQ(curve.apply(x), std::copysign(std::pow(std::fabs(x), g), x)) << x;
            EXPECT_EQ(std::signbit(curve.apply(x)), std::signbit(x)) << x;
        }
        EXPECT_TRUE(std::isnan(curve.apply(std::numeric_limits<double>::quiet_NaN())));
        EXPECT_TRUE(std::isnan(curve.invert(std::numeric_limits<double>::quiet_NaN())));
    }
    // Exact where the logarithm is: powers of two to whole powers.
    EXPECT_EQ(FilmCurve::gamma(2).apply(8.0), 64.0);
    EXPECT_EQ(FilmCurve::gamma(3).apply(-0.25), -1.0 / 64);
}

// The table must be apply() to the bit, on every float: the half values it holds and all the
// others it passes on (half subnormals, values between halves, beyond half's range, Inf, NaN).
TEST(HalfCurveTable, GivesApplysBitsForEveryFloat) {
    const FilmCurve curves[] = {FilmCurve::gamma(2.2), FilmCurve::gamma(0.45),
                                FilmCurve::points({{0, 0}, {0.18, 0.3}, {1, 1}, {4, 2}})};
    for (const FilmCurve& curve : curves) {
        SCOPED_TRACE(curve.describe());
        const filmcomp::kernels::HalfCurveTable table(curve);
        uint64_t checked = 0, mismatched = 0;
        const auto check = [&](uint32_t bits) {
            float x;
            std::memcpy(&x, &bits, sizeof x);
            const double a = table.apply(x), e = curve.apply(x);
            ++checked;
            if (std::memcmp(&a, &e, sizeof a) != 0 && !(std::isnan(a) && std::isnan(e))) ++mismatched;
        };
        // Every float a half can be (as a float's bits: the half's 13 bits shifted up, over all
        // exponents) and its neighbours one float step either side, then a sample of all floats
        // (a prime stride reaches every exponent and mantissa pattern).
        for (uint32_t high = 0; high < (1u << 19); ++high) {
            const uint32_t bits = high << 13;
            check(bits);
            check(bits + 1);
            check(bits - 1);
        }
        for (uint64_t bits = 0; bits <= 0xFFFFFFFFull; bits += 9973) check(uint32_t(bits));
        EXPECT_EQ(mismatched, 0u) << " of " << checked;
        EXPECT_GT(checked, 1000000u);
        // The batch form: a half's entry to the bit, any other value as the curve's batch.
        // Even entries: normal halves (float exponents 113..142, 13 low bits 0); odd: a float step
        // above each, which no half is.
        std::vector<double> values;
        for (uint32_t sign = 0; sign < 2; ++sign)
            for (uint32_t exponent = 113; exponent <= 142; ++exponent)
                for (uint32_t mantissa = 0; mantissa < 1024; mantissa += 3) {
                    const uint32_t half = sign << 31 | exponent << 23 | mantissa << 13;
                    const uint32_t bits[2] = {half, half + 1};
                    for (const uint32_t b : bits) {
                        float x;
                        std::memcpy(&x, &b, sizeof x);
                        values.push_back(x);
                    }
                }
        std::vector<double> batch(values.size()), others(values.size());
        table.applyMany(values.data(), batch.data(), values.size());
        curve.applyMany(values.data(), others.data(), values.size());
        for (size_t i = 0; i < values.size(); ++i) {
            const double expected = i % 2 == 0 ? table.apply(float(values[i])) : others[i];
            EXPECT_TRUE(std::memcmp(&batch[i], &expected, sizeof expected) == 0 || (std::isnan(batch[i]) && std::isnan(expected)))
                << values[i];
        }
    }
}

// The batch path FromFilmSpace takes: as accurate as invert() against pow, the same special
// values as invert() bit for bit (0, -0, subnormals, +-1, Inf, NaN, results beyond double), and
// a points curve's batch is its invert() exactly.
TEST(FilmCurveBatch, InvertManyMatchesInvertWithinItsBound) {
    std::mt19937_64 random(17);
    std::uniform_real_distribution<double> exponent(-150, 128);
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> y{0.0, -0.0, 1.0, -1.0, inf, -inf, std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::denorm_min(), -1e-310, 1e300, -1e-300, 0.5, 2.0};
    for (int i = 0; i < 200000; ++i) y.push_back((i % 2 ? -1 : 1) * std::exp2(exponent(random)));
    long long roundedDifferently = 0, values = 0;
    for (double g : kGammas) {
        const FilmCurve curve = FilmCurve::gamma(g);
        std::vector<double> batch(y.size());
        curve.invertMany(y.data(), batch.data(), y.size());
        double worst = 0;
        for (size_t i = 0; i < y.size(); ++i) {
            const double one = curve.invert(y[i]);
            const double exact = std::copysign(std::pow(std::fabs(y[i]), 1 / g), y[i]);
            if (i < 9 || !std::isfinite(one) || one == 0 || std::fabs(std::log2(std::fabs(y[i])) / g) >= 1000) {
                // The values the batch leaves to libm: invert()'s own bits.
                EXPECT_TRUE(std::memcmp(&batch[i], &one, sizeof one) == 0 || (std::isnan(batch[i]) && std::isnan(one)))
                    << y[i] << " with gamma " << g << ": " << batch[i] << " against " << one;
                continue;
            }
            worst = std::max(worst, std::fabs(batch[i] - exact) / std::fabs(exact));
            ++values;
            if (float(batch[i]) != float(one)) ++roundedDifferently;
        }
        EXPECT_LT(worst, 1e-11) << "gamma " << g;
    }
    EXPECT_LT(double(roundedDifferently) / double(values), 1e-5) << roundedDifferently << " of " << values;
    // In place, as FromFilmSpace calls it.
    const FilmCurve gamma = FilmCurve::gamma(2.2);
    std::vector<double> inPlace(y.begin(), y.begin() + 1000), apart(1000);
    gamma.invertMany(inPlace.data(), apart.data(), 1000);
    gamma.invertMany(inPlace.data(), inPlace.data(), 1000);
    for (size_t i = 0; i < 1000; ++i)
        EXPECT_TRUE(std::memcmp(&inPlace[i], &apart[i], sizeof apart[i]) == 0) << i;
    const FilmCurve points = FilmCurve::points({{0, 0}, {0.18, 0.3}, {1, 1}, {4, 2}});
    // NaN is in no segment: NaN out, not a read past the last one (ASan found it).
    EXPECT_TRUE(std::isnan(points.apply(std::numeric_limits<double>::quiet_NaN())));
    EXPECT_TRUE(std::isnan(points.invert(std::numeric_limits<double>::quiet_NaN())));
    std::vector<double> pointsBatch(2000);
    points.invertMany(y.data() + 13, pointsBatch.data(), 2000);
    for (size_t i = 0; i < 2000; ++i) EXPECT_EQ(pointsBatch[i], points.invert(y[13 + i])) << y[13 + i];
}

}  // namespace
