#include "nodes/write.h"

#include "nodes/channels.h"
#include "nodes/color_transform.h"
#include "nodes/film_space.h"

#include <filmcomp/output_file.h>

#include <OpenImageIO/imageio.h>

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

namespace filmcomp::nodes {
namespace {

namespace fs = std::filesystem;

enum class Bits { U8, U10, U12, U16, Half, Float };

const std::vector<std::string> kBitsChoices = {"auto", "8", "10", "12", "16", "half", "float"};
const std::vector<std::string> kExrCompressions = {"none", "zip",   "zips", "piz",
                                                   "rle",  "pxr24", "b44",  "dwaa"};

std::string bitsName(Bits bits) {
    switch (bits) {
        case Bits::U8: return "8";
        case Bits::U10: return "10";
        case Bits::U12: return "12";
        case Bits::U16: return "16";
        case Bits::Half: return "half";
        case Bits::Float: break;
    }
    return "float";
}

// `text` is one of kBitsChoices other than "auto" (the graph checked it).
Bits parseBits(const std::string& text) {
    for (Bits bits : {Bits::U8, Bits::U10, Bits::U12, Bits::U16, Bits::Half})
        if (bitsName(bits) == text) return bits;
    return Bits::Float;
}

bool isFloat(Bits bits) { return bits == Bits::Half || bits == Bits::Float; }

// How many bits an integer code has; only for integer Bits.
int codeBits(Bits bits) {
    switch (bits) {
        case Bits::U8: return 8;
        case Bits::U10: return 10;
        case Bits::U12: return 12;
        default: break;
    }
    return 16;
}

// What OIIO is handed: 10- and 12-bit codes travel in 16-bit values (oiio:BitsPerSample says
// how many bits the file keeps).
OIIO::TypeDesc pixelType(Bits bits) {
    switch (bits) {
        case Bits::U8: return OIIO::TypeDesc::UINT8;
        case Bits::U10:
        case Bits::U12:
        case Bits::U16: return OIIO::TypeDesc::UINT16;
        case Bits::Half: return OIIO::TypeDesc::HALF;
        case Bits::Float: break;
    }
    return OIIO::TypeDesc::FLOAT;
}

// Channels a format that knows colour and alpha only by position can hold: R, G, B or one grey
// channel, with or without alpha.
struct ColorLayout {
    bool grey;
    bool alpha;

    bool operator==(const ColorLayout& other) const { return grey == other.grey && alpha == other.alpha; }
    // The names the channels read back with.
    std::vector<std::string> names() const {
        std::vector<std::string> channels = grey ? std::vector<std::string>{"Y"} : std::vector<std::string>{"R", "G", "B"};
        if (alpha) channels.push_back("A");
        return channels;
    }
};

const ColorLayout kRgb{false, false}, kRgba{false, true}, kGrey{true, false}, kGreyAlpha{true, true};

// "RGB, RGBA, Y (Y = one grey channel)"
std::string describeLayouts(const std::vector<ColorLayout>& layouts) {
    std::vector<std::string> names;
    bool grey = false;
    for (const ColorLayout& layout : layouts) {
        names.push_back(OIIO::Strutil::join(layout.names(), ""));
        grey = grey || layout.grey;
    }
    const std::string text = OIIO::Strutil::join(names, ", ");
    return grey ? text + " (Y = one grey channel)" : text;
}

// What each supported file format can hold, and so what Write does with it.
struct FileFormat {
    enum class Kind { Exr, Tiff, Png, Jpeg, Dpx, Hdr };
    Kind kind;
    std::string name;
    std::vector<std::string> extensions;
    std::vector<Bits> bits;            // those the format holds; the first is `bits: auto`
    std::vector<ColorLayout> layouts;  // the colour channels it holds; empty = any named channels
    bool unassociatedAlpha;            // the file stores colour not multiplied by alpha
    bool dataWindow;                   // else the file holds the display window and nothing outside it
    int maxSide;                       // largest width or height; 0 = no limit worth checking
};

const std::vector<FileFormat>& fileFormats() {
    using K = FileFormat::Kind;
    static const std::vector<FileFormat> formats = {
        {K::Exr, "EXR", {".exr"}, {Bits::Float, Bits::Half}, {}, false, true, 0},
        // OIIO writes half TIFFs as float, so half is not offered.
        {K::Tiff, "TIFF", {".tif", ".tiff"}, {Bits::U16, Bits::U8, Bits::Float}, {}, false, false, 0},
        {K::Png, "PNG", {".png"}, {Bits::U8, Bits::U16}, {kRgb, kRgba, kGrey, kGreyAlpha}, true, false, 0},
        // libjpeg exits the process on larger images instead of returning an error.
        {K::Jpeg, "JPEG", {".jpg", ".jpeg"}, {Bits::U8}, {kRgb, kGrey}, false, false, 65500},
        // OIIO 2.4's DPX writer aborts the process on two channels, so no grey with alpha.
        {K::Dpx, "DPX", {".dpx"}, {Bits::U10, Bits::U8, Bits::U12, Bits::U16}, {kRgb, kRgba, kGrey}, false, false, 0},
        // Radiance RGBE: three channels sharing one exponent, no alpha, no windows.
        {K::Hdr, "HDR", {".hdr"}, {Bits::Float}, {kRgb}, false, false, 0},
    };
    return formats;
}

// The format named by the file's extension; throws Error listing the supported ones.
// "float, half": the `bits` a format takes, its auto first.
std::string bitsNames(const FileFormat& format) {
    std::vector<std::string> names;
    for (Bits bits : format.bits) names.push_back(bitsName(bits));
    return OIIO::Strutil::join(names, ", ");
}

// "EXR float, half; TIFF 16, 8, float; ...": what `bits` each format takes.
std::string bitsPerFormat() {
    std::vector<std::string> formats;
    for (const FileFormat& format : fileFormats()) formats.push_back(format.name + " " + bitsNames(format));
    return OIIO::Strutil::join(formats, "; ");
}

std::string extensions() {
    std::vector<std::string> all;
    for (const FileFormat& format : fileFormats())
        for (const std::string& extension : format.extensions) all.push_back(extension);
    return OIIO::Strutil::join(all, ", ");
}

const FileFormat& formatOf(const fs::path& file) {
    const std::string extension = OIIO::Strutil::lower(file.extension().string());
    for (const FileFormat& format : fileFormats())
        for (const std::string& candidate : format.extensions)
            if (candidate == extension) return format;
    throw Error("cannot tell the file format from the extension of '" + file.string() +
                "' (supported: " + extensions() + ")");
}

// What `channels:` asks for: a preset, or channel names.
struct ChannelRequest {
    enum class Preset { Rgb, Rgba, All, Named };
    Preset preset;
    std::string said;                // how messages quote it: "channels: rgba"
    std::vector<std::string> names;  // for Named
};

const std::vector<std::pair<std::string, ChannelRequest::Preset>> kChannelPresets = {
    {"rgb", ChannelRequest::Preset::Rgb}, {"rgba", ChannelRequest::Preset::Rgba}, {"all", ChannelRequest::Preset::All}};

// The file's pixels: `channels` of `image` over `region`, zero where the image has none.
ImageBuffer selectPixels(const ImageBuffer& image, const std::vector<int>& channels,
                         const Box2i& region) {
    ImageBuffer selected(region, int(channels.size()));
    const Box2i overlap = intersect(region, image.box());
    for (int y = overlap.y0; y < overlap.y1; ++y) {
        const float* from = image.pixel(overlap.x0, y);
        float* to = selected.pixel(overlap.x0, y);
        for (int x = overlap.x0; x < overlap.x1; ++x) {
            for (size_t c = 0; c < channels.size(); ++c) to[c] = from[channels[c]];
            from += image.channels();
            to += channels.size();
        }
    }
    return selected;
}

// Clamps to [0, 1] and rounds to the nearest of the 2^bits codes; NaN becomes 0. A code narrower
// than T is stored as the T value nearest to it (code 100 of 10 bits as 6406 of 16): OIIO's DPX
// writer keeps the top bits of what it is given, which truncates values between codes but gives
// back exactly the code of each such value.
template <typename T>
std::vector<T> quantise(const ImageBuffer& pixels, int bits) {
    const float top = float((1u << bits) - 1);
    const double storedPerCode = double(std::numeric_limits<T>::max()) / top;
    std::vector<T> stored(pixels.pixelCount() * size_t(pixels.channels()));
    const float* v = pixels.data();
    for (T& value : stored) {
        const float clamped = *v > 0 ? std::min(*v, 1.0f) : 0.0f;
        const float code = std::floor(clamped * top + 0.5f);
        value = T(std::lround(double(code) * storedPerCode));
        ++v;
    }
    return stored;
}

// RGBE holds neither negative values nor any from 2^127 up, and OIIO's encoder makes garbage of
// them (a negative channel wraps to a large positive one, an overflow blackens the pixel): they
// are clamped to what it holds, NaN becoming 0 as in integer files.
void clampToRgbe(ImageBuffer& pixels) {
    const float largest = std::ldexp(255.0f / 256.0f, 127);
    float* v = pixels.data();
    for (size_t i = 0; i < pixels.pixelCount() * size_t(pixels.channels()); ++i, ++v)
        *v = *v > 0 ? std::min(*v, largest) : 0.0f;
}

class WriteNode final : public Node {
public:
    explicit WriteNode(const NodeParams& params)
        : Node(params.decl()),
          path_(params.path("file")),
          fileWhere_(params.where("file")),
          format_(params.at("file", [&]() -> const FileFormat& { return formatOf(path_); })),
          bits_(bitsParam(params)),
          keepsFileTypes_(format_.kind == FileFormat::Kind::Exr && params.string("bits") == "auto"),
          compression_(params.string("compression")),
          quality_(params.integer("quality")),
          channels_(channelsParam(params)),
          channelsWhere_(params.where("channels")),
          colorSpace_(colorSpaceParam(params)),
          displayView_(displayViewParam(params)),
          colorWhere_(params.where(params.has("colorspace") ? "colorspace" : params.has("display") ? "display" : "view")) {
        if (params.has("compression") && format_.kind != FileFormat::Kind::Exr)
            params.fail("compression", "compression applies to EXR files only; " + format_.name +
                                           " files use their format's lossless default");
        if (params.has("quality") && format_.kind != FileFormat::Kind::Jpeg)
            params.fail("quality", "quality applies to JPEG files only");
        if (!colorSpace_.empty() && displayView_)
            params.fail("colorspace", "colorspace and display/view both choose what the file holds: give a "
                                      "colour space to convert to, or a display and view (the file then holds "
                                      "the view's colour space), not both");
    }

    // Whether the file can be written there, the layout and the colour plan are checked here
    // too, so `validate` finds what `render` would (a render describes its outputs before it
    // computes any pixel).
    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const override {
        if (const std::string why = whyCannotWrite(path_.string()); !why.empty())
            throw Error(cannotWrite(why), fileWhere_, id());
        fileLayout(*inputs[0]);
        fileColor(*inputs[0]);
        return *inputs[0];
    }

    // Which channels the file takes and what colour space it holds depend on the image, known
    // from its ImageInfo only: settled here, before any of its pixels is computed, so a scene
    // that cannot be written fails at once.
    PlanPtr prepare(PrepareContext& ctx) const override {
        const ImageInfo& info = ctx.outputInfo();
        auto plan = std::make_shared<FilePlan>(fileLayout(info), fileColor(info), ctx.settings().fileTimestamps);
        if (keepsFileTypes_) plan->channelTypes = keptFileTypes(info, plan->layout, ctx);
        return plan;
    }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override { ctx.forwardInput(0); }
    bool isOutput() const override { return true; }
    std::vector<std::string> filesWritten() const override { return {path_.string()}; }

    // TemporaryOutput's errors name the file; the engine adds the node and its scene position.
    // Band by band: the engine computes a band's rows, they are converted and encoded, then the
    // next; so the render holds a band of the file, not a frame (and a float one at that).
    bool streamsOutput() const override { return true; }
    void writeOutput(ImageBuffer, const Plan& plan, const OutputContext& ctx) const override {
        const FilePlan& file = planAs<FilePlan>(plan);
        TemporaryOutput temporary(path_.string());
        save(temporary, file, fileSpec(file, ctx.info()), ctx);
        temporary.commit();
    }

private:
    // Which pixels the file holds: `region`, and channel i of the file is channel sources[i]
    // of the image, called names[i].
    struct FileLayout {
        Box2i region;
        std::vector<int> sources;
        std::vector<std::string> names;
    };

    struct FileColor {
        std::string space;        // the file's, which its header names
        ColorTransform fromImage;  // the image's colour space to the file's
    };

    // How this render's file is made, settled in prepare().
    struct FilePlan : Plan {
        FilePlan(FileLayout l, FileColor c, bool t) : layout(std::move(l)), color(std::move(c)), timestamps(t) {}
        FileLayout layout;
        FileColor color;
        bool timestamps;  // RenderSettings::fileTimestamps
        std::vector<OIIO::TypeDesc> channelTypes;  // one per file channel; empty = all pixelType(bits_)
    };

    // EXR's bits: auto, as oiiotool copies a file: a channel read from a half file stays half
    // (half the bytes to compress, the precision it had), any other (float, integer, made by a
    // node) is float. Film-space values (L * F(c), far beyond half's 65504 for a bright light)
    // are float; back from film space the colour is the file's again. Empty when every channel
    // is float.
    std::vector<OIIO::TypeDesc> keptFileTypes(const ImageInfo& info, const FileLayout& layout,
                                              PrepareContext& ctx) const {
        if (isFilmSpace(info)) return {};
        std::vector<OIIO::TypeDesc> types;
        std::vector<std::string> half, other;
        for (size_t i = 0; i < layout.sources.size(); ++i) {
            const auto type = info.metadata.find(fileTypeKey(info.channels[size_t(layout.sources[i])]));
            const bool keptHalf = type != info.metadata.end() && type->second == "half";
            types.push_back(keptHalf ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
            (keptHalf ? half : other).push_back(layout.names[i]);
        }
        if (half.empty()) return {};
        ctx.note("bits: auto = half for " + OIIO::Strutil::join(half, ", ") + " (read from half)" +
                 (other.empty() ? "" : ", float for " + OIIO::Strutil::join(other, ", ")));
        return types;
    }

    Bits bitsParam(const NodeParams& params) const {
        const std::string text = params.string("bits");
        if (text == "auto") return format_.bits.front();
        const Bits bits = parseBits(text);
        if (std::find(format_.bits.begin(), format_.bits.end(), bits) == format_.bits.end()) {
            params.fail("bits", format_.name + " files hold bits " + bitsNames(format_) + ", not " + text);
        }
        return bits;
    }

    // As Nuke's Write: float files of the formats that hold any channels are working files and
    // keep them all; every other file is a picture, so R, G, B (an alpha nobody asked for made
    // most of examples/chain.yaml's PNG transparent).
    ChannelRequest channelsParam(const NodeParams& params) const {
        using Preset = ChannelRequest::Preset;
        const Value& value = params.value("channels");
        if (value.isString() && value.asString() == "auto") {
            const bool all = format_.layouts.empty() && isFloat(bits_);
            // TIFF's default depends on its bits.
            const std::string depth = format_.layouts.empty() ? bitsName(bits_) + (isFloat(bits_) ? " " : "-bit ") : "";
            return {all ? Preset::All : Preset::Rgb,
                    std::string("channels: ") + (all ? "all" : "rgb") + " (the default for " + depth +
                        format_.name + " files)",
                    {}};
        }
        if (value.isString())
            for (const auto& [name, preset] : kChannelPresets)
                if (value.asString() == name) return {preset, "channels: " + name, {}};
        if (value.isList() && !value.asList().empty()) {
            ChannelRequest request{Preset::Named, "channels: [", {}};
            for (const Value& name : value.asList()) {
                const std::string& text = name.asString();
                if (std::find(request.names.begin(), request.names.end(), text) != request.names.end())
                    params.fail("channels", "channel '" + text + "' is listed twice");
                request.names.push_back(text);
            }
            request.said += OIIO::Strutil::join(request.names, ", ") + "]";
            return request;
        }
        params.fail("channels", "expected auto, rgb, rgba, all or a list of channel names, got " +
                                    (value.isString() ? "'" + value.asString() + "'" : value.describe()));
    }

    // The colour space `colorspace:` names, in the config's spelling; empty for auto, which
    // depends on the image (prepare()).
    std::string colorSpaceParam(const NodeParams& params) const {
        const std::string name = params.string("colorspace");
        if (name == "auto") return "";
        return params.at("colorspace", [&] { return requireColorSpace(*ocioConfig(), name); });
    }

    std::optional<DisplayView> displayViewParam(const NodeParams& params) const {
        if (!params.has("display") && !params.has("view")) return std::nullopt;
        const OCIO::Config& config = *ocioConfig();
        // The display alone first, so that a wrong view is reported at `view`.
        const DisplayView asked = displayViewParams(params);
        const DisplayView display = params.at("display", [&] { return resolveDisplayView(config, {asked.display, ""}); });
        return params.at("view", [&] { return resolveDisplayView(config, {display.display, asked.view}); });
    }

    FileLayout fileLayout(const ImageInfo& info) const {
        FileLayout layout;
        layout.region = format_.dataWindow || info.format.empty() ? info.dataWindow : info.format;
        if (layout.region.empty())
            fail(cannotWrite("the image is empty (data window " + describe(info.dataWindow) + ")"));
        if (format_.maxSide > 0 &&
            std::max(layout.region.width(), layout.region.height()) > format_.maxSide)
            fail(cannotWrite(format_.name + " images are at most " +
                             std::to_string(format_.maxSide) + " pixels wide and high"));
        layout.sources = requestedChannels(info);
        if (format_.layouts.empty()) {
            for (int c : layout.sources) layout.names.push_back(info.channels[size_t(c)]);
        } else {
            // These formats know colour and alpha by position: name them as they will read back.
            layout.names = colorLayoutOf(info, layout.sources).names();
        }
        return layout;
    }

    // The image's channels `channels:` asks for, in file order.
    std::vector<int> requestedChannels(const ImageInfo& info) const {
        using Preset = ChannelRequest::Preset;
        std::vector<int> sources;
        if (channels_.preset == Preset::All) {
            for (size_t c = 0; c < info.channels.size(); ++c) sources.push_back(int(c));
        } else if (channels_.preset == Preset::Named) {
            for (const std::string& name : channels_.names) {
                const int c = info.channelIndex(name);
                if (c < 0) failAtChannels(noChannel("the image", name, info));
                sources.push_back(c);
            }
        } else {
            const ColorChannels colour = ColorChannels::of(info);
            if (colour.color.empty())
                failAtChannels(cannotWrite(format_.name + " needs colour channels (R, G, B or one grey channel) for " +
                                           channels_.said + " and the image has none " + channelsItHas(info) +
                                           (format_.layouts.empty() ? "; write them with channels: all" : "")));
            sources = colour.color;
            if (channels_.preset == Preset::Rgba) {
                if (colour.alpha < 0)
                    failAtChannels("channels: rgba, but the image has no alpha channel A " + channelsItHas(info) +
                                   "; use channels: rgb");
                sources.push_back(colour.alpha);
            }
        }
        return sources;
    }

    // Which of the format's colour layouts the channels `sources` of the image make.
    ColorLayout colorLayoutOf(const ImageInfo& info, const std::vector<int>& sources) const {
        const ColorChannels colour = ColorChannels::of(info);
        std::vector<int> colourAndAlpha = colour.color;
        colourAndAlpha.push_back(colour.alpha);
        const bool alpha = colour.alpha >= 0 && sources == colourAndAlpha;
        const ColorLayout layout{colour.color.size() == 1, alpha};
        const bool held = std::find(format_.layouts.begin(), format_.layouts.end(), layout) != format_.layouts.end();
        if (!colour.color.empty() && (alpha || sources == colour.color) && held) return layout;
        std::vector<std::string> names;
        for (int c : sources) names.push_back(info.channels[size_t(c)]);
        failAtChannels(format_.name + " files hold " + describeLayouts(format_.layouts) + ", not " + OIIO::Strutil::join(names, ", ") +
                       " (" + channels_.said + "); EXR and TIFF files hold any channels");
    }

    // The file's colour space and the conversion to it from the image's.
    FileColor fileColor(const ImageInfo& info) const {
        const OCIO::Config& config = *ocioConfig();
        const std::string imageSpace = colorSpaceOf(info, config);
        try {
            if (displayView_)
                return {displayViewColorSpace(config, *displayView_), ColorTransform(imageSpace, *displayView_)};
            const std::string fileSpace =
                colorSpace_.empty() ? autoWriteColorSpace(config, info, !isFloat(bits_), namesColorSpace()) : colorSpace_;
            return {fileSpace, ColorTransform(imageSpace, fileSpace)};
        } catch (const Error& e) {
            // Only the user knows what colour data values (a matte, a raw read) stand for.
            const std::string hint =
                isDataColorSpace(config, imageSpace)
                    ? "; to write data as colour, first say which colour space its values are in with a "
                      "ColorSpace node with an explicit from:, or leave colorspace: auto to write them unchanged"
                    : "";
            throw Error(e.message() + hint, colorWhere_, id());
        }
    }

    // The file's channels over the file's region, in the file's colour space, with alpha as the
    // format stores it.
    // The file's pixels of `region` (rows of the file's region) from the image's rows there.
    ImageBuffer filePixels(ImageBuffer image, const FilePlan& plan, const Box2i& region) const {
        const FileLayout& layout = plan.layout;
        // The image itself when the file takes all its channels in order over its box: a band
        // is not copied just to be written.
        bool allChannels = int(layout.sources.size()) == image.channels() && region == image.box();
        for (size_t c = 0; allChannels && c < layout.sources.size(); ++c) allChannels = layout.sources[c] == int(c);
        ImageBuffer pixels = allChannels ? std::move(image) : selectPixels(image, layout.sources, region);
        ImageInfo described;
        described.channels = layout.names;
        const ColorChannels colour = ColorChannels::of(described);
        // Transfer curves apply to colour before it is multiplied by alpha, so unpremultiply in
        // linear light first: the reverse of what Read does.
        if (format_.unassociatedAlpha) unpremultiply(pixels, colour);
        plan.color.fromImage.apply(pixels, colour);
        if (format_.kind == FileFormat::Kind::Hdr) clampToRgbe(pixels);
        return pixels;
    }

    OIIO::ImageSpec fileSpec(const FilePlan& plan, const ImageInfo& info) const {
        const Box2i& box = plan.layout.region;
        OIIO::ImageSpec spec(box.width(), box.height(), int(plan.layout.names.size()), pixelType(bits_));
        spec.x = box.x0;
        spec.y = box.y0;
        const Box2i display = info.format.empty() ? box : info.format;
        spec.full_x = display.x0;
        spec.full_y = display.y0;
        spec.full_width = display.width();
        spec.full_height = display.height();
        spec.channelnames = plan.layout.names;
        spec.alpha_channel = indexOf(plan.layout.names, "A");
        spec.z_channel = indexOf(plan.layout.names, "Z");
        if (bits_ == Bits::U10 || bits_ == Bits::U12) spec.attribute("oiio:BitsPerSample", codeBits(bits_));
        const auto& types = plan.channelTypes;
        if (!types.empty() && std::all_of(types.begin(), types.end(), [&](OIIO::TypeDesc t) { return t == types[0]; }))
            spec.set_format(types[0]);
        else if (!types.empty())
            spec.channelformats = types;  // OIIO converts the float rows to each channel's type
        tagColorSpace(spec, plan.color.space);
        // Our colour is already unassociated (filePixels); OIIO must not divide it again.
        if (format_.unassociatedAlpha) spec.attribute("oiio:UnassociatedAlpha", 1);
        if (format_.kind == FileFormat::Kind::Exr) spec.attribute("compression", compression_);
        if (format_.kind == FileFormat::Kind::Jpeg)
            spec.attribute("compression", "jpeg:" + std::to_string(quality_));
        setDateTime(spec, plan.timestamps);
        return spec;
    }

    // Whether the format keeps the colour space's name (see tagColorSpace).
    bool namesColorSpace() const { return format_.kind == FileFormat::Kind::Exr || format_.kind == FileFormat::Kind::Png; }

    // Names the file's colour space wherever its format keeps one, so Read's auto finds it again:
    // OIIO stores oiio:ColorSpace as text in PNG, but of TIFF and JPEG keeps only "sRGB", and of
    // HDR nothing (it reads every HDR as linear).
    void tagColorSpace(OIIO::ImageSpec& spec, const std::string& space) const {
        const OCIO::Config& config = *ocioConfig();
        spec.attribute("oiio:ColorSpace", space);
        if (format_.kind == FileFormat::Kind::Exr) {
            // OIIO 2.4 drops oiio:ColorSpace from EXR headers; chromaticities tell other programs.
            spec.attribute(kExrColorSpaceAttribute, space);
            if (const auto primaries = knownChromaticities(config, space))
                spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), primaries->data());
        }
        // OIIO's DPX writer turns only the name "Linear" into the Linear transfer code: another
        // linear space (ACEScg) needs it said directly.
        if (format_.kind == FileFormat::Kind::Dpx && isLinearColorSpace(config, space))
            spec.attribute("dpx:Transfer", "Linear");
    }

    // OIIO's EXR and TIFF writers stamp the time of writing (EXR capDate, TIFF DateTime) into
    // every file whose spec holds no DateTime (exroutput.cpp, tiffoutput.cpp; OpenEXR and libtiff
    // add nothing themselves), so two renders of one scene would differ. Without timestamps the
    // spec holds one they write nothing for: TIFF skips a null string; EXR writes an empty
    // capDate, which OIIO reads back as no DateTime (every other value OIIO's EXR writer declines
    // is reported on stderr by Debian's OIIO, built with debug messages on).
    void setDateTime(OIIO::ImageSpec& spec, bool timestamps) const {
        if (timestamps) {
            const std::time_t now = std::time(nullptr);
            std::tm local{};
            localtime_r(&now, &local);
            char text[32];
            std::strftime(text, sizeof text, "%Y:%m:%d %H:%M:%S", &local);
            spec.attribute("DateTime", text);
            // capDate is local time; OpenEXR's utcOffset tells which (UTC = local + utcOffset).
            if (format_.kind == FileFormat::Kind::Exr) spec.attribute("utcOffset", float(-local.tm_gmtoff));
        } else if (format_.kind == FileFormat::Kind::Exr) {
            spec.attribute("DateTime", "");
        } else if (format_.kind == FileFormat::Kind::Tiff) {
            const char* none = nullptr;
            spec.attribute("DateTime", OIIO::TypeString, &none);
        }
    }

    // OIIO opens the temporary's open file (TemporaryOutput::reopenPath), never its name; the
    // format comes from the target's extension. (OIIO 2.4's TIFF writer cannot write through an
    // IOProxy: libtiff reads back what it wrote.) Rows go out in bands, not by one write_image(),
    // whose progress callback OIIO 2.4 calls once per 64 MB (once for a 4K half-float frame):
    // after each band the render learns how far the file is, and a render cancelled meanwhile
    // stops there; the temporary then goes, and the render ends Cancelled.
    //
    // A band is encoded on a thread of its own while the engine computes the next one. Taking
    // turns, each left the other's cores idle: OpenEXR compresses a band's blocks on its own
    // threads and the engine's workers waited meanwhile, then the reverse. The bytes are the same:
    // bands are still encoded one after the other, in order, by one ImageOutput.
    void save(const TemporaryOutput& temporary, const FilePlan& plan, const OIIO::ImageSpec& spec,
              const OutputContext& ctx) const {
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path_.string());
        if (!out) fail(cannotWrite(OIIO::geterror()));
        const std::string& file = temporary.reopenPath();
        // A multiple of every EXR compression's block of rows (1, 16, 32, 256): no band ends
        // inside a block. A 4K frame is then 9 bands.
        constexpr int kBandRows = 256;
        const Box2i& region = plan.layout.region;
        // The band being encoded; declared after `out`, so an exception waits for it before
        // `out` goes. Its result is OIIO's error ("" when written), which OIIO keeps per thread.
        std::future<std::string> encoding;
        int encodedTo = region.y0;  // the end of the band `encoding` writes
        auto finishEncoding = [&] {
            if (!encoding.valid()) return;
            const std::string error = encoding.get();
            if (!error.empty()) fail(cannotWrite(aboutTarget(error, file)));
            ctx.progress(double(encodedTo - region.y0) / double(region.height()));
        };
        for (int y = region.y0; y < region.y1; y += kBandRows) {
            if (ctx.cancelled()) throw Cancelled();
            const int end = std::min(region.y1, y + kBandRows);
            const Box2i band{region.x0, y, region.x1, end};
            ImageBuffer pixels = filePixels(ctx.rows(y, end), plan, band);
            finishEncoding();
            // Opened once the first band is computed: an input that cannot be read (a broken
            // file, a node's error) is reported as such, not as what an encoder makes of its
            // header (OpenEXR runs out of memory on a window the reader would refuse).
            if (y == region.y0 && !out->open(file, spec)) fail(cannotWrite(aboutTarget(out->geterror(), file)));
            encoding = std::async(std::launch::async, [this, &out, pixels = std::move(pixels), y, end] {
                return encode(*out, pixels, y, end) ? std::string() : out->geterror();
            });
            encodedTo = end;
        }
        finishEncoding();
        if (region.empty() && !out->open(file, spec)) fail(cannotWrite(aboutTarget(out->geterror(), file)));
        if (!out->close()) fail(cannotWrite(aboutTarget(out->geterror(), file)));
    }

    // Rows [y, end) of the file, converted to the file's bits.
    bool encode(OIIO::ImageOutput& out, const ImageBuffer& pixels, int y, int end) const {
        switch (bits_) {
            case Bits::U8: return out.write_scanlines(y, end, 0, OIIO::TypeDesc::UINT8, quantise<uint8_t>(pixels, 8).data());
            case Bits::U10:
            case Bits::U12:
            case Bits::U16:
                return out.write_scanlines(y, end, 0, OIIO::TypeDesc::UINT16,
                                           quantise<uint16_t>(pixels, codeBits(bits_)).data());
            case Bits::Half:
            case Bits::Float:  // OIIO rounds float to half to nearest
                return out.write_scanlines(y, end, 0, OIIO::TypeDesc::FLOAT, pixels.data());
        }
        return false;
    }

    // OIIO's messages name the file it opened; the user knows the target.
    std::string aboutTarget(std::string message, const std::string& opened) const {
        const std::string target = path_.string();
        for (size_t at = message.find(opened); at != std::string::npos; at = message.find(opened, at + target.size()))
            message.replace(at, opened.size(), target);
        return message;
    }

    std::string cannotWrite(const std::string& why) const {
        return "cannot write '" + path_.string() + "': " + (why.empty() ? "unknown error" : why);
    }

    // Errors about what `channels:` asked for point at it (at the node when it is the default).
    [[noreturn]] void failAtChannels(const std::string& message) const { throw Error(message, channelsWhere_, id()); }

    static int indexOf(const std::vector<std::string>& names, const std::string& name) {
        const auto it = std::find(names.begin(), names.end(), name);
        return it == names.end() ? -1 : int(it - names.begin());
    }

    static std::string describe(const Box2i& box) {
        std::ostringstream text;
        text << box;
        return text.str();
    }

    fs::path path_;
    SourceLocation fileWhere_;
    const FileFormat& format_;
    Bits bits_;
    bool keepsFileTypes_;  // EXR with bits: auto (keptFileTypes)
    std::string compression_;
    int quality_;
    ChannelRequest channels_;
    SourceLocation channelsWhere_;
    std::string colorSpace_;                  // `colorspace:` in the config's spelling; empty = auto
    std::optional<DisplayView> displayView_;  // resolved; set when `display:` or `view:` is
    SourceLocation colorWhere_;               // of whichever of them was given
};


}  // namespace

NodeType writeNodeType() {
    NodeType type;
    type.name = "Write";
    type.doc =
        "Writes its input to an image file when the scene is rendered; the format comes from the "
        "extension (" + extensions() + "). The file is written beside the target under a temporary "
        "name and renamed over it, so a failed render leaves the previous file intact; missing "
        "folders are created. EXR and TIFF hold any channels (EXR keeps names, data and display "
        "window); PNG holds R, G, B or grey, with or without A; DPX R, G, B with or without A, or "
        "grey; JPEG R, G, B or grey; HDR R, G, B (no negative values): framed to the display window. "
        "Colour goes from the image's colour space (its oiio:ColorSpace metadata) to the file's, "
        "which the file names as far as its format can (EXR: a colorSpace attribute, and "
        "chromaticities for known gamuts; PNG: any name; TIFF and JPEG: sRGB only; DPX: a linear "
        "transfer; HDR: nothing), so that Read's colorspace: auto finds it again. Integer pixels are "
        "clamped to [0, 1] and rounded to the nearest code. Files carry no write time unless the "
        "render asks for it (`render --timestamp`), so one scene gives byte-identical files.";
    type.params = {
        ParamSpec::input("in", "the image to write"),
        ParamSpec::string("file", {}, "the file to write; relative paths start at the scene file").require(),
        ParamSpec::choice("bits", kBitsChoices, "auto",
                          "pixel type, auto = in EXR each channel half when it was read from a half file "
                          "(as oiiotool copies: half colour stays half, a float Z float; values beyond 65504 "
                          "become Inf), else float; in the others the first one each format holds: " +
                              bitsPerFormat()),
        ParamSpec::any("channels", "auto",
                       "rgb (R, G, B or one grey channel), rgba, all, or a list of the image's channel names; "
                       "auto = all for EXR and float TIFF, rgb for the other files (as Nuke's Write)"),
        ParamSpec::choice("compression", kExrCompressions, "zip", "EXR compression (EXR only)"),
        ParamSpec::string("colorspace", "auto",
                          "colour space of the file: auto = the image's own when it is data or already encoded; "
                          "linear light stays as it is in EXR, becomes scene_linear in float TIFF and HDR (which "
                          "cannot name it), and in integer files (8 to 16 bits) is encoded as its Read decoded it "
                          "(PNG) or else to the config's display-referred space (sRGB in the shipped config). Or an "
                          "OCIO colour space to convert to (data cannot be: say what colour it is with a ColorSpace "
                          "node first)"),
        ParamSpec::string("display", {},
                          "an OCIO display: the pixels go through its view transform instead of a colour space "
                          "conversion, and the file holds the view's colour space. With only `view` given, the "
                          "config's default display. Not with `colorspace`"),
        ParamSpec::string("view", {}, "the view of `display`, e.g. Standard").note("the display's default view"),
        ParamSpec::integer("quality", 95, "JPEG quality (JPEG only)").range(1, 100),
    };
    type.create = [](const NodeParams& params) { return std::make_unique<WriteNode>(params); };
    return type;
}

}  // namespace filmcomp::nodes
