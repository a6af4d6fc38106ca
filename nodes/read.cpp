#include "nodes/read.h"

#include "nodes/channels.h"
#include "nodes/image_file.h"
#include "nodes/color_transform.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <new>

namespace filmcomp::nodes {
namespace {

// The colour space the file holds (the image itself is in kColorSpaceKey's).
constexpr const char* kFileColorSpaceKey = "read.colorspace";
constexpr const char* kReasonKey = "read.colorspaceReason";  // why: the file's tag, a role...

Box2i dataWindowOf(const OIIO::ImageSpec& spec) {
    return Box2i(spec.x, spec.y, spec.x + spec.width, spec.y + spec.height);
}

class ReadNode final : public Node {
public:
    explicit ReadNode(const NodeParams& params)
        : Node(params.decl()), path_(params.path("file")), colorSpace_(colorSpaceParam(params)) {
        const std::string pattern = params.pathPattern("file");
        if (hasFramePattern(pattern)) standInForMissingFrame(params, pattern);
    }

    std::vector<std::string> inputSlots() const override { return {}; }
    std::vector<std::string> filesRead() const override { return {path_}; }

    // Only the header is read here; pixels wait for prepare(), which the engine calls only
    // when a render needs this node.
    ImageInfo info(const std::vector<const ImageInfo*>& /*inputs*/) const override {
        return describe(ImageFile(path_));
    }

    // Checks the file is still what info() described. Pixels are decoded lazily, a band of rows
    // (one tile row) at a time, and each band is dropped once all its pixels were delivered (and
    // the rest with the plan when the render ends): a render never holds the decoded file as a
    // second frame. The file is open only while a band is decoded, so a scene of hundreds of
    // Reads does not hold a descriptor for each.
    PlanPtr prepare(PrepareContext& ctx) const override {
        if (!standIn_.empty()) ctx.note(standIn_);
        const ImageFile file(path_);
        const ImageInfo& promised = ctx.outputInfo();
        requireLayout(file, promised.dataWindow, promised.channels);
        for (const std::string& skipped : file.skipped()) ctx.note(skipped);
        // What `auto` decided is the first thing to check when colours look wrong.
        const std::string& fileSpace = promised.metadata.at(kFileColorSpaceKey);
        const std::string& imageSpace = promised.metadata.at(kColorSpaceKey);
        ctx.note("colour space '" + fileSpace + "' (" + promised.metadata.at(kReasonKey) + ")" +
                 (fileSpace == imageSpace ? ", kept" : ", converted to '" + imageSpace + "'"));
        // Formats read front to back (PNG, JPEG...) would be decoded again from the top for every
        // band asked for out of order: they are decoded whole, as one band.
        return std::make_shared<Decoding>(promised, fileSpace, !file.rowsReadInAnyOrder());
    }

    void compute(TileContext& ctx, const Plan& plan) const override {
        if (black_) {
            ctx.output();  // zeros
            return;
        }
        const Decoding& decoding = planAs<Decoding>(plan);
        const Box2i& tile = ctx.tile();
        const Box2i& window = decoding.window;
        const Box2i rows = decoding.wholeFile ? window : Box2i{window.x0, tile.y0, window.x1, tile.y1};
        std::shared_ptr<Band> band;
        {
            std::lock_guard<std::mutex> lock(decoding.mutex);
            std::shared_ptr<Band>& slot = decoding.bands[rows.y0];
            if (!slot || slot->rows != rows) slot = std::make_shared<Band>(rows);
            band = slot;
        }
        bool delivered = false;
        {
            // Bands decode in parallel, each from its own opening of the file; the tiles of one
            // band wait for its decoding.
            std::lock_guard<std::mutex> lock(band->mutex);
            if (!band->decoded) {
                band->pixels = decode(decoding, rows);
                band->decoded = true;
            }
            ctx.output().copyFrom(band->pixels);
            band->delivered += tile.area();
            delivered = band->delivered >= rows.area();
        }
        if (delivered) {
            std::lock_guard<std::mutex> lock(decoding.mutex);
            auto it = decoding.bands.find(rows.y0);
            if (it != decoding.bands.end() && it->second == band) decoding.bands.erase(it);
        }
    }

private:
    // A frame of a sequence whose file is missing: an error naming both, or (--missing-frames)
    // the nearest frame on disk held, or black with that frame's size and channels. Decided as
    // the graph of the frame is built, which is just before that frame renders.
    void standInForMissingFrame(const NodeParams& params, const std::string& pattern) {
        std::error_code ec;
        if (std::filesystem::exists(path_, ec)) return;
        const int frame = *params.decl().frame;
        const std::string missing = "frame " + std::to_string(frame) + " of '" + pattern + "' is missing: no such file '" +
                                    path_ + "'";
        const MissingFrames policy = params.decl().missingFrames;
        if (policy == MissingFrames::Error)
            params.fail("file", missing + " (--missing-frames black or hold renders without it)");
        const std::vector<int> onDisk = framesOnDisk(pattern);
        if (onDisk.empty()) params.fail("file", missing + ", and no other frame of it is on disk");
        // The nearest earlier frame, else the first later one.
        auto later = std::upper_bound(onDisk.begin(), onDisk.end(), frame);
        const int stand = later == onDisk.begin() ? *later : *std::prev(later);
        path_ = frameFile(pattern, stand);
        black_ = policy == MissingFrames::Black;
        standIn_ = "frame " + std::to_string(frame) + " is missing: " +
                   (black_ ? "black, as big as frame " : "holding frame ") + std::to_string(stand);
    }

    // The file must still have the windows and channels info() promised.
    void requireLayout(const ImageFile& file, const Box2i& window, const std::vector<std::string>& channels) const {
        if (dataWindowOf(file.spec()) != window || file.channels() != channels)
            fail("'" + path_ + "' changed on disk during the render");
    }

    // Only the name is checked here: under "auto" the colour space depends on the file, which
    // need not exist before the render.
    static std::string colorSpaceParam(const NodeParams& params) {
        const std::string name = params.string("colorspace");
        if (name == "auto") return name;
        return params.at("colorspace", [&] { return requireColorSpace(*ocioConfig(), name); });
    }

    // The colour space the file's pixels are in, and why; known only now under "auto", and
    // errors (a config without the roles auto needs) are the file's.
    FileColorSpace sourceColorSpace(const ImageFile& file) const {
        if (colorSpace_ != "auto") return {colorSpace_, "colorspace: " + colorSpace_};
        try {
            return fileColorSpace(*ocioConfig(), file.spec(), path_, file.formatName());
        } catch (const Error& e) {
            file.fail("its colour space: " + e.message());
        }
    }

    ImageInfo describe(const ImageFile& file) const {
        const OIIO::ImageSpec& spec = file.spec();
        ImageInfo info;
        info.dataWindow = dataWindowOf(spec);
        info.format = Box2i(spec.full_x, spec.full_y, spec.full_x + spec.full_width,
                            spec.full_y + spec.full_height);
        info.channels = file.channels();
        const FileColorSpace source = sourceColorSpace(file);
        info.metadata[kColorSpaceKey] = graphColorSpace(*ocioConfig(), source.name);
        if (info.metadata[kColorSpaceKey] != source.name) info.metadata[kDecodedFromKey] = source.name;
        info.metadata[kFileColorSpaceKey] = source.name;
        info.metadata[kReasonKey] = source.reason;
        for (size_t c = 0; c < info.channels.size(); ++c)
            info.metadata[fileTypeKey(info.channels[c])] = file.channelTypes()[c].c_str();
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

    struct Band;

    // How this render decodes the file, and the bands decoded so far.
    struct Decoding : Plan {
        Decoding(const ImageInfo& image, const std::string& fileSpace, bool whole)
            : window(image.dataWindow),
              channels(image.channels),
              colorChannels(ColorChannels::of(image)),
              toGraph(fileSpace, colorSpaceOf(image, *ocioConfig())),
              wholeFile(whole) {}
        Box2i window;
        std::vector<std::string> channels;
        ColorChannels colorChannels;
        ColorTransform toGraph;  // file -> image colour space
        bool wholeFile;
        mutable std::mutex mutex;  // guards bands
        mutable std::map<int, std::shared_ptr<Band>> bands;  // by first row
    };

    // Rows `rows` of the file in float, colour decoded and alpha associated.
    ImageBuffer decode(const Decoding& decoding, const Box2i& rows) const {
        const ImageFile file(path_);
        requireLayout(file, decoding.window, decoding.channels);
        ImageBuffer pixels = allocate(rows, int(decoding.channels.size()));
        file.readRows(rows.y0, rows.y1, pixels.data());
        // Colour is decoded before alpha is associated: unassociated colour is what the file's
        // transfer curve was applied to.
        decoding.toGraph.apply(pixels, decoding.colorChannels);
        if (file.spec().get_int_attribute("oiio:UnassociatedAlpha") != 0) premultiply(pixels, decoding.colorChannels);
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

    std::string path_;        // the file read (of a stand-in frame when the frame's is missing)
    std::string colorSpace_;  // "auto" or the config's name of a colour space
    bool black_ = false;      // a missing frame given as black (path_'s layout, no pixels)
    std::string standIn_;     // what stands in for a missing frame, for --stats and -v
};

}  // namespace

NodeType readNodeType() {
    NodeType type;
    type.name = "Read";
    type.doc = "Reads an image file with OpenImageIO (EXR with any channels, TIFF, PNG, JPEG, DPX, Radiance HDR, "
               "SGI; the format is known by the file's content, others are refused: OIIO 2.4 would try every "
               "reader it has, several of which trust damaged files) into float pixels. Channel names, "
               "data window and display window come from the file; OIIO lists R, G, B, A first. "
               "Scanline and tiled files read alike; a MIP-mapped file gives its full-resolution "
               "level. A multi-part EXR gives part 0 and then the channels of every part with the "
               "same data window, a name already taken becoming '<part name>.<channel>'; other "
               "parts are left out (said by render -v). Only regular files are read (symbolic "
               "links to them too). The image keeps the file's colour space when it is linear light "
               "or data (an ACEScg EXR stays ACEScg, and says so in oiio:ColorSpace); any other "
               "encoding (sRGB, Rec.709, log) is decoded to the working space (role scene_linear). "
               "Colour conversion touches R, G, B (or one grey channel) only; unassociated alpha (PNG) "
               "is premultiplied after decoding.";
    type.params = {
        ParamSpec::string("file", {},
                          "the image file; relative paths start at the scene file. A frame sequence names its "
                          "frame number with #### or @@@@ (one character per digit, one alone unpadded), %04d or $F4; "
                          "a missing frame is an error unless settings.missing_frames (--missing-frames) is "
                          "black or hold")
            .require(),
        ParamSpec::string("colorspace", "auto",
                          "colour space of the file, or auto: the name the file stores (filmcomp's EXR colorSpace "
                          "attribute, a PNG's oiio:ColorSpace text) when the config knows it; else a linear space with an "
                          "EXR's chromaticities; else the file's generic "
                          "tag (linear = role scene_linear, sRGB = the display-referred role); else a file rule of the "
                          "config; else role scene_linear for float pixels and, for 8/16-bit files, the first of the "
                          "roles matte_paint, texture_paint, color_picking that is not linear"),
    };
    type.create = [](const NodeParams& params) { return std::make_unique<ReadNode>(params); };
    return type;
}

}  // namespace filmcomp::nodes
