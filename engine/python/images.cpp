#include "bindings.h"

#include <pybind11/numpy.h>

#include <climits>

namespace filmcomp::python {

using namespace pybind11::literals;

namespace {

std::string shapeText(const py::array& array) {
    std::string text = "(";
    for (py::ssize_t i = 0; i < array.ndim(); ++i) text += (i ? ", " : "") + std::to_string(array.shape(i));
    return text + (array.ndim() == 1 ? ",)" : ")");
}

// The usual names for the channel counts that have one.
std::vector<std::string> defaultChannels(py::ssize_t count, const std::string& what) {
    switch (count) {
        case 1: return {"Y"};
        case 2: return {"Y", "A"};
        case 3: return {"R", "G", "B"};
        case 4: return {"R", "G", "B", "A"};
    }
    throw py::value_error(what + ": an array of " + std::to_string(count) +
                          " channels needs their names: give channels=[...], one name per channel");
}

std::vector<std::string> names(py::handle list, const std::string& what) {
    if (PyUnicode_Check(list.ptr()) || !PySequence_Check(list.ptr()))
        throw py::type_error(what + ": channels is a list of names, e.g. ['R', 'G', 'B', 'Z'], not a " +
                             std::string(Py_TYPE(list.ptr())->tp_name));
    std::vector<std::string> out;
    for (py::handle name : list) {
        if (!PyUnicode_Check(name.ptr()))
            throw py::type_error(what + ": channel names are str, got a " + std::string(Py_TYPE(name.ptr())->tp_name));
        out.push_back(name.cast<std::string>());
    }
    return out;
}

// H x W x C float32 over the Image's own buffer, no copy: the array keeps the Image alive.
py::array pixelsOf(py::object self) {
    RenderedImage& image = self.cast<RenderedImage&>();
    const std::vector<py::ssize_t> shape{image.pixels.box().height(), image.pixels.box().width(),
                                         image.pixels.channels()};
    if (image.pixels.pixelCount() == 0) return py::array_t<float>(shape);  // no buffer to view
    return py::array_t<float>(shape, image.pixels.data(), self);
}

py::dict metadataOf(const ImageInfo& info) {
    py::dict dict;
    for (const auto& [key, value] : info.metadata) dict[text(key)] = text(value);
    return dict;
}

}  // namespace

const char* const kImageArgsDoc = R"doc(

Args:
    id: the node's id.
    array: the pixels: an H x W (one channel) or H x W x C numpy array, or anything
        numpy.asarray() takes. Row 0 is the top row (y = origin[1]). float32 is used as it is;
        other float, int and uint dtypes are converted by value (255 stays 255.0); any strides
        (Fortran order, slices) are fine: the pixels are copied. TypeError for bool, complex,
        object or str arrays; ValueError for other dimensions and empty arrays.
    channels: the channel names, one per channel. Default for 1, 2, 3 and 4 channels: Y; Y, A;
        R, G, B; R, G, B, A. Required for other counts.
    origin: (x, y) of pixel [0, 0]: the data window is (x, y, x + W, y + H).
    format: the display window (x0, y0, x1, y1); default: the data window.
    colorspace: the colour space the pixels are in (an OCIO name, stored as metadata
        "oiio:ColorSpace"); default: scene_linear.
    metadata: more image metadata, a dict of str to str.

The node's cache identity is its pixels: the same pixels in a new graph reuse cached tiles.)doc";

MemoryImage toMemoryImage(const std::string& node, py::object object, const ImageArgs& args) {
    const std::string what = "image of node '" + node + "'";
    const py::module_ numpy = py::module_::import("numpy");
    const py::array array = numpy.attr("asarray")(object);
    const char kind = array.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        throw py::type_error(what + ": a numpy array of dtype " + py::str(array.dtype()).cast<std::string>() +
                             " holds no pixel values: give real numbers (float32 is used as it is; other "
                             "float, int and uint dtypes are converted)");
    if (array.ndim() != 2 && array.ndim() != 3)
        throw py::value_error(what + ": expected an H x W or H x W x C array, got one of shape " + shapeText(array));
    if (array.size() == 0) throw py::value_error(what + ": the array of shape " + shapeText(array) + " is empty");
    const py::ssize_t height = array.shape(0), width = array.shape(1);
    const py::ssize_t channels = array.ndim() == 3 ? array.shape(2) : 1;
    const auto [x0, y0] = toPoint(args.origin, what + ": origin");
    if (x0 + (long long)width > INT_MAX || y0 + (long long)height > INT_MAX || channels > INT_MAX)
        throw py::value_error(what + ": an array of shape " + shapeText(array) + " at origin (" + std::to_string(x0) +
                              ", " + std::to_string(y0) + ") lies beyond the pixel coordinates filmcomp has");

    MemoryImage image;
    image.channels = args.channels.is_none() ? defaultChannels(channels, what) : names(args.channels, what);
    image.pixels = ImageBuffer({x0, y0, x0 + int(width), y0 + int(height)}, int(channels));
    // numpy converts the dtype and walks any strides (Fortran order, slices) in one pass, straight
    // into the buffer.
    std::vector<py::ssize_t> shape(array.shape(), array.shape() + array.ndim());
    numpy.attr("copyto")(py::array_t<float>(shape, image.pixels.data(), py::none()), array, "casting"_a = "unsafe");
    if (!args.format.is_none()) image.format = toBox(args.format, what + ": format");
    if (!args.metadata.is_none()) {
        if (!PyDict_Check(args.metadata.ptr())) throw py::type_error(what + ": metadata is a dict of str to str");
        for (auto [key, value] : py::reinterpret_borrow<py::dict>(args.metadata)) {
            if (!PyUnicode_Check(key.ptr()) || !PyUnicode_Check(value.ptr()))
                throw py::type_error(what + ": metadata is a dict of str to str, got " +
                                     py::repr(key).cast<std::string>() + ": " + py::repr(value).cast<std::string>());
            image.metadata[key.cast<std::string>()] = value.cast<std::string>();
        }
    }
    if (!args.colorspace.is_none()) {
        if (!PyUnicode_Check(args.colorspace.ptr()))
            throw py::type_error(what + ": colorspace is the name of a colour space (str)");
        image.metadata["oiio:ColorSpace"] = args.colorspace.cast<std::string>();
    }
    return image;
}

void bindImages(py::module_& m) {
    py::class_<ImageInfo>(m, "ImageInfo", R"doc(What a node's image is, without computing pixels (Engine.info).

Boxes are (x0, y0, x1, y1) tuples, half-open, y down (row y = 0 is the top one), as in EXR
data windows and OpenImageIO ROIs.)doc")
        .def_property_readonly("format", [](const ImageInfo& i) { return fromBox(i.format); },
                               "The display window: the frame the artist sees.")
        .def_property_readonly("data_window", [](const ImageInfo& i) { return fromBox(i.dataWindow); },
                               "Where pixels are defined; outside it every channel reads 0.")
        .def_property_readonly("channels", [](const ImageInfo& i) { return texts(i.channels); },
                               "Channel names in order, e.g. ['R', 'G', 'B', 'A', 'Z'].")
        .def_property_readonly("metadata", &metadataOf,
                               "Facts that travel with the image (dict of str), e.g. 'oiio:ColorSpace'.")
        .def("__repr__", [](const ImageInfo& i) {
            return "<filmcomp.ImageInfo data_window=" + py::repr(fromBox(i.dataWindow)).cast<std::string>() +
                   " format=" + py::repr(fromBox(i.format)).cast<std::string>() +
                   " channels=" + py::repr(texts(i.channels)).cast<std::string>() + ">";
        });

    py::class_<RenderedImage>(m, "Image", R"doc(Pixels an Engine rendered: one node over one box.

`pixels` is an H x W x C numpy float32 array (row 0 is y = box[1], the top row; column 0 is
x = box[0]) viewing the Image's own memory, no copy; np.asarray(image) gives the same array and
image["Z"] the H x W view of one channel.)doc")
        .def_property_readonly("pixels", &pixelsOf,
                               "H x W x C float32 array of the pixels (a writable view that keeps the Image alive).")
        .def_property_readonly("channels", [](const RenderedImage& i) { return texts(i.info.channels); },
                               "Channel names, one per entry of the last axis of pixels.")
        .def_property_readonly("box", [](const RenderedImage& i) { return fromBox(i.pixels.box()); },
                               "(x0, y0, x1, y1) the pixels cover: the region rendered (by default the node's "
                               "data window).")
        .def_property_readonly("data_window", [](const RenderedImage& i) { return fromBox(i.info.dataWindow); },
                               "The node's data window (pixels outside it are 0).")
        .def_property_readonly("format", [](const RenderedImage& i) { return fromBox(i.info.format); },
                               "The node's display window.")
        .def_property_readonly("metadata", [](const RenderedImage& i) { return metadataOf(i.info); },
                               "The node's image metadata (dict of str).")
        .def_property_readonly("node", [](const RenderedImage& i) { return text(i.node); }, "Id of the node rendered.")
        .def_property_readonly("shape", [](const RenderedImage& i) {
            return py::make_tuple(i.pixels.box().height(), i.pixels.box().width(), i.pixels.channels());
        }, "(H, W, C) of pixels.")
        .def("__array__", [](py::object self, py::object dtype, py::object copy) {
            py::object array = pixelsOf(self);
            if (!dtype.is_none()) return array.attr("astype")(dtype);
            return copy.is(py::bool_(true)) ? array.attr("copy")() : array;
        }, "numpy's hook: np.asarray(image) is image.pixels.", py::arg("dtype") = py::none(),
             py::arg("copy") = py::none())
        .def("__getitem__", [](py::object self, const std::string& channel) -> py::object {
            const RenderedImage& image = self.cast<const RenderedImage&>();
            const int c = image.info.channelIndex(channel);
            if (c < 0)
                throw py::key_error("no channel '" + channel + "' in the image of '" + image.node +
                                    "' (its channels: " + listed(image.info.channels) + ")");
            const py::array pixels = pixelsOf(self);
            return pixels[py::make_tuple(py::ellipsis(), c)];
        }, "image[name]: the H x W float32 view of one channel. KeyError naming it when there is none.",
             py::arg("channel"))
        .def("__repr__", [](const RenderedImage& i) {
            return "<filmcomp.Image of '" + i.node + "' box=" + py::repr(fromBox(i.pixels.box())).cast<std::string>() +
                   " channels=" + py::repr(texts(i.info.channels)).cast<std::string>() + ">";
        });
}

}  // namespace filmcomp::python
