#pragma once
// Opening image files for reading, shared by Read and Defocus's aperture image, so that every
// image filmcomp reads goes through the same checks: only regular files are opened (a FIFO or a
// device would block or never end), a failure is one Error line with its real cause (no such
// file, too many open files, a truncated file...) and the image libraries print nothing. The
// reader is chosen by the file's content, from the formats image_file_guard.h lists.
#include <filmcomp/error.h>

#include <OpenImageIO/imageio.h>

#include <memory>
#include <string>
#include <vector>

namespace filmcomp::nodes {

// An image file open with OpenImageIO at full resolution (MIP level 0 of a MIP-mapped file).
//
// A multi-part file (OIIO subimages: multi-part EXR, multi-page TIFF) reads as one image: part
// 0's data window, display window and channels, then the channels of each further part whose
// data window is part 0's. A further part's channel whose name is already taken is renamed
// "<part name>.<channel>", as Nuke shows it; a part that would still clash (or has no name to
// tell it apart), a deep part and a part with another data window are left out, and skipped()
// says so.
//
// Every failure throws Error "cannot read <what>'<path>': <why>" (one line, at `where`).
class ImageFile {
public:
    // `what` names the file's role in messages, e.g. "aperture image " ("" for a plain image).
    explicit ImageFile(std::string path, std::string what = "", SourceLocation where = {});
    ~ImageFile();
    ImageFile(const ImageFile&) = delete;
    ImageFile& operator=(const ImageFile&) = delete;

    // Part 0: windows, pixel type, attributes. Colour is as stored (oiio:UnassociatedAlpha).
    const OIIO::ImageSpec& spec() const { return parts_.front().spec; }
    const std::vector<std::string>& channels() const { return channels_; }
    // The type each of channels() has in the file (EXR channels may differ: half colour, float Z).
    const std::vector<OIIO::TypeDesc>& channelTypes() const { return channelTypes_; }
    const std::vector<std::string>& skipped() const { return skipped_; }
    // OIIO's name of the file format, e.g. "openexr", "png".
    std::string formatName() const { return in_->format_name(); }
    // Rows can be read in any order without decoding the file from its top (EXR, TIFF).
    bool rowsReadInAnyOrder() const;

    // Rows [y0, y1) of the data window, full width, every channel of channels(), as interleaved
    // float (channels().size() values per pixel).
    void readRows(int y0, int y1, float* pixels) const;

    [[noreturn]] void fail(const std::string& why) const;

private:
    struct Part {
        int subimage = 0;
        OIIO::ImageSpec spec;
        int firstChannel = 0;  // where its channels start in channels()
    };
    void readPart(const Part& part, int y0, int y1, float* pixels) const;

    std::string path_, what_;
    SourceLocation where_;
    std::unique_ptr<OIIO::ImageInput> in_;
    bool quiet_ = false;  // pixel reads go through the stderr capture (see image_file.cpp)
    std::vector<Part> parts_;
    std::vector<std::string> channels_;
    std::vector<OIIO::TypeDesc> channelTypes_;
    std::vector<std::string> skipped_;
};

}  // namespace filmcomp::nodes
