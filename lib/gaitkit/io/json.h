#pragma once
// Reading JSON documents: parse, check every number is finite, validate against the
// embedded schema (valijson), and report the first problem as one line
//   "<source>: <JSON pointer>: <what was expected>".
// Field accessors below give the same messages for semantic checks done by the models.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "gaitkit/io/error.h"

namespace gaitkit::io {

using Json = nlohmann::json;

/// Reads a whole file, or standard input when path is "-". Throws InputError.
std::string read_text(const std::string& path);

/// Display name of a path for messages ("-" reads as "<stdin>").
std::string source_name(const std::string& path);

/// A JSON document together with where it came from, for error messages.
struct Document {
  std::string source;  ///< file name as given by the user (or "<stdin>")
  Json root;
};

/// Parses text, rejects non-finite numbers, validates against schema `schema`
/// (name in schemas/, e.g. "footsteps"). Empty schema name: no schema validation.
Document parse_document(std::string_view text, const std::string& source, std::string_view schema);

/// read_text + parse_document.
Document load_document(const std::string& path, std::string_view schema);

/// Throws InputError "<source>: <pointer>: <message>".
[[noreturn]] void fail(const std::string& source, const Json::json_pointer& where, const std::string& message);

/// Pointer rendered for messages ("/" for the root).
std::string pointer_string(const Json::json_pointer& p);

/// A read-only cursor over a document node that knows its own path, so semantic
/// errors found while building models name the offending field exactly.
class Node {
 public:
  Node(const Document& doc) : source_(&doc.source), json_(&doc.root) {}
  Node(const std::string* source, const Json* json, Json::json_pointer path)
      : source_(source), json_(json), path_(std::move(path)) {}

  bool has(const std::string& key) const;
  Node operator[](const std::string& key) const;  ///< throws when missing
  Node operator[](std::size_t index) const;       ///< throws when out of range
  std::size_t size() const;
  bool is_array() const { return json_->is_array(); }
  bool is_object() const { return json_->is_object(); }
  bool is_number() const { return json_->is_number(); }
  bool is_string() const { return json_->is_string(); }
  bool is_null() const { return json_->is_null(); }

  double number() const;
  double number_or(const std::string& key, double fallback) const;
  std::string string() const;
  bool boolean() const;
  const Json& json() const { return *json_; }
  const Json::json_pointer& path() const { return path_; }
  const std::string& source() const { return *source_; }

  [[noreturn]] void fail(const std::string& message) const { io::fail(*source_, path_, message); }

 private:
  const std::string* source_;
  const Json* json_;
  Json::json_pointer path_;
};

}  // namespace gaitkit::io
