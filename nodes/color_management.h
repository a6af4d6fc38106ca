#pragma once
// Colour management policy: which OpenColorIO config is used, what colour space an image is in,
// and what `colorspace: auto` means when an image is read or written. No colour-space name is
// written here: everything comes from the config's roles, its file rules and the files' own tags.
#include <filmcomp/error.h>
#include <filmcomp/image.h>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace filmcomp::nodes {

namespace OCIO = OCIO_NAMESPACE;

// --- The config -------------------------------------------------------------------------------

// The shipped config's possible places, in the order they are tried:
// <dir>/../share/filmcomp/ocio/config.ocio for the directory of the running program and then of
// the module holding this code (libfilmcomp.so in <prefix>/lib, or the Python module in
// <prefix>/lib/python3/dist-packages, which also tries <dir>/../../../share). A build tree puts
// the program in build/bin and a copy of nodes/ocio/config.ocio in build/share, so in-tree and
// installed programs look alike.
std::vector<std::string> shippedConfigCandidates();

// The same config compiled into the library, used when no candidate exists: a program linked
// statically against libfilmcomp has no prefix to look in.
const char* builtInConfigText();

// The config named by `ocioEnv` (the value of $OCIO) when it is set and not empty, else the first
// shipped candidate that exists, else the built-in copy (path empty). Throws Error saying which
// file failed and why.
struct OcioConfigFile {
    std::string path;  // empty for the built-in copy
    bool fromEnvironment = false;
};
OcioConfigFile findOcioConfig(const char* ocioEnv);
OCIO::ConstConfigRcPtr loadOcioConfig(const char* ocioEnv);

// The config of this process: loadOcioConfig($OCIO), loaded once on first use (thread-safe), so
// changing $OCIO afterwards has no effect. ocioConfigPath() is the file it came from (empty for
// the built-in copy).
const OCIO::ConstConfigRcPtr& ocioConfig();
const std::string& ocioConfigPath();

// --- Colour spaces ----------------------------------------------------------------------------

// The config's own spelling of `name` (a colour space, role or alias; case does not matter).
// Throws Error naming `name`, the config file and every colour space it has when it is not one.
std::string requireColorSpace(const OCIO::Config& config, const std::string& name);

bool isDataColorSpace(const OCIO::Config& config, const std::string& name);

// OCIO's CPU processor from colour space `from` to `to`; throws Error naming both and the config
// when OCIO cannot build it (a LUT file missing, say).
OCIO::ConstCPUProcessorRcPtr colorSpaceProcessor(const OCIO::Config& config, const std::string& from,
                                                 const std::string& to);

// True when converting `name` to the scene_linear role is a linear map (a matrix, or nothing):
// the space holds linear light, so it may flow through the graph and be written to float files
// as it is. Found by probing the conversion, since OCIO 2.1 cannot say so itself. Data spaces are
// not linear light.
bool isLinearColorSpace(const OCIO::Config& config, const std::string& name);

// The working space: the scene_linear role. Throws Error when the config has none.
std::string workingColorSpace(const OCIO::Config& config);

// The display-referred space integer files (8/16-bit PNG, JPEG, TIFF, DPX) hold by default: the
// first of the roles matte_paint, texture_paint, color_picking whose space is not linear light
// (configs map some of them to linear spaces, which cannot hold display-encoded values). Throws Error
// naming the config and the roles when there is none.
std::string displayReferredColorSpace(const OCIO::Config& config);

// --- Images -----------------------------------------------------------------------------------

// Every image carries its colour space in this metadata key: Read sets it, ColorSpace and
// OCIODisplay change it, every other node passes it on. Absent means the working space.
inline constexpr const char* kColorSpaceKey = "oiio:ColorSpace";
std::string colorSpaceOf(const ImageInfo& info, const OCIO::Config& config);

// The encoding (a non-linear colour space) Read decoded the image's pixels from, kept while the
// image stays in the space Read decoded to: nodes that change the colour space drop it. Write's
// auto encodes back to it, so a Rec.709 PNG read and written again changes no pixel.
inline constexpr const char* kDecodedFromKey = "filmcomp:decodedFrom";

// --- Files ------------------------------------------------------------------------------------

// The colour space a file's pixels are in when Read says `colorspace: auto`, and why: the name
// the file stores (filmcomp's EXR `colorSpace` attribute, or OIIO's oiio:ColorSpace) when the
// config knows it; else an EXR's chromaticities when a linear space of the config has those
// primaries (knownChromaticities); else OIIO's generic tags ("linear" is the scene_linear role, "sRGB" the
// display-referred one); else a file rule of the config other than its default; else the
// scene_linear role for float pixels and displayReferredColorSpace() for integer ones.
struct FileColorSpace {
    std::string name;
    std::string reason;  // e.g. "its oiio:ColorSpace tag", "file rule 'png'", "role scene_linear"
};
// `formatName` is OIIO's (ImageInput::format_name(), e.g. "openexr", "png").
FileColorSpace fileColorSpace(const OCIO::Config& config, const OIIO::ImageSpec& spec,
                              const std::string& path, const std::string& formatName);

// The space an image in colour space `imageSpace` enters the graph in once read: its own when
// that is linear light or data (an ACEScg EXR stays ACEScg, so Read -> Write changes nothing),
// else the working space (sRGB, Rec.709 and log encodings are decoded).
std::string graphColorSpace(const OCIO::Config& config, const std::string& imageSpace);

// What Write's `colorspace: auto` writes `image` as. Data, and spaces that are already encoded,
// stay as they are. Linear light goes to an integer file encoded as Read decoded it
// (kDecodedFromKey), else as displayReferredColorSpace(). A float file holds the image's own
// space, unless the format cannot store its name (`namesColorSpace` false: TIFF, HDR): then
// scene_linear, which is what Read's auto takes such a file to hold. Only PNG and EXR files
// store any name, so in other integer files the encoding is the display-referred one.
std::string autoWriteColorSpace(const OCIO::Config& config, const ImageInfo& image, bool integerFile,
                                bool namesColorSpace);

// EXR string attribute that names the colour space of the pixels in the files filmcomp writes.
// OIIO 2.4 neither writes nor reads oiio:ColorSpace in EXR headers (it reports every EXR as
// "Linear"), so the name travels in an attribute of its own.
inline constexpr const char* kExrColorSpaceAttribute = "colorSpace";

// The primaries and white point of `name` as OpenEXR's `chromaticities` attribute (red x y,
// green x y, blue x y, white x y) when they are known: the space is linear light, the config has
// an aces_interchange role to measure it against, and the measured primaries are those of a
// published gamut (Rec.709/sRGB, P3-D65, Rec.2020, ACES AP0, ACES AP1), whose exact values are
// given. Empty otherwise.
std::optional<std::array<float, 8>> knownChromaticities(const OCIO::Config& config,
                                                        const std::string& name);

// --- Displays ---------------------------------------------------------------------------------

// An OCIO display and view (e.g. "sRGB" / "Standard"), as Nuke's Viewer and Write offer them. An
// empty display means the config's default display, an empty view that display's default view.
struct DisplayView {
    std::string display;
    std::string view;
};
// Resolves defaults and checks both names; throws Error naming the config and listing the known
// displays, or the known views of the display.
DisplayView resolveDisplayView(const OCIO::Config& config, const DisplayView& asked);
// The colour space the pixels are in after the display transform: the view's colour space (or
// display colour space for views built on a view transform).
std::string displayViewColorSpace(const OCIO::Config& config, const DisplayView& resolved);

}  // namespace filmcomp::nodes
