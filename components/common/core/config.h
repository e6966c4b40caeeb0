#pragma once

// Typed configuration from YAML. Every Options struct of ralc declares a Schema that mirrors its members:
// keys absent from the file keep the struct's documented defaults; an unknown key, a value of the wrong
// type or out of range is an InputError naming the file, the line and the key.
//
//   struct TalkerOptions {
//     double rate_hz = 10.0;
//     static const config::Schema<TalkerOptions>& Schema();
//   };
//   const config::Schema<TalkerOptions>& TalkerOptions::Schema() {
//     static const auto schema = config::Schema<TalkerOptions>()
//         .Field("rate_hz", &TalkerOptions::rate_hz, "publish rate in Hz", config::Range<double>{0.1, 1e3});
//     return schema;
//   }

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "components/common/core/errors.h"

namespace ralc::common::config {

// Inclusive bounds on a numeric value.
template <class V>
struct Range {
  V min;
  V max;
};

// A cross-field violation found by a Schema check.
struct Violation {
  std::string key;
  std::string message;
};

// Reads a YAML file. A missing or unreadable file, or malformed YAML, is an InputError naming the file
// (and the line of the syntax error).
YAML::Node LoadYamlFile(const std::string& path);

// Parses "a.b.c=value" into a map node {a: {b: {c: value}}}, the value parsed as YAML. InputError when
// the assignment has no '=' or an empty key.
YAML::Node ParseAssignment(const std::string& assignment);

namespace detail {

// "'fast'", "a sequence", "a map", "null" — how a bad value is named in an error.
std::string Describe(const YAML::Node& node);
int LineOf(const YAML::Node& node);
std::string Join(const std::string& prefix, const std::string& key);
[[noreturn]] void Fail(const std::string& file, const std::string& key, const YAML::Node& node,
                       const std::string& message);

template <class V>
struct IsVector : std::false_type {};
template <class V>
struct IsVector<std::vector<V>> : std::true_type {};

template <class V>
std::string TypeName() {
  if constexpr (std::is_same_v<V, bool>) {
    return "a boolean (true/false)";
  } else if constexpr (std::is_integral_v<V> && std::is_unsigned_v<V>) {
    return "a non-negative integer";
  } else if constexpr (std::is_integral_v<V>) {
    return "an integer";
  } else if constexpr (std::is_floating_point_v<V>) {
    return "a number";
  } else if constexpr (std::is_same_v<V, std::string>) {
    return "a string";
  } else {
    return "a list";
  }
}

template <class V>
V Convert(const YAML::Node& node, const std::string& file, const std::string& key) {
  if constexpr (IsVector<V>::value) {
    using E = typename V::value_type;
    if (!node.IsSequence()) Fail(file, key, node, "expected a list, got " + Describe(node));
    V out;
    out.reserve(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(Convert<E>(node[i], file, key + "[" + std::to_string(i) + "]"));
    }
    return out;
  } else {
    if (!node.IsScalar()) Fail(file, key, node, "expected " + TypeName<V>() + ", got " + Describe(node));
    const std::string text = node.Scalar();
    if constexpr (std::is_same_v<V, std::string>) {
      return text;
    } else if constexpr (std::is_same_v<V, bool>) {
      bool value = false;
      if (!YAML::convert<bool>::decode(node, value)) {
        Fail(file, key, node, "expected " + TypeName<V>() + ", got " + Describe(node));
      }
      return value;
    } else if constexpr (std::is_integral_v<V>) {
      long long value = 0;
      std::size_t used = 0;
      try {
        value = std::stoll(text, &used, 0);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) {
        Fail(file, key, node, "expected " + TypeName<V>() + ", got " + Describe(node));
      }
      if (value < static_cast<long long>(std::numeric_limits<V>::min()) ||
          (value > 0 && static_cast<unsigned long long>(value) > std::numeric_limits<V>::max())) {
        Fail(file, key, node, "expected " + TypeName<V>() + " that fits the type, got " + Describe(node));
      }
      return static_cast<V>(value);
    } else {
      static_assert(std::is_floating_point_v<V>, "unsupported config value type");
      double value = 0;
      std::size_t used = 0;
      try {
        value = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) {
        Fail(file, key, node, "expected " + TypeName<V>() + ", got " + Describe(node));
      }
      if (!std::isfinite(value)) Fail(file, key, node, "must be a finite number, got " + Describe(node));
      return static_cast<V>(value);
    }
  }
}

template <class V>
void EmitValue(YAML::Emitter& out, const V& value) {
  if constexpr (IsVector<V>::value) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& e : value) EmitValue(out, e);
    out << YAML::EndSeq;
  } else {
    out << value;
  }
}

template <class V>
std::string RangeText(const Range<V>& r) {
  std::ostringstream s;
  s << "[" << r.min << ", " << r.max << "]";
  return s.str();
}

}  // namespace detail

// A map's key as text. InputError unless it is a scalar (YAML also allows a list or a map as a key).
inline std::string KeyText(const YAML::Node& key, const std::string& file, const std::string& prefix) {
  if (!key.IsScalar()) detail::Fail(file, prefix, key, "expected a key, got " + detail::Describe(key));
  return key.Scalar();
}

// Reads one value of type V (bool, integer, floating point, string, or a std::vector of those) with the
// same checks and messages as a Schema field; for formats whose keys are not a Schema (e.g. map_server).
template <class V>
V ReadValue(const YAML::Node& node, const std::string& file, const std::string& key) {
  return detail::Convert<V>(node, file, key);
}

// The declared keys of one Options struct T.
template <class T>
class Schema {
 public:
  // A plain field: bool, integer, floating point, string, or a std::vector of those.
  template <class V>
  Schema& Field(const std::string& key, V T::*member, std::string doc) {
    AddEntry(
        key, std::move(doc),
        [member, key](T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          t.*member = detail::Convert<V>(n, file, detail::Join(prefix, key));
        },
        [member](YAML::Emitter& out, const T& t) { detail::EmitValue(out, t.*member); });
    return *this;
  }

  // A numeric field with inclusive bounds (for vectors, each element is checked).
  template <class V, class B>
  Schema& Field(const std::string& key, V T::*member, std::string doc, Range<B> range) {
    doc += " " + detail::RangeText(range);
    AddEntry(
        key, std::move(doc),
        [member, key, range](T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          const std::string full = detail::Join(prefix, key);
          V value = detail::Convert<V>(n, file, full);
          auto check = [&](B v, const YAML::Node& where, const std::string& where_key) {
            if (!(v >= range.min && v <= range.max)) {
              detail::Fail(file, where_key, where,
                           "out of range " + detail::RangeText(range) + ", got " + detail::Describe(where));
            }
          };
          if constexpr (detail::IsVector<V>::value) {
            for (std::size_t i = 0; i < value.size(); ++i) {
              check(static_cast<B>(value[i]), n[i], full + "[" + std::to_string(i) + "]");
            }
          } else {
            check(static_cast<B>(value), n, full);
          }
          t.*member = std::move(value);
        },
        [member](YAML::Emitter& out, const T& t) { detail::EmitValue(out, t.*member); });
    return *this;
  }

  // A string field restricted to a set of choices.
  Schema& Choice(const std::string& key, std::string T::*member, std::string doc, std::vector<std::string> choices) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
    doc += " (" + list + ")";
    AddEntry(
        key, std::move(doc),
        [member, key, choices, list](T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          const std::string full = detail::Join(prefix, key);
          std::string value = detail::Convert<std::string>(n, file, full);
          bool ok = false;
          for (const auto& c : choices) ok = ok || c == value;
          if (!ok) detail::Fail(file, full, n, "expected one of " + list + ", got " + detail::Describe(n));
          t.*member = std::move(value);
        },
        [member](YAML::Emitter& out, const T& t) { out << t.*member; });
    return *this;
  }

  // A nested section with its own schema.
  template <class S>
  Schema& Nested(const std::string& key, S T::*member, const Schema<S>& sub, std::string doc) {
    AddEntry(
        key, std::move(doc),
        [member, key, sub](T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          t.*member = sub.Load(n, file, t.*member, detail::Join(prefix, key), /*validate=*/false);
        },
        [member, sub](YAML::Emitter& out, const T& t) { sub.Emit(out, t.*member); },
        [member, key, sub](const T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          sub.Validate(t.*member, n && n.IsMap() ? n[key] : YAML::Node(), file, detail::Join(prefix, key));
        });
    return *this;
  }

  // A list of sections, each read with `sub` (e.g. the processes of a stack file).
  template <class S>
  Schema& ObjectList(const std::string& key, std::vector<S> T::*member, const Schema<S>& sub, std::string doc) {
    AddEntry(
        key, std::move(doc),
        [member, key, sub](T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          const std::string full = detail::Join(prefix, key);
          if (!n.IsSequence()) detail::Fail(file, full, n, "expected a list, got " + detail::Describe(n));
          std::vector<S> out;
          for (std::size_t i = 0; i < n.size(); ++i) {
            out.push_back(sub.Load(n[i], file, S{}, full + "[" + std::to_string(i) + "]", /*validate=*/false));
          }
          t.*member = std::move(out);
        },
        [member, sub](YAML::Emitter& out, const T& t) {
          out << YAML::BeginSeq;
          for (const auto& e : t.*member) sub.Emit(out, e);
          out << YAML::EndSeq;
        },
        [member, key, sub](const T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          const YAML::Node list = n && n.IsMap() ? n[key] : YAML::Node();
          const auto& items = t.*member;
          for (std::size_t i = 0; i < items.size(); ++i) {
            const YAML::Node item = list && list.IsSequence() && i < list.size() ? list[i] : YAML::Node();
            sub.Validate(items[i], item, file, detail::Join(prefix, key) + "[" + std::to_string(i) + "]");
          }
        });
    return *this;
  }

  // A map of string keys to string values (e.g. environment variables).
  Schema& StringMap(const std::string& key, std::map<std::string, std::string> T::*member, std::string doc) {
    AddEntry(
        key, std::move(doc),
        [member, key](T& t, const YAML::Node& n, const std::string& file, const std::string& prefix) {
          const std::string full = detail::Join(prefix, key);
          if (n.IsNull()) return;
          if (!n.IsMap()) detail::Fail(file, full, n, "expected a map, got " + detail::Describe(n));
          std::map<std::string, std::string> out;
          for (const auto& kv : n) {
            const std::string k = KeyText(kv.first, file, full);
            out[k] = detail::Convert<std::string>(kv.second, file, full + "." + k);
          }
          t.*member = std::move(out);
        },
        [member](YAML::Emitter& out, const T& t) {
          out << YAML::BeginMap;
          for (const auto& [k, v] : t.*member) out << YAML::Key << k << YAML::Value << v;
          out << YAML::EndMap;
        });
    return *this;
  }

  // A check across fields, run after every key was read.
  Schema& Check(std::function<std::optional<Violation>(const T&)> check) {
    checks_.push_back(std::move(check));
    return *this;
  }

  // Reads `node` (a map, or null for "all defaults") over `base`. `file` names the source in errors. With
  // `validate`, the cross-field checks (this schema's and its sections') run at the end.
  T Load(const YAML::Node& node, const std::string& file, T base = T{}, const std::string& prefix = "",
         bool validate = true) const {
    if (node && !node.IsNull()) {
      if (!node.IsMap()) {
        detail::Fail(file, prefix, node, "expected a map of keys, got " + detail::Describe(node));
      }
      for (const auto& kv : node) {
        const std::string key = KeyText(kv.first, file, prefix);
        auto it = index_.find(key);
        if (it == index_.end()) {
          detail::Fail(file, detail::Join(prefix, key), kv.first, "unknown key (known: " + KnownKeys() + ")");
        }
        entries_[it->second].load(base, kv.second, file, prefix);
      }
    }
    if (validate) Validate(base, node, file, prefix);
    return base;
  }

  // Runs the cross-field checks on a loaded value; `node` (may be null) only gives line numbers.
  void Validate(const T& value, const YAML::Node& node, const std::string& file, const std::string& prefix = "") const {
    for (const auto& e : entries_) {
      if (e.check) e.check(value, node, file, prefix);
    }
    for (const auto& check : checks_) {
      if (auto v = check(value)) {
        const YAML::Node where = (node && node.IsMap() && node[v->key]) ? node[v->key] : YAML::Node();
        detail::Fail(file, detail::Join(prefix, v->key), where, v->message);
      }
    }
  }

  // Reads a YAML file (empty path: defaults only), then applies "key=value" overrides on top; the
  // cross-field checks run once, on the result.
  T LoadFileWithOverrides(const std::string& path, const std::vector<std::string>& overrides, T base = T{}) const {
    YAML::Node file_node;
    if (!path.empty()) {
      file_node = LoadYamlFile(path);
      base = Load(file_node, path, base, "", /*validate=*/false);
    }
    for (const auto& assignment : overrides) {
      base = Load(ParseAssignment(assignment), "--set " + assignment, base, "", /*validate=*/false);
    }
    const std::string source = overrides.empty()
                                   ? (path.empty() ? std::string("defaults") : path)
                                   : (path.empty() ? std::string("--set overrides") : path + " with --set overrides");
    Validate(base, file_node, source);
    return base;
  }

  // Writes every key with its value and documentation, as a YAML map.
  void Emit(YAML::Emitter& out, const T& value) const {
    out << YAML::BeginMap;
    for (const auto& e : entries_) {
      out << YAML::Key << e.key << YAML::Value;
      e.emit(out, value);
      out << YAML::Comment(e.doc);
    }
    out << YAML::EndMap;
  }

  std::string Dump(const T& value) const {
    YAML::Emitter out;
    out.SetDoublePrecision(15);  // 0.05, not 0.050000000000000003
    out.SetFloatPrecision(7);
    Emit(out, value);
    return std::string(out.c_str()) + "\n";
  }

  std::vector<std::string> Keys() const {
    std::vector<std::string> keys;
    for (const auto& e : entries_) keys.push_back(e.key);
    return keys;
  }

 private:
  using Loader = std::function<void(T&, const YAML::Node&, const std::string&, const std::string&)>;
  using Emitter = std::function<void(YAML::Emitter&, const T&)>;
  using Checker = std::function<void(const T&, const YAML::Node&, const std::string&, const std::string&)>;
  struct Entry {
    std::string key;
    std::string doc;
    Loader load;
    Emitter emit;
    Checker check;  // sections: their own cross-field checks
  };

  void AddEntry(const std::string& key, std::string doc, Loader load, Emitter emit, Checker check = nullptr) {
    if (index_.count(key) != 0) throw std::logic_error("config key declared twice: " + key);
    index_[key] = entries_.size();
    entries_.push_back(Entry{key, std::move(doc), std::move(load), std::move(emit), std::move(check)});
  }

  std::string KnownKeys() const {
    std::string out;
    for (const auto& e : entries_) out += (out.empty() ? "" : ", ") + e.key;
    return out.empty() ? std::string("none") : out;
  }

  std::vector<Entry> entries_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::function<std::optional<Violation>(const T&)>> checks_;
};

}  // namespace ralc::common::config
