#pragma once
// Parameter values of nodes: a small JSON-like tree that remembers where in the scene file each
// value was written. The YAML loader produces it; C++ callers build it directly, so the engine
// never depends on YAML.
#include <filmcomp/api.h>
#include <filmcomp/error.h>

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace filmcomp {

class FILMCOMP_API Value {
public:
    enum class Kind { Null, Bool, Number, String, List, Map };
    using List = std::vector<Value>;
    using Map = std::vector<std::pair<std::string, Value>>;  // keeps the order the user wrote

    Value() = default;
    Value(bool b) : kind_(Kind::Bool), number_(b ? 1 : 0) {}
    Value(double d) : kind_(Kind::Number), number_(d) {}
    Value(int i) : kind_(Kind::Number), number_(i) {}
    Value(const char* s) : kind_(Kind::String), string_(s) {}
    Value(std::string s) : kind_(Kind::String), string_(std::move(s)) {}
    Value(List l) : kind_(Kind::List), list_(std::move(l)) {}
    static Value map(Map m);
    // A scalar whose type the author did not pin down (YAML plain scalars): read as a number
    // or a bool when asked for one, as a string otherwise.
    static Value scalar(std::string text);

    Kind kind() const { return kind_; }
    bool isNull() const { return kind_ == Kind::Null; }
    bool isList() const { return kind_ == Kind::List; }
    bool isMap() const { return kind_ == Kind::Map; }
    bool isNumber() const;
    bool isString() const { return kind_ == Kind::String; }
    // A plain (unquoted) YAML scalar spelled `word`, such as the keyword `frame`.
    bool isPlainWord(const std::string& word) const { return untypedScalar_ && string_ == word; }

    // Typed access: each throws filmcomp::Error at this value's location when the type is wrong.
    double asNumber() const;
    double asFiniteNumber() const;
    int asInt() const;
    bool asBool() const;
    const std::string& asString() const;
    const List& asList() const;
    const Map& asMap() const;
    std::vector<double> asNumbers() const;  // a list of numbers

    const Value* find(const std::string& key) const;  // map lookup, nullptr when absent
    std::string describe() const;   // "a number", "a list", ... for messages
    std::string canonical() const;  // stable, exact text used for hashing
    std::string str() const;        // as a scene would spell it, for people: 0.18, auto, [u, v]

    // A copy with every string inside (quoted or plain, map keys aside) replaced by
    // `edit(text, where)`; plain scalars stay plain, so "${SIZE}" that becomes "24" is a number.
    Value withStrings(const std::function<std::string(const std::string&, const SourceLocation&)>& edit) const;

    SourceLocation where;

private:
    std::string text(bool exact) const;

    Kind kind_ = Kind::Null;
    bool untypedScalar_ = false;
    double number_ = 0;
    std::string string_;
    List list_;
    Map map_;
};

}  // namespace filmcomp
