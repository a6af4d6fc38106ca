#pragma once
// Facts shared by the film-space nodes and the exposure-space ops that run between them.
#include <filmcomp/image.h>

#include <string>
#include <vector>

namespace filmcomp::nodes {

// Metadata keys ToFilmSpace writes.
inline const char* const kFilmCurveKey = "film.curve";        // FilmCurve::describe() text
inline const char* const kFilmChannelsKey = "film.channels";  // comma-separated weighted channels
inline const char* const kFilmLuminance = "film.L";           // the luminance-weight channel

// Film-space values are kept below this magnitude so that a float holds them and the sum of the
// ~2^22 stains that can overlap one pixel cannot overflow either (1e30 * 2^22 < FLT_MAX).
constexpr double kFilmSpaceLimit = 1e30;

// The paper's digital luminance L = 0.3 R + 0.59 G + 0.11 B: ToFilmSpace's default weights, and
// what Flare measures brightness by on ordinary images.
constexpr double kPaperLuminance[3] = {0.3, 0.59, 0.11};

inline bool isFilmSpace(const ImageInfo& info) { return info.metadata.count(kFilmCurveKey) > 0; }

// Channels carrying L-weighted values (R, G, B, A and film.L) of a film-space image, in order.
std::vector<std::string> filmWeightedChannels(const ImageInfo& info);

}  // namespace filmcomp::nodes
