#include "bindings.h"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>

namespace filmcomp::python {

namespace {

// As deep as a scene file may nest: deeper is a mistake (or a list holding itself), and would
// otherwise recurse until the C stack runs out.
constexpr int kMaxDepth = 100;

std::string typeName(py::handle object) { return Py_TYPE(object.ptr())->tp_name; }

Value convert(py::handle object, const std::string& what, int depth) {
    if (depth > kMaxDepth)
        throw py::value_error(what + ": nested more than " + std::to_string(kMaxDepth) +
                              " levels deep (a list or dict holding itself?)");
    PyObject* o = object.ptr();
    if (py::isinstance<FrameWord>(object)) return Value::scalar("frame");
    if (object.is_none()) return Value();
    if (PyBool_Check(o)) return Value(o == Py_True);
    if (PyLong_Check(o)) {
        const double d = PyLong_AsDouble(o);
        if (d == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            throw py::value_error(what + ": the integer " + py::repr(object).cast<std::string>() +
                                  " is too large for a number");
        }
        return Value(d);
    }
    if (PyFloat_Check(o)) return Value(PyFloat_AS_DOUBLE(o));
    if (PyUnicode_Check(o)) return Value(object.cast<std::string>());
    if (PyList_Check(o) || PyTuple_Check(o)) {
        Value::List list;
        for (py::handle item : object) list.push_back(convert(item, what, depth + 1));
        return Value(std::move(list));
    }
    if (PyDict_Check(o)) {
        Value::Map map;
        for (auto [key, item] : py::reinterpret_borrow<py::dict>(object)) {
            if (!PyUnicode_Check(key.ptr()))
                throw py::type_error(what + ": dict keys are names (str), got a " + typeName(key) + " key");
            map.emplace_back(key.cast<std::string>(), convert(item, what, depth + 1));
        }
        return Value::map(std::move(map));
    }
    if (py::hasattr(object, "__fspath__")) {
        py::object path = py::module_::import("os").attr("fspath")(object);
        if (PyUnicode_Check(path.ptr())) return Value(path.cast<std::string>());
    }
    // numpy scalars and arrays (np.float32(2), np.array([512, 512])): as the Python values they
    // hold. A complex or object one is then refused below, by the type of what it holds.
    if (py::hasattr(object, "dtype") && py::hasattr(object, "tolist")) {
        py::object plain = object.attr("tolist")();
        if (Py_TYPE(plain.ptr()) != Py_TYPE(o)) return convert(plain, what, depth);
    }
    throw py::type_error(what + ": a " + typeName(object) +
                         " is not a filmcomp value (give None, a bool, a number, a string, a list or a dict)");
}

py::object number(double d) {
    constexpr double kExactIntegers = 9007199254740992.0;  // 2^53
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) <= kExactIntegers) return py::int_((long long)d);
    return py::float_(d);
}

void appendQuoted(std::string& out, const std::string& text) {
    out += '"';
    for (unsigned char c : text) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20 || c == 0x7f) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
            out += escaped;
        } else {
            out += char(c);  // UTF-8 passes as it is
        }
    }
    out += '"';
}

void appendYaml(std::string& out, const Value& value) {
    switch (value.kind()) {
        case Value::Kind::Null: out += "null"; return;
        case Value::Kind::Bool: out += value.asBool() ? "true" : "false"; return;
        case Value::Kind::Number: {
            const double d = value.asNumber();
            if (std::isnan(d)) {
                out += ".nan";
            } else if (std::isinf(d)) {
                out += d > 0 ? ".inf" : "-.inf";
            } else {
                char digits[32];
                out.append(digits, std::to_chars(digits, digits + sizeof digits, d).ptr);  // shortest exact
            }
            return;
        }
        case Value::Kind::String:
            // A plain scalar (FRAME's `frame`) stays plain; every other string is quoted.
            if (value.isPlainWord(value.asString())) out += value.asString();
            else appendQuoted(out, value.asString());
            return;
        case Value::Kind::List: {
            out += '[';
            const char* separator = "";
            for (const Value& item : value.asList()) {
                out += separator;
                appendYaml(out, item);
                separator = ", ";
            }
            out += ']';
            return;
        }
        case Value::Kind::Map: {
            out += '{';
            const char* separator = "";
            for (const auto& [key, item] : value.asMap()) {
                out += separator;
                appendQuoted(out, key);
                out += ": ";
                appendYaml(out, item);
                separator = ", ";
            }
            out += '}';
            return;
        }
    }
}

}  // namespace

py::str text(const std::string& s) {
    PyObject* decoded = PyUnicode_DecodeUTF8(s.data(), Py_ssize_t(s.size()), "replace");
    if (!decoded) throw py::error_already_set();  // out of memory
    return py::reinterpret_steal<py::str>(decoded);
}

py::list texts(const std::vector<std::string>& list) {
    py::list out;
    for (const std::string& s : list) out.append(text(s));
    return out;
}

Value toValue(py::handle object, const std::string& what) { return convert(object, what, 0); }

Value::Map toParams(py::handle params, const py::kwargs& kwargs, const std::string& node) {
    Value::Map map;
    auto put = [&](std::string key, py::handle value) {
        for (const auto& given : map)
            if (given.first == key) throw py::type_error("node '" + node + "': parameter '" + key + "' is given twice");
        Value converted = toValue(value, "parameter '" + key + "' of node '" + node + "'");
        map.emplace_back(std::move(key), std::move(converted));
    };
    if (!params.is_none()) {
        if (!PyDict_Check(params.ptr()))
            throw py::type_error("node '" + node + "': params must be a dict of parameter names to values, got a " +
                                 typeName(params));
        for (auto [key, value] : py::reinterpret_borrow<py::dict>(params)) {
            if (!PyUnicode_Check(key.ptr()))
                throw py::type_error("node '" + node + "': parameter names are str, got a " + typeName(key));
            put(key.cast<std::string>(), value);
        }
    }
    for (auto [name, value] : kwargs) {
        std::string key = name.cast<std::string>();
        if (!key.empty() && key.back() == '_') key.pop_back();
        put(std::move(key), value);
    }
    return map;
}

py::object fromValue(const Value& value) {
    switch (value.kind()) {
        case Value::Kind::Null: return py::none();
        case Value::Kind::Bool: return py::bool_(value.asBool());
        case Value::Kind::Number: return number(value.asNumber());
        case Value::Kind::String: {
            const std::string& word = value.asString();
            if (value.isPlainWord(word)) {
                if (value.isNumber()) return number(value.asNumber());
                if (word == "true" || word == "false") return py::bool_(word == "true");
                if (word == "frame") return py::module_::import("filmcomp").attr("FRAME");
            }
            return text(word);
        }
        case Value::Kind::List: {
            py::list list;
            for (const Value& item : value.asList()) list.append(fromValue(item));
            return std::move(list);
        }
        case Value::Kind::Map: {
            py::dict dict;
            for (const auto& [key, item] : value.asMap()) dict[text(key)] = fromValue(item);
            return std::move(dict);
        }
    }
    return py::none();
}

std::string yamlText(const Value& value) {
    std::string text;
    appendYaml(text, value);
    return text;
}

std::optional<long long> asWhole(py::handle object, long long least, long long most) {
    if (!PyIndex_Check(object.ptr()) || PyBool_Check(object.ptr())) return std::nullopt;
    const auto whole = py::reinterpret_steal<py::object>(PyNumber_Index(object.ptr()));
    if (!whole) throw py::error_already_set();
    int overflow = 0;
    const long long n = PyLong_AsLongLongAndOverflow(whole.ptr(), &overflow);
    if (overflow || n < least || n > most) return std::nullopt;
    return n;
}

namespace {
// `count` ints from a sequence; ValueError saying it should be `shape` otherwise.
void ints(py::handle object, int* out, size_t count, const std::string& what, const char* shape) {
    auto refuse = [&] {
        throw py::value_error(what + " must be " + shape + ", whole numbers, got " +
                              py::repr(object).cast<std::string>());
    };
    if (!PySequence_Check(object.ptr()) || PyUnicode_Check(object.ptr()) || py::len(object) != count) refuse();
    for (size_t i = 0; i < count; ++i) {
        const std::optional<long long> n = asWhole(object[py::int_(i)], INT_MIN, INT_MAX);
        if (!n) refuse();
        out[i] = int(*n);
    }
}
}  // namespace

Box2i toBox(py::handle object, const std::string& what) {
    int corners[4];
    ints(object, corners, 4, what, "a box (x0, y0, x1, y1)");
    return {corners[0], corners[1], corners[2], corners[3]};
}

std::pair<int, int> toPoint(py::handle object, const std::string& what) {
    int xy[2];
    ints(object, xy, 2, what, "a point (x, y)");
    return {xy[0], xy[1]};
}

py::tuple fromBox(const Box2i& box) { return py::make_tuple(box.x0, box.y0, box.x1, box.y1); }

}  // namespace filmcomp::python
