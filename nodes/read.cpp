#include "nodes/read.h"

#include "nodes/io_util.h"

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <new>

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

    // Checks the file is still what info() described and opens it for decoding. Pixels are
    // decoded lazily, a band of rows (one tile row) at a time, and each band is dropped once all
    // its pixels were delivered: a render never holds the decoded file as a second frame.
    void prepare(PrepareContext& ctx) override {
        std::lock_guard<std::mutex> lock(mutex_);
        bands_.clear();
        file_ = open();
        const ImageInfo now = describe(file_->spec());
        const ImageInfo& promised = ctx.outputInfo();
        if (now.dataWindow != promised.dataWindow || now.channels != promised.channels)
            fail("'" + path_ + "' changed on disk while the render was being set up");
        window_ = now.dataWindow;
        channels_ = ColorChannels::of(now);
        sourceColorSpace_ = sourceColorSpace(file_->spec());
        // Formats read front to back (PNG, JPEG...) would be decoded again from the top for every
        // band asked for out of order: they are decoded whole, as one band.
        const std::string format = file_->format_name();
        wholeFile_ = format != "openexr" && format != "tiff";
    }

    void compute(TileContext& ctx) const override {
        if (!file_) fail("tile requested before prepare()");
        const Box2i& tile = ctx.tile();
        const Box2i rows = wholeFile_ ? window_ : Box2i{window_.x0, tile.y0, window_.x1, tile.y1};
        // ImageInput is not thread-safe, and the bands are shared: one lock for both.
        std::lock_guard<std::mutex> lock(mutex_);
        auto band = bands_.find(rows.y0);
        if (band == bands_.end() || band->second.pixels.box() != rows)
            band = bands_.insert_or_assign(rows.y0, Band{decode(rows), 0}).first;
        ctx.output().copyFrom(band->second.pixels);
        band->second.delivered += tile.area();
        if (band->second.delivered >= rows.area()) bands_.erase(band);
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

    ImageBuffer allocate(const Box2i& box, int channels) const {
        try {
            return ImageBuffer(box, channels);
        } catch (const std::bad_alloc&) {
            fail(cannotRead("not enough memory for " + std::to_string(box.width()) + " x " +
                            std::to_string(box.height()) + " pixels of " + std::to_string(channels) +
                            " channels"));
        }
    }

    // Rows `rows` of the file in float, colour decoded and alpha associated.
    ImageBuffer decode(const Box2i& rows) const {
        ImageBuffer pixels = allocate(rows, int(file_->spec().nchannels));
        if (!file_->read_scanlines(0, 0, rows.y0, rows.y1, 0, 0, file_->spec().nchannels, OIIO::TypeDesc::FLOAT,
                                   pixels.data()))
            fail(cannotRead(file_->geterror()));
        // Colour is decoded before alpha is associated: unassociated colour is what the file's
        // transfer curve was applied to.
        ColorTransform(sourceColorSpace_, workingColorSpace(*ocioConfig())).apply(pixels, channels_);
        if (file_->spec().get_int_attribute("oiio:UnassociatedAlpha") != 0) premultiply(pixels, channels_);
        return pixels;
    }

    struct Band {
        ImageBuffer pixels;
        long long delivered = 0;  // pixels handed out as tiles; the band goes when all were
    };

    std::string path_;
    std::string colorSpace_;  // "auto" or an OCIO colour space name
    // Per render, set by prepare() (which the engine runs before any tile of this node).
    std::unique_ptr<OIIO::ImageInput> file_;
    Box2i window_;
    ColorChannels channels_;
    std::string sourceColorSpace_;
    bool wholeFile_ = false;
    mutable std::mutex mutex_;
    mutable std::map<int, Band> bands_;  // by first row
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
