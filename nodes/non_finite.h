#pragma once
// The one policy for NaN and Inf pixel values entering numeric work (film space, scatters): NaN
// becomes 0 (it carries no light), +-Inf the largest float of that sign (the brightest value
// there is, limited downstream like any highlight). Replacements are counted per tile and
// reported, so the user is told how many values were poisoned instead of finding NaN rows.
#include <filmcomp/node.h>

#include <cfloat>
#include <cmath>

namespace filmcomp::nodes {

inline const char* const kNanEvent = "NaN input values replaced by 0";
inline const char* const kInfEvent = "infinite input values replaced by +-3.4e38";

class NonFiniteSanitiser {
public:
    float finite(float v) {
        if (std::isfinite(v)) return v;
        if (std::isnan(v)) {
            ++nans_;
            return 0.f;
        }
        ++infinities_;
        return std::copysign(FLT_MAX, v);
    }
    long long replaced() const { return nans_ + infinities_; }
    void report(TileContext& ctx) const {
        ctx.count(kNanEvent, nans_);
        ctx.count(kInfEvent, infinities_);
    }

private:
    long long nans_ = 0, infinities_ = 0;
};

}  // namespace filmcomp::nodes
