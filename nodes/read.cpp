#include "nodes/read.h"

#include "nodes/image_file.h"
#include "nodes/io_util.h"

#include <OpenImageIO/imageio.h>

#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <optional>

namespace filmcomp::nodes {
namespace {

Box2i dataWindowOf(const OIIO::ImageSpec& spec) {
    return Box2i(spec.x, spec.y, spec.x + spec.width, spec.y + spec.height);
}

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
    std::vector<std::string> filesRead() const override { return {path_}; }

    // Only the header is read here; pixels wait for prepare(), which the engine calls only
    // when a render needs this node.
    ImageInfo info(const std::vector<const ImageInfo*>& /*inputs*/) const override {
        return describe(ImageFile(path_));
    }

    // Checks the file is still what info() described. Pixels are decoded lazily, a band of rows
    // (one tile row) at a time, and each band is dropped once all its pixels were delivered: a
    // render never holds the decoded file as a second frame. The file is open only while a band
    // is decoded, so a scene of hundreds of Reads does not hold a descriptor for each.
    void prepare(PrepareContext& ctx) override {
        std::lock_guard<std::mutex> lock(mutex_);
        bands_.clear();
        toWorking_.reset();
        const ImageFile file(path_);
        const ImageInfo now = describe(file);
        const ImageInfo& promised = ctx.outputInfo();
        if (now.dataWindow != promised.dataWindow || now.channels != promised.channels) fail(changedOnDisk());
        for (const std::string& skipped : file.skipped()) ctx.note(skipped);
        window_ = now.dataWindow;
        channels_ = now.channels;
        colorChannels_ = ColorChannels::of(now);
        // Formats read front to back (PNG, JPEG...) would be decoded again from the top for every
        // band asked for out of order: they are decoded whole, as one band.
        wholeFile_ = !file.rowsReadInAnyOrder();
        toWorking_.emplace(sourceColorSpace(file.spec()), workingColorSpace(*ocioConfig()));
    }

    void compute(TileContext& ctx) const override {
        if (!toWorking_) fail("tile requested before prepare()");
        const Box2i& tile = ctx.tile();
        const Box2i rows = wholeFile_ ? window_ : Box2i{window_.x0, tile.y0, window_.x1, tile.y1};
        std::shared_ptr<Band> band;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            std::shared_ptr<Band>& slot = bands_[rows.y0];
            if (!slot || slot->rows != rows) slot = std::make_shared<Band>(rows);
            band = slot;
        }
        bool delivered = false;
        {
            // Bands decode in parallel, each from its own opening of the file; the tiles of one
            // band wait for its decoding.
            std::lock_guard<std::mutex> lock(band->mutex);
            if (!band->decoded) {
                band->pixels = decode(rows);
                band->decoded = true;
            }
            ctx.output().copyFrom(band->pixels);
            band->delivered += tile.area();
            delivered = band->delivered >= rows.area();
        }
        if (delivered) {
            std::lock_guard<std::mutex> lock(mutex_);
            auto it = bands_.find(rows.y0);
            if (it != bands_.end() && it->second == band) bands_.erase(it);
        }
    }

private:
    std::string changedOnDisk() const { return "'" + path_ + "' changed on disk during the render"; }

    // The colour space the file's pixels are in; checked to exist, since under "auto" it is
    // known only now and $OCIO may name a config without it.
    std::string sourceColorSpace(const OIIO::ImageSpec& spec) const {
        const OCIO::Config& config = *ocioConfig();
        std::string name =
            colorSpace_ == "auto" ? autoColorSpace(config, hasFloatPixels(spec)) : colorSpace_;
        requireColorSpace(config, name);
        return name;
    }

    ImageInfo describe(const ImageFile& file) const {
        const OIIO::ImageSpec& spec = file.spec();
        ImageInfo info;
        info.dataWindow = dataWindowOf(spec);
        info.format = Box2i(spec.full_x, spec.full_y, spec.full_x + spec.full_width,
                            spec.full_y + spec.full_height);
        info.channels = file.channels();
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
            fail("cannot read '" + path_ + "': not enough memory for " + std::to_string(box.width()) + " x " +
                 std::to_string(box.height()) + " pixels of " + std::to_string(channels) + " channels");
        }
    }

    // Rows `rows` of the file in float, colour decoded and alpha associated.
    ImageBuffer decode(const Box2i& rows) const {
        const ImageFile file(path_);
        if (dataWindowOf(file.spec()) != window_ || file.channels() != channels_) fail(changedOnDisk());
        ImageBuffer pixels = allocate(rows, int(channels_.size()));
        file.readRows(rows.y0, rows.y1, pixels.data());
        // Colour is decoded before alpha is associated: unassociated colour is what the file's
        // transfer curve was applied to.
        toWorking_->apply(pixels, colorChannels_);
        if (file.spec().get_int_attribute("oiio:UnassociatedAlpha") != 0) premultiply(pixels, colorChannels_);
        return pixels;
    }

    struct Band {
        explicit Band(const Box2i& r) : rows(r) {}
        const Box2i rows;
        std::mutex mutex;
        bool decoded = false;
        ImageBuffer pixels;
        long long delivered = 0;  // pixels handed out as tiles; the band goes when all were
    };

    std::string path_;
    std::string colorSpace_;  // "auto" or an OCIO colour space name
    // Per render, set by prepare() (which the engine runs before any tile of this node).
    Box2i window_;
    std::vector<std::string> channels_;
    ColorChannels colorChannels_;
    std::optional<ColorTransform> toWorking_;  // set last: the node is prepared
    bool wholeFile_ = false;
    mutable std::mutex mutex_;  // guards bands_
    mutable std::map<int, std::shared_ptr<Band>> bands_;  // by first row
};

}  // namespace

NodeType readNodeType() {
    NodeType type;
    type.name = "Read";
    type.doc = "Reads an image file with OpenImageIO (EXR with any channels, TIFF, PNG, JPEG, ...) "
               "into float pixels in the working colour space (OCIO scene_linear). Channel names, "
               "data window and display window come from the file; OIIO lists R, G, B, A first. "
               "Scanline and tiled files read alike; a MIP-mapped file gives its full-resolution "
               "level. A multi-part EXR gives part 0 and then the channels of every part with the "
               "same data window, a name already taken becoming '<part name>.<channel>'; other "
               "parts are left out (said by render -v). Only regular files are read (symbolic "
               "links to them too). Colour conversion touches R, G, B only; unassociated alpha "
               "(PNG) is premultiplied.";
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
