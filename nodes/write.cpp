#include "nodes/write.h"

#include "nodes/io_util.h"

#include <filmcomp/output_file.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>

namespace filmcomp::nodes {
namespace {

namespace fs = std::filesystem;

enum class Bits { U8, U16, Half, Float };

const std::vector<std::string> kBitsChoices = {"auto", "8", "16", "half", "float"};
const std::vector<std::string> kExrCompressions = {"none", "zip",   "zips", "piz",
                                                   "rle",  "pxr24", "b44",  "dwaa"};

std::string bitsName(Bits bits) {
    switch (bits) {
        case Bits::U8: return "8";
        case Bits::U16: return "16";
        case Bits::Half: return "half";
        case Bits::Float: break;
    }
    return "float";
}

// `text` is one of kBitsChoices other than "auto" (the graph checked it).
Bits parseBits(const std::string& text) {
    for (Bits bits : {Bits::U8, Bits::U16, Bits::Half})
        if (bitsName(bits) == text) return bits;
    return Bits::Float;
}

bool isFloat(Bits bits) { return bits == Bits::Half || bits == Bits::Float; }

OIIO::TypeDesc pixelType(Bits bits) {
    switch (bits) {
        case Bits::U8: return OIIO::TypeDesc::UINT8;
        case Bits::U16: return OIIO::TypeDesc::UINT16;
        case Bits::Half: return OIIO::TypeDesc::HALF;
        case Bits::Float: break;
    }
    return OIIO::TypeDesc::FLOAT;
}

// What each supported file format can hold, and so what Write does with it.
struct FileFormat {
    enum class Kind { Exr, Tiff, Png, Jpeg };
    Kind kind;
    std::string name;
    std::vector<std::string> extensions;
    std::vector<Bits> bits;  // those the format holds; the first is `bits: auto`
    bool anyChannels;        // else only colour (R, G, B or grey) plus alpha if `alpha`
    bool alpha;
    bool unassociatedAlpha;  // the file stores colour not multiplied by alpha
    bool dataWindow;         // else the file holds the display window and nothing outside it
    int maxSide;             // largest width or height; 0 = no limit worth checking
};

const std::vector<FileFormat>& fileFormats() {
    using K = FileFormat::Kind;
    static const std::vector<FileFormat> formats = {
        {K::Exr, "EXR", {".exr"}, {Bits::Float, Bits::Half}, true, true, false, true, 0},
        // OIIO writes half TIFFs as float, so half is not offered.
        {K::Tiff, "TIFF", {".tif", ".tiff"}, {Bits::U16, Bits::U8, Bits::Float}, true, true, false,
         false, 0},
        {K::Png, "PNG", {".png"}, {Bits::U8, Bits::U16}, false, true, true, false, 0},
        // libjpeg exits the process on larger images instead of returning an error.
        {K::Jpeg, "JPEG", {".jpg", ".jpeg"}, {Bits::U8}, false, false, false, false, 65500},
    };
    return formats;
}

std::string lowercase(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return text;
}

// The format named by the file's extension; throws Error listing the supported ones.
const FileFormat& formatOf(const fs::path& file) {
    const std::string extension = lowercase(file.extension().string());
    std::string known;
    for (const FileFormat& format : fileFormats())
        for (const std::string& candidate : format.extensions) {
            if (candidate == extension) return format;
            known += (known.empty() ? "" : ", ") + candidate;
        }
    throw Error("cannot tell the file format from the extension of '" + file.string() +
                "' (supported: " + known + ")");
}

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

// Clamps to [0, 1] and rounds to the nearest code value; NaN becomes 0.
template <typename T>
std::vector<T> quantise(const ImageBuffer& pixels) {
    constexpr float top = float(std::numeric_limits<T>::max());
    std::vector<T> codes(pixels.pixelCount() * size_t(pixels.channels()));
    const float* v = pixels.data();
    for (T& code : codes) {
        const float clamped = *v > 0 ? std::min(*v, 1.0f) : 0.0f;
        code = T(clamped * top + 0.5f);
        ++v;
    }
    return codes;
}

class WriteNode final : public Node {
public:
    explicit WriteNode(const NodeDecl& decl) : WriteNode(decl, NodeParams(decl)) {}

    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const override {
        return *inputs[0];
    }
    void prepare(PrepareContext& ctx) override { timestamps_ = ctx.settings().fileTimestamps; }
    void compute(TileContext& ctx) const override { ctx.forwardInput(0); }
    bool isOutput() const override { return true; }
    std::vector<std::string> filesWritten() const override { return {path_.string()}; }

    // TemporaryOutput's errors name the file; the engine adds the node and its scene position.
    void writeOutput(ImageBuffer image, const ImageInfo& info) const override {
        const FileLayout layout = fileLayout(image, info);
        const ImageBuffer pixels = filePixels(std::move(image), layout, info);
        TemporaryOutput temporary(path_.string());
        save(temporary, pixels, fileSpec(layout, info));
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

    WriteNode(const NodeDecl& decl, const NodeParams& params)
        : Node(decl),
          path_(params.path("file")),
          format_(atParam(params, "file", [&]() -> const FileFormat& { return formatOf(path_); })),
          bits_(bitsParam(params)),
          compression_(params.choice("compression", kExrCompressions, "zip")),
          quality_(params.integer("quality", 95)),
          colorSpace_(colorSpaceParam(params)) {
        if (params.has("compression") && format_.kind != FileFormat::Kind::Exr)
            params.fail("compression", "compression applies to EXR files only; " + format_.name +
                                           " files use their format's lossless default");
        if (params.has("quality") && format_.kind != FileFormat::Kind::Jpeg)
            params.fail("quality", "quality applies to JPEG files only");
        if (quality_ < 1 || quality_ > 100) params.fail("quality", "quality must be 1 to 100");
    }

    Bits bitsParam(const NodeParams& params) const {
        const std::string text = params.choice("bits", kBitsChoices, "auto");
        if (text == "auto") return format_.bits.front();
        const Bits bits = parseBits(text);
        if (std::find(format_.bits.begin(), format_.bits.end(), bits) == format_.bits.end()) {
            std::string held;
            for (Bits b : format_.bits) held += (held.empty() ? "" : ", ") + bitsName(b);
            params.fail("bits", format_.name + " files hold bits " + held + ", not " + text);
        }
        return bits;
    }

    std::string colorSpaceParam(const NodeParams& params) const {
        return atParam(params, "colorspace", [&] {
            const OCIO::Config& config = *ocioConfig();
            std::string name = params.string("colorspace", "auto");
            if (name == "auto") name = autoColorSpace(config, isFloat(bits_));
            requireColorSpace(config, name);
            return name;
        });
    }

    FileLayout fileLayout(const ImageBuffer& image, const ImageInfo& info) const {
        FileLayout layout;
        layout.region = format_.dataWindow || info.format.empty() ? image.box() : info.format;
        if (layout.region.empty())
            fail(cannotWrite("the image is empty (data window " + describe(image.box()) + ")"));
        if (format_.maxSide > 0 &&
            std::max(layout.region.width(), layout.region.height()) > format_.maxSide)
            fail(cannotWrite(format_.name + " images are at most " +
                             std::to_string(format_.maxSide) + " pixels wide and high"));
        if (format_.anyChannels) {
            for (size_t c = 0; c < info.channels.size(); ++c) layout.sources.push_back(int(c));
            layout.names = info.channels;
            return layout;
        }
        // PNG and JPEG know colour and alpha only, by position: name them as they will read back.
        const ColorChannels colour = ColorChannels::of(info);
        if (colour.color.empty())
            fail(cannotWrite(format_.name + " needs colour channels (R, G, B or one grey "
                             "channel) and the image has none"));
        layout.sources = colour.color;
        layout.names = colour.color.size() == 3 ? std::vector<std::string>{"R", "G", "B"}
                                                : std::vector<std::string>{"Y"};
        if (format_.alpha && colour.alpha >= 0) {
            layout.sources.push_back(colour.alpha);
            layout.names.push_back("A");
        }
        return layout;
    }

    // Pixels are in the working space unless a node tagged them otherwise (Read of a data file,
    // ColorSpace): then writing ColorSpace(to: sRGB) to an sRGB PNG does not encode twice.
    std::string inputColorSpace(const ImageInfo& info) const {
        const auto tag = info.metadata.find("oiio:ColorSpace");
        if (tag == info.metadata.end()) return workingColorSpace(*ocioConfig());
        if (!ocioConfig()->getColorSpace(tag->second.c_str()))
            fail(cannotWrite("the input is tagged oiio:ColorSpace '" + tag->second +
                             "', a colour space the OpenColorIO config does not know"));
        return tag->second;
    }

    // The file's channels over the file's region, in the file's colour space, with alpha as the
    // format stores it.
    ImageBuffer filePixels(ImageBuffer image, const FileLayout& layout, const ImageInfo& info) const {
        // The image itself when the file takes all its channels in order over its box: a 4K
        // frame is not copied just to be written.
        bool allChannels = int(layout.sources.size()) == image.channels() && layout.region == image.box();
        for (size_t c = 0; allChannels && c < layout.sources.size(); ++c) allChannels = layout.sources[c] == int(c);
        ImageBuffer pixels = allChannels ? std::move(image) : selectPixels(image, layout.sources, layout.region);
        ImageInfo described;
        described.channels = layout.names;
        const ColorChannels colour = ColorChannels::of(described);
        // Transfer curves apply to colour before it is multiplied by alpha, so unpremultiply in
        // linear light first: the reverse of what Read does.
        if (format_.unassociatedAlpha) unpremultiply(pixels, colour);
        ColorTransform(inputColorSpace(info), colorSpace_).apply(pixels, colour);
        return pixels;
    }

    OIIO::ImageSpec fileSpec(const FileLayout& layout, const ImageInfo& info) const {
        const Box2i& box = layout.region;
        OIIO::ImageSpec spec(box.width(), box.height(), int(layout.names.size()), pixelType(bits_));
        spec.x = box.x0;
        spec.y = box.y0;
        const Box2i display = info.format.empty() ? box : info.format;
        spec.full_x = display.x0;
        spec.full_y = display.y0;
        spec.full_width = display.width();
        spec.full_height = display.height();
        spec.channelnames = layout.names;
        spec.alpha_channel = indexOf(layout.names, "A");
        spec.z_channel = indexOf(layout.names, "Z");
        spec.attribute("oiio:ColorSpace", colorSpace_);
        // Our colour is already unassociated (filePixels); OIIO must not divide it again.
        if (format_.unassociatedAlpha) spec.attribute("oiio:UnassociatedAlpha", 1);
        if (format_.kind == FileFormat::Kind::Exr) spec.attribute("compression", compression_);
        if (format_.kind == FileFormat::Kind::Jpeg)
            spec.attribute("compression", "jpeg:" + std::to_string(quality_));
        setDateTime(spec);
        return spec;
    }

    // OIIO's EXR and TIFF writers stamp the time of writing (EXR capDate, TIFF DateTime) into
    // every file whose spec holds no DateTime (exroutput.cpp, tiffoutput.cpp; OpenEXR and libtiff
    // add nothing themselves), so two renders of one scene would differ. Without timestamps the
    // spec holds one they write nothing for: TIFF skips a null string; EXR writes an empty
    // capDate, which OIIO reads back as no DateTime (every other value OIIO's EXR writer declines
    // is reported on stderr by Debian's OIIO, built with debug messages on).
    void setDateTime(OIIO::ImageSpec& spec) const {
        if (timestamps_) {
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
    // IOProxy: libtiff reads back what it wrote.)
    void save(const TemporaryOutput& temporary, const ImageBuffer& pixels, const OIIO::ImageSpec& spec) const {
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path_.string());
        if (!out) fail(cannotWrite(OIIO::geterror()));
        const std::string& file = temporary.reopenPath();
        if (!out->open(file, spec)) fail(cannotWrite(aboutTarget(out->geterror(), file)));
        bool written = false;
        switch (bits_) {
            case Bits::U8:
                written = out->write_image(OIIO::TypeDesc::UINT8, quantise<uint8_t>(pixels).data());
                break;
            case Bits::U16:
                written =
                    out->write_image(OIIO::TypeDesc::UINT16, quantise<uint16_t>(pixels).data());
                break;
            case Bits::Half:
            case Bits::Float:  // OIIO rounds float to half to nearest
                written = out->write_image(OIIO::TypeDesc::FLOAT, pixels.data());
                break;
        }
        if (!written || !out->close()) fail(cannotWrite(aboutTarget(out->geterror(), file)));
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
    const FileFormat& format_;
    Bits bits_;
    std::string compression_;
    int quality_;
    std::string colorSpace_;  // the file's: resolved from "auto" by bits_
    bool timestamps_ = false;  // RenderSettings::fileTimestamps of the render under way
};

}  // namespace

NodeType writeNodeType() {
    NodeType type;
    type.name = "Write";
    type.doc =
        "Writes its input to an image file when the scene is rendered; the format comes from the "
        "extension (.exr, .tif/.tiff, .png, .jpg/.jpeg). The file is written beside the target "
        "under a temporary name and renamed over it, so a failed render leaves the previous file "
        "intact; missing folders are created. EXR and TIFF get every channel (EXR keeps names, "
        "data and display window); PNG gets R, G, B (or grey) and A, JPEG R, G, B (or grey), "
        "framed to the display window. Integer pixels are clamped to [0, 1] and rounded. Files carry "
        "no write time unless the render asks for it (`render --timestamp`), so one scene gives "
        "byte-identical files.";
    type.params = {
        {"in", ParamKind::Input, "", "the image to write", true, {}},
        {"file", ParamKind::String, "", "the file to write; relative paths start at the scene file",
         true, {}},
        {"bits", ParamKind::Enum, "auto",
         "pixel type: auto = float for EXR, 16 for TIFF, 8 for PNG and JPEG; EXR holds half or "
         "float, TIFF 8, 16 or float, PNG 8 or 16, JPEG 8",
         false, kBitsChoices},
        {"compression", ParamKind::Enum, "zip", "EXR compression (EXR only)", false,
         kExrCompressions},
        {"colorspace", ParamKind::String, "auto",
         "colour space of the file: auto = linear for half/float files, sRGB for 8/16-bit ones; "
         "or any OCIO colour space name. Pixels are converted from the colour space their "
         "oiio:ColorSpace metadata names (set by Read and ColorSpace), else the working space",
         false, {}},
        {"quality", ParamKind::Integer, "95", "JPEG quality, 1 to 100 (JPEG only)", false, {}},
    };
    type.create = [](const NodeDecl& decl) { return std::make_unique<WriteNode>(decl); };
    return type;
}

}  // namespace filmcomp::nodes
