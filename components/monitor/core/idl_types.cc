#include "components/monitor/core/idl_types.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <set>

namespace ralc::monitor {
namespace {

struct Token {
  std::string text;
  int line = 0;
};

// Splits IDL text into identifiers (with ::), numbers and punctuation; drops comments, preprocessor
// lines (#include, #ifndef ...: every file is parsed on its own, in dependency order) and annotations.
std::vector<Token> Tokenize(const std::string& file, const std::string& s) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  bool line_start = true;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      line_start = true;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (line_start && c == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    if (s.compare(i, 2, "//") == 0) {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (s.compare(i, 2, "/*") == 0) {
      const std::size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) throw IdlError(file + ":" + std::to_string(line) + ": unterminated comment");
      for (std::size_t k = i; k < end; ++k) line += s[k] == '\n' ? 1 : 0;
      i = end + 2;
      continue;
    }
    if (c == '@') {  // annotation: @name or @name(...)
      ++i;
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
      if (i < s.size() && s[i] == '(') {
        while (i < s.size() && s[i] != ')') ++i;
        ++i;
      }
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_' || (c == ':' && s.compare(i, 2, "::") == 0)) {
      const std::size_t start = i;
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_' ||
                              (s[i] == ':' && s.compare(i, 2, "::") == 0))) {
        i += s[i] == ':' ? 2 : 1;
      }
      out.push_back({s.substr(start, i - start), line});
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      const std::size_t start = i;
      while (i < s.size() && std::isalnum(static_cast<unsigned char>(s[i]))) ++i;
      out.push_back({s.substr(start, i - start), line});
      continue;
    }
    if (std::strchr("{};<>[],=", c) != nullptr) {
      out.push_back({std::string(1, c), line});
      ++i;
      continue;
    }
    throw IdlError(file + ":" + std::to_string(line) + ": unexpected character '" + std::string(1, c) + "'");
  }
  return out;
}

// Primitive names, including the classic spellings, with their CDR size (string: 0).
const std::map<std::string, std::size_t>& Primitives() {
  static const std::map<std::string, std::size_t> p = {
      {"boolean", 1}, {"octet", 1},          {"char", 1},          {"int8", 1},      {"uint8", 1},
      {"int16", 2},   {"uint16", 2},         {"int32", 4},         {"uint32", 4},    {"int64", 8},
      {"uint64", 8},  {"float", 4},          {"double", 8},        {"string", 0},    {"short", 2},
      {"long", 4},    {"unsigned short", 2}, {"unsigned long", 4}, {"long long", 8}, {"unsigned long long", 8}};
  return p;
}

class Parser {
 public:
  Parser(std::string file, std::vector<Token> tokens, std::map<std::string, IdlStruct>& structs,
         std::map<std::string, IdlEnum>& enums)
      : file_(std::move(file)), t_(std::move(tokens)), structs_(structs), enums_(enums) {}

  void Run() {
    while (!AtEnd()) Definition();
  }

 private:
  bool AtEnd() const { return pos_ >= t_.size(); }
  [[noreturn]] void Fail(const std::string& what) const {
    const int line = AtEnd() ? (t_.empty() ? 1 : t_.back().line) : t_[pos_].line;
    throw IdlError(file_ + ":" + std::to_string(line) + ": " + what);
  }
  const std::string& Peek() const {
    static const std::string end = "<end of file>";
    return AtEnd() ? end : t_[pos_].text;
  }
  std::string Next() {
    if (AtEnd()) Fail("unexpected end of file");
    return t_[pos_++].text;
  }
  void Expect(const std::string& s) {
    if (Peek() != s) Fail("expected '" + s + "', found '" + Peek() + "'");
    ++pos_;
  }
  std::string Identifier() {
    const std::string s = Next();
    if (!(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) Fail("expected a name, found '" + s + "'");
    return s;
  }
  std::uint32_t Number() {
    const std::string s = Next();
    try {
      std::size_t used = 0;
      const unsigned long v = std::stoul(s, &used, 0);
      if (used != s.size()) throw std::invalid_argument(s);
      return static_cast<std::uint32_t>(v);
    } catch (const std::exception&) {
      Fail("expected a number, found '" + s + "'");
    }
  }
  std::string Scope() const {
    std::string s;
    for (const auto& m : modules_) s += m + "::";
    return s;
  }

  void Definition() {
    const std::string kw = Next();
    if (kw == "module") {
      modules_.push_back(Identifier());
      Expect("{");
      while (Peek() != "}") Definition();
      Expect("}");
      Expect(";");
      modules_.pop_back();
    } else if (kw == "struct") {
      Struct();
    } else if (kw == "enum") {
      Enum();
    } else if (kw == ";") {
    } else {
      Fail("'" + kw + "' is not supported here (module, struct and enum are)");
    }
  }

  // Resolves a type name from the innermost module outwards.
  std::string Resolve(const std::string& name) {
    if (Primitives().count(name) != 0) return name;
    const std::string bare = name.rfind("::", 0) == 0 ? name.substr(2) : name;
    for (std::size_t depth = modules_.size() + 1; depth-- > 0;) {
      std::string scope;
      for (std::size_t k = 0; k < depth; ++k) scope += modules_[k] + "::";
      const std::string q = scope + bare;
      if (structs_.count(q) != 0 || enums_.count(q) != 0) return q;
    }
    Fail("unknown type '" + name + "'");
  }

  IdlType Type() {
    IdlType t;
    std::string name = Identifier();
    if (name == "unsigned") name += " " + Identifier();
    if ((name == "long" || name == "unsigned long") && Peek() == "long") name += " " + Next();
    if (name == "sequence") {
      Expect("<");
      const IdlType inner = Type();
      if (inner.sequence) Fail("sequences of sequences are not supported");
      t.name = inner.name;
      t.sequence = true;
      if (Peek() == ",") {
        Next();
        t.bound = Number();
      }
      Expect(">");
      return t;
    }
    if (name == "string" && Peek() == "<") {
      Next();
      t.bound = Number();
      Expect(">");
    }
    t.name = Resolve(name);
    return t;
  }

  void Struct() {
    IdlStruct s;
    s.name = Scope() + Identifier();
    s.file = file_;
    if (Peek() == ";") {  // forward declaration
      Next();
      return;
    }
    Expect("{");
    std::set<std::string> names;
    while (Peek() != "}") {
      const IdlType type = Type();
      while (true) {
        IdlField f;
        f.name = Identifier();
        f.type = type;
        while (Peek() == "[") {
          Next();
          f.type.dims.push_back(Number());
          Expect("]");
        }
        if (!names.insert(f.name).second) Fail("member '" + f.name + "' defined twice in " + s.name);
        s.fields.push_back(f);
        if (Peek() != ",") break;
        Next();
      }
      Expect(";");
    }
    Expect("}");
    Expect(";");
    structs_[s.name] = s;
  }

  void Enum() {
    IdlEnum e;
    e.name = Scope() + Identifier();
    e.file = file_;
    Expect("{");
    while (Peek() != "}") {
      e.values.push_back(Identifier());
      if (Peek() == ",") Next();
    }
    Expect("}");
    Expect(";");
    enums_[e.name] = e;
  }

  std::string file_;
  std::vector<Token> t_;
  std::size_t pos_ = 0;
  std::vector<std::string> modules_;
  std::map<std::string, IdlStruct>& structs_;
  std::map<std::string, IdlEnum>& enums_;
};

// Reads plain CDR: primitives aligned to their size, counted from the end of the encapsulation header.
class Reader {
 public:
  Reader(const unsigned char* data, std::size_t size, const std::string& type) : data_(data), size_(size), type_(type) {
    if (size < 4) Fail("shorter than the 4-byte encapsulation header");
    if (data[0] != 0 || data[1] > 1) {
      Fail("encapsulation " + std::to_string(data[0]) + "," + std::to_string(data[1]) + " is not plain CDR");
    }
    little_ = data[1] == 1;
    pos_ = 4;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw IdlError("cannot decode " + type_ + " at byte " + std::to_string(pos_) + ": " + what);
  }
  void Align(std::size_t n) {
    const std::size_t off = pos_ - 4;
    pos_ = 4 + (off + n - 1) / n * n;
  }
  const unsigned char* Take(std::size_t n) {
    if (pos_ + n > size_) Fail("the payload ends after " + std::to_string(size_) + " bytes");
    const unsigned char* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  template <class T>
  T Get() {
    Align(sizeof(T));
    const unsigned char* p = Take(sizeof(T));
    unsigned char b[sizeof(T)];
    for (std::size_t k = 0; k < sizeof(T); ++k) b[k] = little_ ? p[k] : p[sizeof(T) - 1 - k];
    T v;
    std::memcpy(&v, b, sizeof(T));  // the host is little-endian (x86-64, arm64)
    return v;
  }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  const unsigned char* data_;
  std::size_t size_;
  std::string type_;
  bool little_ = true;
  std::size_t pos_ = 0;
};

}  // namespace

void IdlRegistry::Parse(const std::string& file, const std::string& text) {
  // Into copies first: a file that fails to parse adds nothing.
  auto structs = structs_;
  auto enums = enums_;
  Parser(file, Tokenize(file, text), structs, enums).Run();
  structs_ = std::move(structs);
  enums_ = std::move(enums);
}

const IdlStruct* IdlRegistry::FindStruct(const std::string& qualified) const {
  const auto it = structs_.find(qualified);
  return it == structs_.end() ? nullptr : &it->second;
}

const IdlEnum* IdlRegistry::FindEnum(const std::string& qualified) const {
  const auto it = enums_.find(qualified);
  return it == enums_.end() ? nullptr : &it->second;
}

std::vector<std::string> IdlRegistry::StructNames() const {
  std::vector<std::string> names;
  for (const auto& [name, s] : structs_) names.push_back(name);
  return names;
}

nlohmann::ordered_json IdlRegistry::Decode(const std::string& type, const unsigned char* data, std::size_t size,
                                           const DecodeOptions& options) const {
  const IdlStruct* root = FindStruct(type);
  if (root == nullptr) throw IdlError("unknown type '" + type + "' (not in the IDL files read)");
  Reader r(data, size, type);

  std::function<nlohmann::ordered_json(const std::string&)> one;
  std::function<nlohmann::ordered_json(const IdlStruct&)> record = [&](const IdlStruct& s) {
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (const IdlField& f : s.fields) {
      std::function<nlohmann::ordered_json(std::size_t)> dims = [&](std::size_t d) -> nlohmann::ordered_json {
        if (d == f.type.dims.size()) {
          if (!f.type.sequence) return one(f.type.name);
          const auto n = r.Get<std::uint32_t>();
          if (f.type.bound != 0 && n > f.type.bound) {
            r.Fail(f.name + ": " + std::to_string(n) + " elements, bound " + std::to_string(f.type.bound));
          }
          // A count the rest of the payload cannot hold is malformed (no allocation from it).
          const auto size_it = Primitives().find(f.type.name);
          const std::size_t min_elem = size_it != Primitives().end() && size_it->second > 0 ? size_it->second : 1;
          if (static_cast<std::size_t>(n) > r.remaining() / min_elem + 1) {
            r.Fail(f.name + ": " + std::to_string(n) + " elements do not fit in the payload");
          }
          nlohmann::ordered_json a = nlohmann::ordered_json::array();
          for (std::uint32_t k = 0; k < n; ++k) {
            nlohmann::ordered_json e = one(f.type.name);
            if (options.max_sequence == 0 || k < options.max_sequence) a.push_back(std::move(e));
          }
          if (options.max_sequence != 0 && n > options.max_sequence) {
            return "<sequence<" + f.type.name + ">: " + std::to_string(n) + " elements>";
          }
          return a;
        }
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        for (std::uint32_t k = 0; k < f.type.dims[d]; ++k) a.push_back(dims(d + 1));
        return a;
      };
      out[f.name] = dims(0);
    }
    return out;
  };
  one = [&](const std::string& name) -> nlohmann::ordered_json {
    if (name == "boolean") return r.Get<std::uint8_t>() != 0;
    if (name == "octet" || name == "uint8") return r.Get<std::uint8_t>();
    if (name == "int8") return r.Get<std::int8_t>();
    if (name == "char") return std::string(1, static_cast<char>(r.Get<std::uint8_t>()));
    if (name == "int16" || name == "short") return r.Get<std::int16_t>();
    if (name == "uint16" || name == "unsigned short") return r.Get<std::uint16_t>();
    if (name == "int32" || name == "long") return r.Get<std::int32_t>();
    if (name == "uint32" || name == "unsigned long") return r.Get<std::uint32_t>();
    if (name == "int64" || name == "long long") return r.Get<std::int64_t>();
    if (name == "uint64" || name == "unsigned long long") return r.Get<std::uint64_t>();
    if (name == "float") return r.Get<float>();
    if (name == "double") return r.Get<double>();
    if (name == "string") {
      const auto n = r.Get<std::uint32_t>();  // with the terminating NUL
      if (n > r.remaining()) r.Fail("a string of " + std::to_string(n) + " bytes does not fit");
      const unsigned char* p = r.Take(n);
      return std::string(reinterpret_cast<const char*>(p), n > 0 ? n - 1 : 0);
    }
    if (const IdlEnum* e = FindEnum(name)) {
      const auto v = r.Get<std::uint32_t>();
      if (v < e->values.size()) return e->values[v];
      return v;  // a value this IDL does not know: the number
    }
    if (const IdlStruct* s = FindStruct(name)) return record(*s);
    r.Fail("unknown type '" + name + "'");
  };
  return record(*root);
}

namespace {

// Writes plain CDR, little-endian, aligned as Reader reads.
class Writer {
 public:
  Writer() : out_{0, 1, 0, 0} {}
  template <class T>
  void Put(T v) {
    while ((out_.size() - 4) % sizeof(T) != 0) out_.push_back('\0');
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the host is little-endian
    out_.append(b, sizeof(T));
  }
  void Bytes(const std::string& b) { out_ += b; }
  std::size_t size() const { return out_.size(); }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace

std::string IdlRegistry::Garbage(const std::string& type, std::uint64_t seed, const GarbageOptions& options) const {
  const IdlStruct* root = FindStruct(type);
  if (root == nullptr) throw IdlError("unknown type '" + type + "' (not in the IDL files read)");
  std::mt19937_64 rng(seed);
  Writer w;
  auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  auto floating = [&]() -> double {
    if (chance(options.hostile_share)) {
      const double edge[] = {0.0,
                             -1.0,
                             std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             1e300,
                             -1e300,
                             std::numeric_limits<double>::denorm_min()};
      return edge[pick(std::size(edge))];
    }
    return std::uniform_real_distribution<double>(-100, 100)(rng);
  };
  auto integer = [&](auto lo, auto hi) {
    using T = decltype(lo);
    if (chance(options.hostile_share)) {
      const T edge[] = {T(0), lo, hi, T(1), static_cast<T>(-1)};
      return edge[pick(std::size(edge))];
    }
    return static_cast<T>(std::uniform_int_distribution<long long>(0, 1000)(rng));
  };
  std::function<void(const std::string&)> one;
  std::function<void(const IdlStruct&)> record = [&](const IdlStruct& s) {
    for (const IdlField& f : s.fields) {
      std::size_t count = 1;
      for (const auto d : f.type.dims) count *= d;
      for (std::size_t k = 0; k < count; ++k) {
        if (!f.type.sequence) {
          one(f.type.name);
          continue;
        }
        std::uint32_t n = 0;
        if (w.size() < options.max_bytes) {
          n = chance(0.2) ? static_cast<std::uint32_t>(pick(2))
                          : static_cast<std::uint32_t>(pick(options.max_sequence + 1));
          if (f.type.bound != 0) n = std::min<std::uint32_t>(n, f.type.bound);
        }
        w.Put<std::uint32_t>(n);
        for (std::uint32_t e = 0; e < n; ++e) one(f.type.name);
      }
    }
  };
  one = [&](const std::string& name) {
    if (name == "boolean") return w.Put<std::uint8_t>(static_cast<std::uint8_t>(pick(2)));
    if (name == "octet" || name == "uint8" || name == "char")
      return w.Put<std::uint8_t>(static_cast<std::uint8_t>(pick(256)));
    if (name == "int8") return w.Put<std::int8_t>(static_cast<std::int8_t>(pick(256)));
    if (name == "int16" || name == "short")
      return w.Put<std::int16_t>(integer(std::int16_t{-32768}, std::int16_t{32767}));
    if (name == "uint16" || name == "unsigned short")
      return w.Put<std::uint16_t>(integer(std::uint16_t{0}, std::uint16_t{65535}));
    if (name == "int32" || name == "long") {
      return w.Put<std::int32_t>(
          integer(std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
    }
    if (name == "uint32" || name == "unsigned long")
      return w.Put<std::uint32_t>(integer(std::uint32_t{0}, ~std::uint32_t{0}));
    if (name == "int64" || name == "long long") {
      return w.Put<std::int64_t>(
          integer(std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()));
    }
    if (name == "uint64" || name == "unsigned long long")
      return w.Put<std::uint64_t>(integer(std::uint64_t{0}, ~std::uint64_t{0}));
    if (name == "float") return w.Put<float>(static_cast<float>(floating()));
    if (name == "double") return w.Put<double>(floating());
    if (name == "string") {
      std::string text(pick(40), '\0');
      for (auto& c : text) c = static_cast<char>(1 + pick(255));  // any byte but NUL (not UTF-8, either)
      w.Put<std::uint32_t>(static_cast<std::uint32_t>(text.size() + 1));
      w.Bytes(text);
      w.Bytes(std::string(1, '\0'));
      return;
    }
    if (const IdlEnum* e = FindEnum(name)) {
      // Mostly known values; now and then one past the last, or anything.
      const std::uint32_t v = chance(0.8) ? static_cast<std::uint32_t>(pick(e->values.size()))
                                          : (chance(0.5) ? static_cast<std::uint32_t>(e->values.size()) : ~0u);
      return w.Put<std::uint32_t>(v);
    }
    if (const IdlStruct* st = FindStruct(name)) return record(*st);
    throw IdlError("unknown type '" + name + "'");
  };
  record(*root);
  return w.Take();
}

nlohmann::ordered_json SelectField(const nlohmann::ordered_json& json, const std::string& path) {
  const nlohmann::ordered_json* at = &json;
  std::size_t start = 0;
  std::string walked;
  while (start <= path.size() && !path.empty()) {
    const std::size_t dot = path.find('.', start);
    const std::string step = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (at->is_object() && at->contains(step)) {
      at = &(*at)[step];
    } else if (at->is_array() && !step.empty() && step.find_first_not_of("0123456789") == std::string::npos &&
               std::stoul(step) < at->size()) {
      at = &(*at)[std::stoul(step)];
    } else {
      throw IdlError("no field '" + step + "'" + (walked.empty() ? "" : " in '" + walked + "'"));
    }
    walked += (walked.empty() ? "" : ".") + step;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return *at;
}

}  // namespace ralc::monitor
