// The `filmcomp` Python module: scenes and graphs in, numpy arrays out. See docs/python.md.
#include "bindings.h"

#include <filmcomp/version.h>

namespace py = pybind11;
using namespace filmcomp::python;

PYBIND11_MODULE(filmcomp, m) {
    m.doc() = R"doc(filmcomp: a dataflow compositor with photographic Defocus, from Python.

Load a scene file or build a graph in code, feed numpy arrays in as sources, render any node
or region to a numpy array, write a shot's frames:

    import numpy as np, filmcomp
    plate = np.zeros((180, 320, 3), np.float32)
    plate[60:100:8, 100:220:8] = [4.0, 3.0, 1.5]          # a grid of bright lights
    g = filmcomp.GraphBuilder()
    g.add_image("plate", plate)                            # channels R, G, B
    g.add("film", "ToFilmSpace", in_="plate", curve={"gamma": 2.2})
    g.add("blur", "Defocus", in_="film", size=15)
    g.add("out", "FromFilmSpace", in_="blur")
    image = filmcomp.Engine(g.build()).render("out")
    image.pixels.shape                                     # (180, 320, 3), float32

    scene = filmcomp.load_scene("shot.yaml", set={"blur.size": 24})
    engine = scene.engine()
    for f in scene.frames:
        engine.set_frame(f)
        engine.write()

Boxes are (x0, y0, x1, y1) tuples: pixels, y down (row 0 of an array is the top), half-open.
Errors are filmcomp.Error, with the scene's file:line:column and the node id.)doc";

    m.def("version", [] { return filmcomp::version(); }, "The version of the filmcomp library, e.g. '1.0.0'.");
    m.attr("__version__") = filmcomp::version();

    py::class_<FrameWord>(m, "_FrameWord", R"doc(filmcomp.FRAME: the word `frame` of scene files, as a parameter value.

A number that is the frame being rendered, e.g. g.add("c", "Constant", color=[filmcomp.FRAME, 0, 0]).
A Python str is always a string, so "frame" would not do.)doc")
        .def("__repr__", [](const FrameWord&) { return "filmcomp.FRAME"; });
    m.attr("FRAME") = FrameWord{};
    bindErrors(m);
    bindImages(m);
    bindGraphs(m);
    bindEngine(m);
}
