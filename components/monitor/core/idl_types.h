#pragma once

// The project's IDL, read at run time: a parser for the subset idl/*.idl uses (modules, structs, enums,
// the fixed-size integer and float types, boolean, octet, char, string, sequence<T>, fixed arrays) and a
// decoder of CDR payloads (XCDR1 as Fast DDS 2.x writes it: a 4-byte encapsulation header, each primitive
// aligned to its size from the end of that header) into JSON. `ralc topic echo` decodes with it whatever a
// raw reader received; MCAP recording takes its schemas from the same text. No generated code is needed,
// so a type added to idl/ is echoed without touching the tools.

#include <cstddef>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace ralc::monitor {

// A parse error, naming the file and line; or a payload that does not fit its type.
class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct IdlType {
  std::string name;                 // a primitive ("uint32", "string", ...) or a qualified struct/enum name
  bool sequence = false;            // sequence<name>
  std::uint32_t bound = 0;          // sequence<T, N> / string<N>: at most N (0: unbounded)
  std::vector<std::uint32_t> dims;  // fixed array dimensions of the member, outermost first
};

struct IdlField {
  std::string name;
  IdlType type;
};

struct IdlStruct {
  std::string name;  // qualified, e.g. ralc_msgs::Header
  std::string file;  // where it is defined
  std::vector<IdlField> fields;
};

struct IdlEnum {
  std::string name;
  std::string file;
  std::vector<std::string> values;
};

struct DecodeOptions {
  // Sequences longer than this are decoded but shown as "<sequence<T>: N elements>" (0: every element).
  std::size_t max_sequence = 0;
};

// What Garbage() makes: hostile but well-formed payloads.
struct GarbageOptions {
  std::size_t max_sequence = 64;    // a sequence's random length is at most this (a few are 0 or 1) ...
  std::size_t max_bytes = 1 << 20;  // ... and sequences stay empty once the payload has this many bytes
  double hostile_share = 0.3;       // the share of numbers drawn from the edge cases (NaN, inf, limits)
};

class IdlRegistry {
 public:
  // Adds the definitions of one IDL file. IdlError("file:line: ...") on what it cannot read, including a
  // reference to a type defined neither before nor in this file.
  void Parse(const std::string& file, const std::string& text);

  const IdlStruct* FindStruct(const std::string& qualified) const;
  const IdlEnum* FindEnum(const std::string& qualified) const;
  std::vector<std::string> StructNames() const;

  // Decodes a serialized payload (encapsulation header included) of struct `type`. IdlError when the
  // type is unknown, the header is not plain CDR, or the bytes end early.
  nlohmann::ordered_json Decode(const std::string& type, const unsigned char* data, std::size_t size,
                                const DecodeOptions& options = {}) const;

  // A payload of struct `type` (plain CDR, little-endian, encapsulation header included) that any reader
  // of the type deserializes, filled with hostile values: numbers random or from the edge cases (0, -1,
  // the type's limits, NaN, +-inf, 1e300), enums also past their last value, random sequence lengths,
  // strings of random bytes. For tests that throw bad data at subscribers (bad_data_test). IdlError for
  // an unknown type.
  std::string Garbage(const std::string& type, std::uint64_t seed, const GarbageOptions& options = {}) const;

 private:
  std::map<std::string, IdlStruct> structs_;
  std::map<std::string, IdlEnum> enums_;
};

// `json` narrowed to a dotted path of object keys and array indices ("header.stamp_ns", "nodes.0.pose");
// IdlError naming the first step that does not exist.
nlohmann::ordered_json SelectField(const nlohmann::ordered_json& json, const std::string& path);

}  // namespace ralc::monitor
