#include <filmcomp/value.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

namespace filmcomp {

namespace {

// Parses the whole of `text` as a number the way YAML 1.2 core schema does (".inf", ".nan" too).
bool parseNumber(const std::string& text, double& out) {
    if (text.empty()) return false;
    static const std::pair<const char*, double> specials[] = {
        {".inf", INFINITY}, {"+.inf", INFINITY}, {"-.inf", -INFINITY}, {".Inf", INFINITY},
        {"-.Inf", -INFINITY}, {".nan", NAN}, {".NaN", NAN}};
    for (const auto& [name, value] : specials)
        if (text == name) { out = value; return true; }
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    double d = std::strtod(begin, &end);
    // Underflow (1e-310, a subnormal, or 1e-400, zero) is a number; overflow is not.
    if (end != begin + text.size() || (errno == ERANGE && std::isinf(d))) return false;
    // strtod accepts "inf"/"nan"/hex floats; YAML scene files spell those differently.
    for (char c : text)
        if (std::isalpha(static_cast<unsigned char>(c)) && c != 'e' && c != 'E') return false;
    out = d;
    return true;
}

}  // namespace

Value Value::map(Map m) {
    Value v;
    v.kind_ = Kind::Map;
    v.map_ = std::move(m);
    return v;
}

Value Value::scalar(std::string text) {
    Value v(std::move(text));
    v.untypedScalar_ = true;
    return v;
}

bool Value::isNumber() const {
    double d;
    return kind_ == Kind::Number || (untypedScalar_ && parseNumber(string_, d));
}

std::string Value::describe() const {
    switch (kind_) {
        case Kind::Null: return "nothing";
        case Kind::Bool: return "a boolean";
        case Kind::Number: return "a number";
        case Kind::String: return "'" + string_ + "'";
        case Kind::List: return "a list";
        case Kind::Map: return "a map";
    }
    return "a value";
}

double Value::asNumber() const {
    if (kind_ == Kind::Number) return number_;
    double d;
    if (untypedScalar_ && parseNumber(string_, d)) return d;
    throw Error("expected a number, got " + describe(), where);
}

double Value::asFiniteNumber() const {
    double d = asNumber();
    if (!std::isfinite(d)) throw Error("expected a finite number, got " + canonical(), where);
    return d;
}

int Value::asInt() const {
    double d = asNumber();
    if (!(d == std::floor(d)) || std::fabs(d) > 2147483647.0)
        throw Error("expected a whole number, got " + canonical(), where);
    return int(d);
}

bool Value::asBool() const {
    if (kind_ == Kind::Bool) return number_ != 0;
    if (untypedScalar_) {
        if (string_ == "true" || string_ == "yes" || string_ == "on") return true;
        if (string_ == "false" || string_ == "no" || string_ == "off") return false;
    }
    throw Error("expected true or false, got " + describe(), where);
}

const std::string& Value::asString() const {
    if (kind_ != Kind::String) throw Error("expected a string, got " + describe(), where);
    return string_;
}

const Value::List& Value::asList() const {
    if (kind_ != Kind::List) throw Error("expected a list, got " + describe(), where);
    return list_;
}

const Value::Map& Value::asMap() const {
    if (kind_ != Kind::Map) throw Error("expected a map, got " + describe(), where);
    return map_;
}

std::vector<double> Value::asNumbers() const {
    if (isNumber()) return {asNumber()};
    if (!isList()) throw Error("expected a number or a list of numbers, got " + describe(), where);
    std::vector<double> out;
    for (const Value& v : asList()) out.push_back(v.asNumber());
    return out;
}

const Value* Value::find(const std::string& key) const {
    if (kind_ != Kind::Map) return nullptr;
    for (const auto& [k, v] : map_)
        if (k == key) return &v;
    return nullptr;
}

std::string Value::canonical() const { return text(true); }

std::string Value::str() const { return text(false); }

// Exact: every bit of a number and strings quoted, so no two values share a text. Otherwise
// numbers to 15 digits (which round-trips what people type) and strings as they are.
std::string Value::text(bool exact) const {
    const int precision = exact ? 17 : 15;
    std::ostringstream os;
    switch (kind_) {
        case Kind::Null: os << "null"; break;
        case Kind::Bool: os << (number_ != 0 ? "true" : "false"); break;
        case Kind::Number: os << std::setprecision(precision) << number_; break;
        case Kind::String: {
            double d;
            if (untypedScalar_ && parseNumber(string_, d)) os << std::setprecision(precision) << d;
            else if (exact) os << std::quoted(string_);
            else os << string_;
            break;
        }
        case Kind::List: {
            os << "[";
            for (size_t i = 0; i < list_.size(); ++i) os << (i ? ", " : "") << list_[i].text(exact);
            os << "]";
            break;
        }
        case Kind::Map: {
            os << "{";
            for (size_t i = 0; i < map_.size(); ++i)
                os << (i ? ", " : "") << map_[i].first << ": " << map_[i].second.text(exact);
            os << "}";
            break;
        }
    }
    return os.str();
}

Value Value::withStrings(const std::function<std::string(const std::string&, const SourceLocation&)>& edit) const {
    Value copy = *this;
    if (kind_ == Kind::String) copy.string_ = edit(string_, where);
    for (Value& item : copy.list_) item = item.withStrings(edit);
    for (auto& entry : copy.map_) entry.second = entry.second.withStrings(edit);
    return copy;
}

}  // namespace filmcomp
