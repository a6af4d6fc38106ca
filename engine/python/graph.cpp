#include "bindings.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

namespace filmcomp::python {

namespace {

const Graph::Entry& entryOf(const Graph& graph, const std::string& id) {
    const int n = graph.find(id);
    if (n < 0) throw Error("no node '" + id + "' in the graph");
    return graph.entry(size_t(n));
}

py::dict paramsDict(const Value::Map& params) {
    py::dict dict;
    for (const auto& [key, value] : params) dict[text(key)] = fromValue(value);
    return dict;
}

const char* missingFramesName(MissingFrames missing) {
    switch (missing) {
        case MissingFrames::Error: return "error";
        case MissingFrames::Black: return "black";
        case MissingFrames::Hold: return "hold";
    }
    return "error";
}

int frameNumber(py::handle frame) {
    const std::optional<long long> number = asWhole(frame);
    if (!number)
        throw py::type_error("frames: give a frame list (\"1001-1100\"), a list of ints or an int, got " +
                             py::repr(frame).cast<std::string>());
    return int(*number);
}

ParamOverride overrideOf(const std::string& key, py::handle value) {
    const size_t dot = key.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
        throw py::value_error("set: keys are 'ID.KEY' (e.g. 'blur.size' or 'film.curve.gamma'), got '" + key + "'");
    return {key.substr(0, dot), key.substr(dot + 1), yamlText(toValue(value, "set['" + key + "']"))};
}

LoadOptions loadOptions(py::handle set, py::handle vars, py::handle frames, py::handle missingFrames) {
    LoadOptions options;
    if (PyDict_Check(set.ptr())) {
        for (auto [key, value] : py::reinterpret_borrow<py::dict>(set)) {
            if (!PyUnicode_Check(key.ptr())) throw py::type_error("set: keys are 'ID.KEY' strings");
            options.overrides.push_back(overrideOf(key.cast<std::string>(), value));
        }
    } else if (!set.is_none()) {
        if (PyUnicode_Check(set.ptr()))
            throw py::type_error("set: give a dict {'ID.KEY': value} or a list of 'ID.KEY=VALUE' strings, not a str");
        for (py::handle item : set) {
            if (!PyUnicode_Check(item.ptr()))
                throw py::type_error("set: a list of overrides holds 'ID.KEY=VALUE' strings, got " +
                                     py::repr(item).cast<std::string>());
            options.overrides.push_back(parseOverride(item.cast<std::string>()));
        }
    }
    if (!vars.is_none()) {
        if (!PyDict_Check(vars.ptr())) throw py::type_error("vars: give a dict {'NAME': value}");
        for (auto [name, value] : py::reinterpret_borrow<py::dict>(vars))
            options.variables[py::str(name).cast<std::string>()] = py::str(value).cast<std::string>();
    }
    if (PyUnicode_Check(frames.ptr())) {
        options.frames = parseFrames(frames.cast<std::string>());
    } else if (!py::isinstance<py::iterable>(frames)) {
        if (!frames.is_none()) options.frames = std::vector<int>{frameNumber(frames)};
    } else {
        options.frames.emplace();
        for (py::handle frame : frames) options.frames->push_back(frameNumber(frame));
    }
    if (!missingFrames.is_none()) {
        if (!PyUnicode_Check(missingFrames.ptr())) throw py::type_error("missing_frames: give 'error', 'black' or 'hold'");
        options.missingFrames = parseMissingFrames(missingFrames.cast<std::string>());
    }
    return options;
}

py::dict settingsDict(const SceneSettings& s) {
    py::dict d;
    d["tile_size"] = s.tileSize;
    d["threads"] = s.threads;
    d["cache_mb"] = s.cacheMegabytes;
    d["max_image_pixels"] = s.maxImagePixels;
    d["camera"] = fromValue(s.camera);
    d["frames"] = s.frames;
    d["missing_frames"] = missingFramesName(s.missingFrames);
    return d;
}

constexpr const char* kLoadArgsDoc = R"doc(
    set: parameter overrides, as `filmcomp render --set`: a dict {"ID.KEY": value} (value a
        Python value as GraphBuilder.add takes; "film.curve.gamma" reaches into a map), or a
        list of "ID.KEY=VALUE" strings whose VALUE is YAML text, exactly as on the command line.
        Errors in them name "--set ID.KEY=VALUE"; relative paths in them are relative to the
        current folder.
    vars: {NAME: value} for ${NAME} in the scene's strings (values go through str()); an
        undefined one falls back to the environment's NAME, else is an error.
    frames: the shot's frames, replacing settings.frames: "1001-1100", "1-10x2", "1,5,9", a
        list of ints or one int.
    missing_frames: "error", "black" or "hold": what a Read of a sequence does without a frame's
        file, replacing settings.missing_frames.

Raises filmcomp.Error naming file:line:column for any problem in the scene.)doc";

std::string loadDoc(const char* head) { return head + std::string(kLoadArgsDoc); }

}  // namespace

// Building graphs and loading scenes read files (and hash in-memory pixels): the GIL is
// released meanwhile wherever only immutable C++ objects are read (not GraphBuilder's list).
void bindGraphs(py::module_& m) {
    py::class_<GraphRef> graph(m, "Graph", R"doc(An immutable, validated node graph.

Made by GraphBuilder.build(), load_scene() (Scene.graph) or from another Graph (with_params,
with_image, at_frame): every change gives a new Graph, and the nodes it shares with the old one
keep their cached tiles. Nodes are named by their string ids.)doc");
    graph
        .def_property_readonly("nodes", [](const GraphRef& g) {
            py::list ids;
            for (size_t i = 0; i < g.graph->size(); ++i) ids.append(text(g.graph->entry(i).decl.id));
            return ids;
        }, "Node ids in declaration order.")
        .def_property_readonly("outputs", [](const GraphRef& g) {
            py::list ids;
            for (int n : g.graph->outputs()) ids.append(text(g.graph->entry(size_t(n)).decl.id));
            return ids;
        }, "Ids of the sink (Write) nodes, in declaration order: what Engine.write() renders by default.")
        .def_property_readonly("frame", [](const GraphRef& g) { return g.graph->frame(); },
                               "The frame of a shot the graph is at (an int), or None for a still.")
        .def_property_readonly("animated", [](const GraphRef& g) { return g.graph->animated(); },
                               "Whether any node depends on the frame (keyframes, image sequences).")
        .def("node_type",
             [](const GraphRef& g, const std::string& id) { return text(entryOf(*g.graph, id).decl.type); },
             "The type of node `id`, e.g. 'Defocus'. filmcomp.Error naming it when there is no such node.",
             py::arg("id"))
        .def("params", [](const GraphRef& g, const std::string& id, bool resolved) {
            const Graph::Entry& entry = entryOf(*g.graph, id);
            if (resolved) return paramsDict(entry.decl.params);
            for (const NodeDecl& decl : g.graph->declarations())
                if (decl.id == id) return paramsDict(decl.params);
            return paramsDict(entry.decl.params);
        }, R"doc(The parameters node `id` was given, as a dict of Python values (defaults not included).

Args:
    id: the node's id.
    resolved: False (default): as declared, keyframed values as their {"keys": ...} dicts, the
        form with_params() takes; True: as the node was built at this graph's frame.

Numbers come back as int when whole. filmcomp.Error naming `id` when there is no such node.)doc",
             py::arg("id"), py::arg("resolved") = false)
        .def("inputs", [](const GraphRef& g, const std::string& id) {
            const Graph::Entry& entry = entryOf(*g.graph, id);
            const std::vector<std::string> slots = entry.node->inputSlots();
            py::dict inputs;
            for (size_t slot = 0; slot < slots.size() && slot < entry.inputs.size(); ++slot) {
                const int source = entry.inputs[slot];
                inputs[text(slots[slot])] = source < 0 ? py::object(py::none())
                                                       : py::object(text(g.graph->entry(size_t(source)).decl.id));
            }
            return inputs;
        }, "The inputs of node `id`: {slot: source id or None when unconnected}, e.g. {'in': 'film', 'depth': None}.",
             py::arg("id"))
        .def("with_params", [](const GraphRef& g, const std::string& id, py::object params, const py::kwargs& kwargs) {
            const Value::Map values = toParams(params, kwargs, id);
            const py::gil_scoped_release unlocked;
            return GraphRef{g.graph->withParams(id, values)};
        }, R"doc(The same graph with parameters of node `id` set (the others kept).

    g2 = graph.with_params("blur", size=24)
    g2 = graph.with_params("grade", {"gain": [1, 0.9, 0.8]}, offset=0.01)

Args:
    id: the node's id.
    params: a dict {name: value}; then keyword arguments (`in_=` for `in`: one trailing '_' is
        dropped). Values as GraphBuilder.add takes. A map value replaces the whole map.

Raises filmcomp.Error naming `id` when there is no such node or the node refuses a value (an
unknown parameter is named too).)doc",
             py::arg("id"), py::arg("params") = py::none(), py::pos_only())
        .def("at_frame",
             [](const GraphRef& g, int frame) {
                 const py::gil_scoped_release unlocked;
                 return GraphRef{g.graph->atFrame(frame)};
             },
             "The graph at another frame of a shot (keyframes resolved there, sequences at that file).",
             py::arg("frame"))
        .def("__len__", [](const GraphRef& g) { return g.graph->size(); })
        .def("__contains__", [](const GraphRef& g, const std::string& id) { return g.graph->find(id) >= 0; })
        .def("__repr__", [](const GraphRef& g) {
            std::string repr = "<filmcomp.Graph of " + std::to_string(g.graph->size()) + " nodes";
            if (g.graph->frame()) repr += " at frame " + std::to_string(*g.graph->frame());
            return repr + ">";
        });
    static const std::string withImageDoc =
        std::string(R"doc(The same graph with node `id` replaced by an image held in memory.

An InMemory node holding `array`: feeds a scene's Read from memory, say,
scene.graph.with_image("plate", pixels).)doc") + kImageArgsDoc;
    defImageMethod(graph, "with_image", [](const GraphRef& self, const std::string& id, MemoryImage image) {
        const py::gil_scoped_release unlocked;
        return GraphRef{self.graph->withImage(id, std::move(image))};
    }, withImageDoc.c_str());

    py::class_<GraphBuilder> builder(m, "GraphBuilder", R"doc(Builds a Graph in code, node by node.

    g = filmcomp.GraphBuilder()
    g.add_image("plate", pixels)                      # a numpy array
    g.add("film", "ToFilmSpace", in_="plate", curve={"gamma": 2.2})
    g.add("blur", "Defocus", {"in": "film", "size": 12})
    graph = g.build()

`filmcomp nodes` (the command line) lists every node type with its parameters.)doc");
    builder.def(py::init<>())
        .def("add", [](GraphBuilder& self, const std::string& id, const std::string& type, py::object params,
                       const py::kwargs& kwargs) -> GraphBuilder& {
            return self.add(id, type, toParams(params, kwargs, id));
        }, py::return_value_policy::reference_internal,
             R"doc(Adds node `id` of type `type` and returns the builder (calls chain).

Args:
    id: the node's id: unique, no '.'.
    type: a node type, e.g. "Read", "Defocus", "Write".
    params: a dict {name: value}; then keyword arguments (`in_=` for `in`, `from_=` for `from`:
        one trailing '_' is dropped). Inputs are the source nodes' ids. Values: None, bool,
        int, float, str (always a string, never parsed), os.PathLike, list/tuple, dict with str
        keys (a keyframe curve is {"keys": [[frame, value], ...], "interpolation": "smooth"}),
        numpy scalars and arrays (their tolist()), and filmcomp.FRAME for the word `frame`.

Nothing is checked until build().)doc",
             py::arg("id"), py::arg("type"), py::arg("params") = py::none(), py::pos_only())
        .def("build", [](const GraphBuilder& b) { return GraphRef{b.build()}; },
             "The Graph of the nodes added. Raises filmcomp.Error naming the node for an unknown type, "
             "parameter or input id, a wrong value, a cycle, ...");
    static const std::string addImageDoc =
        std::string("Adds an in-memory image node `id` holding `array` and returns the builder.") + kImageArgsDoc;
    defImageMethod(builder, "add_image",
                   [](GraphBuilder& self, const std::string& id, MemoryImage image) -> GraphBuilder& {
                       return self.addImage(id, std::move(image));
                   },
                   addImageDoc.c_str());

    py::class_<Scene>(m, "Scene", "A loaded scene file: its graph and its settings (load_scene, parse_scene).")
        .def_property_readonly("path", [](const Scene& s) { return text(s.path); }, "The scene file's path (or name).")
        .def_property_readonly("graph", [](const Scene& s) { return GraphRef{s.graph}; },
                               "The scene's Graph, at the first of its frames.")
        .def_property_readonly("frames", [](const Scene& s) { return s.settings.frames; },
                               "The shot's frames (list of int), [] for a still.")
        .def_property_readonly("settings", [](const Scene& s) { return settingsDict(s.settings); },
                               "The scene's settings: dict with tile_size, threads, cache_mb, max_image_pixels, "
                               "camera (None or a dict), frames, missing_frames.")
        .def("__repr__", [](const Scene& s) { return "<filmcomp.Scene '" + s.path + "'>"; });

    static const std::string loadSceneDoc = loadDoc(R"doc(Loads a scene file (YAML: the README's scene file reference).

Args:
    path: the scene file (str or os.PathLike); relative paths inside resolve against its folder.)doc");
    m.def("load_scene", [](const std::filesystem::path& path, py::object set, py::object vars, py::object frames,
                           py::object missingFrames) {
        const LoadOptions options = loadOptions(set, vars, frames, missingFrames);
        const py::gil_scoped_release unlocked;
        return loadScene(path.string(), options);
    }, loadSceneDoc.c_str(), py::arg("path"), py::kw_only(), py::arg("set") = py::none(), py::arg("vars") = py::none(),
          py::arg("frames") = py::none(), py::arg("missing_frames") = py::none());

    static const std::string parseSceneDoc = loadDoc(R"doc(A scene from YAML text, as load_scene() reads a file.

Args:
    text: the scene's YAML.
    name: what errors call the text in their file:line:column.
    base_dir: the folder relative paths resolve against (default: the current folder).)doc");
    m.def("parse_scene", [](const std::string& yaml, const std::string& name, const std::filesystem::path& baseDir,
                            py::object set, py::object vars, py::object frames, py::object missingFrames) {
        const LoadOptions options = loadOptions(set, vars, frames, missingFrames);
        const py::gil_scoped_release unlocked;
        return parseScene(yaml, name, baseDir.string(), options);
    }, parseSceneDoc.c_str(), py::arg("text"), py::arg("name") = "<string>", py::arg("base_dir") = "",
          py::kw_only(), py::arg("set") = py::none(), py::arg("vars") = py::none(), py::arg("frames") = py::none(),
          py::arg("missing_frames") = py::none());

    m.def("parse_frames", &parseFrames, R"doc(The frames of a frame list, in the order written (list of int).

"1001-1100", "1-10x2" (every 2nd), "1,5,9", "1001-1010,1020", "-5--1". filmcomp.Error for a
malformed list.)doc", py::arg("frames"));
}

}  // namespace filmcomp::python
