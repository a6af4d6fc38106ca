#include "bindings.h"

#include <pybind11/eval.h>

namespace filmcomp::python {

namespace {

// Exception classes are Python classes (pybind11 can only make them from C++ as bare ones), so
// they get a documented constructor, attributes and pickling.
constexpr const char* kErrorClasses = R"py(
class Error(Exception):
    """What filmcomp refuses or fails at: a scene, a graph, a parameter, a render.

    str(error) is the whole message as the command line prints it,
    "scene.yaml:12:5: node 'blur': unknown key 'sise'". Attributes:

    message   what went wrong, without location and node
    location  "file:line:column" of the scene value that caused it, the origin of a value
              given from outside a file (e.g. "--set blur.size=20" for load_scene's `set`),
              or "" when unknown (graphs built in code)
    file, line, column
              the parts of location ("", 0, 0 when unknown; line and column are 1-based)
    node      id of the node the error is about, or None

    Arguments that are wrong for Python reasons (a numpy array of complex numbers, a box that is
    not four numbers) raise TypeError or ValueError instead.
    """

    def __init__(self, what, message=None, location="", file="", line=0, column=0, node=None):
        super().__init__(what)
        self.message = what if message is None else message
        self.location = location
        self.file = file
        self.line = line
        self.column = column
        self.node = node

    def __reduce__(self):
        # Whole, not args alone: multiprocessing hands errors between processes by pickling.
        return (type(self), (self.args[0], self.message, self.location, self.file, self.line,
                             self.column, self.node))


class Cancelled(Error):
    """A render stopped because Engine.cancel() asked it to (Ctrl-C raises KeyboardInterrupt)."""
)py";

// The classes outlive every translation (held for the life of the process, as pybind11's own
// registered exceptions are).
py::handle errorClass;
py::handle cancelledClass;

void raise(py::handle type, const Error& e) {
    const SourceLocation& where = e.where();
    const py::object node = e.nodeId().empty() ? py::object(py::none()) : py::object(text(e.nodeId()));
    const py::object error = type(text(e.what()), text(e.message()), text(where.str()), text(where.file),
                                  where.line, where.column, node);
    PyErr_SetObject(type.ptr(), error.ptr());
}

}  // namespace

void bindErrors(py::module_& m) {
    py::exec(kErrorClasses, m.attr("__dict__"));
    errorClass = py::object(m.attr("Error")).release();
    cancelledClass = py::object(m.attr("Cancelled")).release();
    py::register_exception_translator([](std::exception_ptr thrown) {
        try {
            if (thrown) std::rethrow_exception(thrown);
        } catch (const Cancelled& e) {
            raise(cancelledClass, e);
        } catch (const Error& e) {
            raise(errorClass, e);
        }
    });
}

}  // namespace filmcomp::python
