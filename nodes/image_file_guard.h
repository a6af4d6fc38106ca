#pragma once
// Which of OpenImageIO's readers a file goes to, decided by its first bytes before OIIO opens
// it. Left to itself, OIIO 2.4 (Debian 12's) tries a file on the reader its extension names and
// then on every reader it has (PSD, RLA, IFF, FITS...), and many of those readers trust their
// files: scripts/fuzz.sh found reads and writes outside their buffers (SGI), integer overflow
// (DPX) and multi-gigabyte allocations from a damaged header (DPX), all fixed in later OIIO
// releases. So filmcomp reads the formats a compositor works in, each through its own reader
// only, and first checks what OIIO 2.4 would trust in the two whose readers it has to protect
// (SGI, DPX).
#include <string>

namespace filmcomp::nodes {

struct ReaderChoice {
    std::string format;   // OIIO's name of the reader, e.g. "openexr"; empty when refused
    std::string refusal;  // why not, in a few words, when refused
    int error = 0;        // errno when the file could not be opened or read (no format, no refusal)
};

// The reader for the file at `path` (a regular file the caller could open): EXR, TIFF, PNG,
// JPEG, DPX, Radiance HDR or SGI, by their magic numbers whatever the file's name. Anything else
// is refused, as is an SGI or DPX file whose header or RLE rows OIIO 2.4 would read beyond its
// buffers or allocate gigabytes for.
ReaderChoice chooseReader(const std::string& path);

}  // namespace filmcomp::nodes
