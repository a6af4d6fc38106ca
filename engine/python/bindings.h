#pragma once
// The pieces of the `filmcomp` Python module (module.cpp puts them together). Only the public
// headers include/filmcomp/*.h are used: the library may be a shared one hiding everything else.
#include <filmcomp/engine.h>
#include <filmcomp/graph.h>
#include <filmcomp/scene.h>

#include <pybind11/pybind11.h>

#include <climits>
#include <memory>
#include <optional>
#include <string>

namespace filmcomp::python {

namespace py = pybind11;

// values.cpp: Python values <-> filmcomp::Value, boxes, text.

// C++ text as a Python str. Channel names, metadata and file names come from files and may be
// any bytes: what is not UTF-8 becomes U+FFFD rather than an exception while reporting another.
py::str text(const std::string& s);
py::list texts(const std::vector<std::string>& list);

// The plain word `frame` of scene files (a keyframe-free "the frame being rendered"), which no
// Python string can say: a str is always a string. Exposed as filmcomp.FRAME.
struct FrameWord {};

// `object` as a Value: None, bool, int, float, str, os.PathLike (its path), list/tuple, dict with
// str keys, numpy scalars and arrays (as their tolist()) and FRAME. TypeError naming `what` (e.g.
// "parameter 'size' of node 'blur'") for anything else.
Value toValue(py::handle object, const std::string& what);
// The parameters of node `node`: the dict `params` (may be None), then the keyword arguments, a
// trailing '_' removed from their names (so `in_=` says `in`, a Python keyword).
Value::Map toParams(py::handle params, const py::kwargs& kwargs, const std::string& node);
// Numbers become int when whole (and exactly representable), else float; YAML plain scalars
// become what YAML 1.2 reads them as (numbers, true/false); the word `frame` becomes FRAME.
py::object fromValue(const Value& value);
// `value` as YAML flow text that reads back as the same value: how Python values reach
// LoadOptions::overrides, which take text.
std::string yamlText(const Value& value);

// An int, numpy integer or anything with __index__ (not a bool), from `least` to `most`; none
// otherwise.
std::optional<long long> asWhole(py::handle object, long long least = INT_MIN, long long most = INT_MAX);
// Boxes are (x0, y0, x1, y1) tuples: half-open, y down, like include/filmcomp/box.h.
Box2i toBox(py::handle object, const std::string& what);
std::pair<int, int> toPoint(py::handle object, const std::string& what);
py::tuple fromBox(const Box2i& box);

// errors.cpp: filmcomp.Error and filmcomp.Cancelled, and the translation of C++ errors to them.
void bindErrors(py::module_& m);

// images.cpp: numpy arrays -> MemoryImage, and the Image / ImageInfo classes renders return.
struct ImageArgs {
    py::object channels, origin, format, colorspace, metadata;
};
// The arguments of add_image / with_image, documented once for both.
extern const char* const kImageArgsDoc;
MemoryImage toMemoryImage(const std::string& node, py::object array, const ImageArgs& args);
// Defines `name(self, id, array, *, channels=None, origin=(0, 0), format=None, colorspace=None,
// metadata=None)` on `cls` (GraphBuilder.add_image and Graph.with_image take the same image
// arguments), calling `f(self, id, image)`.
template <class Class, class F>
void defImageMethod(Class& cls, const char* name, F f, const char* doc) {
    cls.def(
        name,
        [f](typename Class::type& self, const std::string& id, py::object array, py::object channels,
            py::object origin, py::object format, py::object colorspace, py::object metadata) -> decltype(auto) {
            return f(self, id, toMemoryImage(id, array, {channels, origin, format, colorspace, metadata}));
        },
        doc, py::return_value_policy::reference_internal, py::arg("id"), py::arg("array"), py::kw_only(),
        py::arg("channels") = py::none(), py::arg("origin") = py::make_tuple(0, 0), py::arg("format") = py::none(),
        py::arg("colorspace") = py::none(), py::arg("metadata") = py::none());
}
// filmcomp.Image: what a render gives back, the pixels of `node` over `pixels.box()` and the
// node's image facts.
struct RenderedImage {
    std::string node;
    ImageBuffer pixels;
    ImageInfo info;
};
void bindImages(py::module_& m);

// graph.cpp: Graph, GraphBuilder, Scene, load_scene, parse_scene (Scene.engine is render.cpp's).
struct GraphRef {
    std::shared_ptr<const Graph> graph;
};
void bindGraphs(py::module_& m);

// render.cpp: Cache, Engine, Scene.engine.
void bindEngine(py::module_& m);

}  // namespace filmcomp::python
