#include "nodes/read.h"

#include "nodes/io_util.h"

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <memory>
#include <new>
#include <optional>

namespace filmcomp::nodes {
namespace {

bool hasFloatPixels(const OIIO::ImageSpec& spec) {
    auto isFloat = [](OIIO::TypeDesc t) { return t.is_floating_point(); };
    if (isFloat(spec.format)) return true;
    for (OIIO::TypeDesc t : spec.channelformats)
        if (isFloat(t)) return true;
    return false;
}

class ReadNode final : public Node {
public:
    explicit ReadNode(const NodeDecl& decl)
        : Node(decl),
          path_(NodeParams(decl).path("file")),
          colorSpace_(NodeParams(decl).string("colorspace", "auto")) {
        // Only the name is checked here: under "auto" the colour space depends on the file,
        // which need not exist before the render.
        if (colorSpace_ != "auto") {
            const NodeParams params(decl);
            atParam(params, "colorspace", [&] { requireColorSpace(*ocioConfig(), colorSpace_); });
        }
    }

    std::vector<std::string> inputSlots() const override { return {}; }

    // Only the header is read here; pixels wait for prepare(), which the engine calls only
    // when a render needs this node.
    ImageInfo info(const std::vector<const ImageInfo*>& /*inputs*/) const override {
        return describe(open()->spec());
    }

    // The whole file is decoded here, once, so every tile afterwards is a copy and tiles may be
    // computed from any number of threads without touching the file again.
    void prepare(PrepareContext& ctx) override {
        pixels_.reset();
        std::unique_ptr<OIIO::ImageInput> file = open();
        const OIIO::ImageSpec& spec = file->spec();
        const ImageInfo now = describe(spec);
        const ImageInfo& promised = ctx.outputInfo();
        if (now.dataWindow != promised.dataWindow || now.channels != promised.channels)
            fail("'" + path_ + "' changed on disk while the render was being set up");

        ImageBuffer pixels = allocate(now);
        if (!file->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
            fail(cannotRead(file->geterror()));

        const ColorChannels channels = ColorChannels::of(now);
        const std::string source = sourceColorSpace(spec);
        // Colour is decoded before alpha is associated: unassociated colour is what the file's
        // transfer curve was applied to.
        ColorTransform(source, workingColorSpace(*ocioConfig())).apply(pixels, channels);
        if (spec.get_int_attribute("oiio:UnassociatedAlpha") != 0) premultiply(pixels, channels);
        pixels_ = std::move(pixels);
    }

    void compute(TileContext& ctx) const override {
        if (!pixels_) fail("tile requested before prepare()");
        ctx.output().copyFrom(*pixels_);
    }

private:
    std::string cannotRead(const std::string& why) const {
        return "cannot read '" + path_ + "': " + (why.empty() ? "unknown error" : why);
    }

    std::unique_ptr<OIIO::ImageInput> open() const {
        // Ask for colour exactly as stored: OIIO would otherwise premultiply unassociated alpha
        // (PNG) on display-encoded values, before the transfer curve is decoded.
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        std::unique_ptr<OIIO::ImageInput> file = OIIO::ImageInput::open(path_, &config);
        if (!file) {
            // OIIO says "could not open" or "no format reader" for both; say which.
            const std::string why = OIIO::geterror();
            std::error_code ec;
            if (std::filesystem::is_directory(path_, ec)) fail(cannotRead("it is a directory, not an image file"));
            if (!std::filesystem::exists(path_, ec)) fail(cannotRead("no such file"));
            fail(cannotRead(why));
        }
        const OIIO::ImageSpec& spec = file->spec();
        if (spec.deep) fail(cannotRead("deep images are not supported"));
        if (spec.depth > 1) fail(cannotRead("volume images are not supported"));
        if (spec.nchannels < 1) fail(cannotRead("the image has no channels"));
        return file;
    }

    // The colour space the file's pixels are in; checked to exist, since under "auto" it is
    // known only now and $OCIO may name a config without it.
    std::string sourceColorSpace(const OIIO::ImageSpec& spec) const {
        const OCIO::Config& config = *ocioConfig();
        std::string name =
            colorSpace_ == "auto" ? autoColorSpace(config, hasFloatPixels(spec)) : colorSpace_;
        requireColorSpace(config, name);
        return name;
    }

    ImageInfo describe(const OIIO::ImageSpec& spec) const {
        ImageInfo info;
        info.dataWindow = Box2i(spec.x, spec.y, spec.x + spec.width, spec.y + spec.height);
        info.format = Box2i(spec.full_x, spec.full_y, spec.full_x + spec.full_width,
                            spec.full_y + spec.full_height);
        info.channels = spec.channelnames;
        const std::string source = sourceColorSpace(spec);
        // Data (non-colour) files are never converted, so they keep their colour space.
        const OCIO::Config& config = *ocioConfig();
        info.metadata["oiio:ColorSpace"] =
            config.getColorSpace(source.c_str())->isData() ? source : workingColorSpace(config);
        info.metadata["read.colorspace"] = source;
        info.metadata["read.pixelType"] = spec.format.c_str();
        return info;
    }

    ImageBuffer allocate(const ImageInfo& info) const {
        try {
            return ImageBuffer(info.dataWindow, int(info.channels.size()));
        } catch (const std::bad_alloc&) {
            fail(cannotRead("not enough memory for " + std::to_string(info.dataWindow.width()) +
                            " x " + std::to_string(info.dataWindow.height()) + " pixels of " +
                            std::to_string(info.channels.size()) + " channels"));
        }
    }

    std::string path_;
    std::string colorSpace_;  // "auto" or an OCIO colour space name
    // Set by prepare(), read by compute(): the engine runs prepare before any tile of this node
    // and renders of one graph one after another, so no lock is needed.
    std::optional<ImageBuffer> pixels_;
};

}  // namespace

NodeType readNodeType() {
    NodeType type;
    type.name = "Read";
    type.doc = "Reads an image file with OpenImageIO (EXR with any channels, TIFF, PNG, JPEG, ...) "
               "into float pixels in the working colour space (OCIO scene_linear). Channel names, "
               "data window and display window come from the file; OIIO lists R, G, B, A first. "
               "Colour conversion touches R, G, B only; unassociated alpha (PNG) is premultiplied.";
    type.params = {
        {"file", ParamKind::String, "", "the image file; relative paths start at the scene file",
         true, {}},
        {"colorspace", ParamKind::String, "auto",
         "colour space of the file: auto = linear for float/half files (EXR, HDR, float TIFF), "
         "sRGB for integer files (PNG, JPEG, 8/16-bit TIFF); or any OCIO colour space name",
         false, {}},
    };
    type.create = [](const NodeDecl& decl) { return std::make_unique<ReadNode>(decl); };
    return type;
}

}  // namespace filmcomp::nodes
