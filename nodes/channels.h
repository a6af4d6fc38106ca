#pragma once
// How nodes say an image lacks a channel they need: naming the channels it does have, so that
// the fix (another name, a Shuffle, another file) is in the message.
#include <filmcomp/error.h>
#include <filmcomp/image.h>

#include <string>

namespace filmcomp::nodes {

// "(it has R, G, B)", or "(it has no channels)".
inline std::string channelsItHas(const ImageInfo& info) {
    return info.channels.empty() ? "(it has no channels)" : "(it has " + listed(info.channels) + ")";
}

// "the depth input has no channel 'Z' (it has R, G, B)": `image` says which image.
inline std::string noChannel(const std::string& image, const std::string& name, const ImageInfo& info) {
    return image + " has no channel '" + name + "' " + channelsItHas(info);
}

// The ImageInfo::metadata key under which Read records the type `channel` has in its file
// ("half", "float", "uint8"...): Write's bits: auto keeps a half EXR's channels half.
inline std::string fileTypeKey(const std::string& channel) { return "filmcomp:fileType." + channel; }

}  // namespace filmcomp::nodes
