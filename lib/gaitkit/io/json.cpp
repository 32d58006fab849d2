#include "gaitkit/io/json.h"

#include "gaitkit/io/text.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <algorithm>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include "gaitkit/io/schemas.h"

namespace gaitkit::io {

std::string_view schema_text(std::string_view name) {
  for (const auto& s : embedded_schemas())
    if (name == s.name) return s.text;
  throw std::out_of_range("unknown schema '" + std::string(name) + "'");
}

std::string source_name(const std::string& path) { return path == "-" ? "<stdin>" : path; }

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  // A directory opens as a stream and fails only on reading (libstdc++: "basic_filebuf::
  // underflow"): say what it is, naming the path.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    const int e = errno;
    throw InputError(path + ": cannot open file" + (e == ENOENT ? std::string() : std::string(": ") + std::strerror(e)));
  }
  std::string text;
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  const int e = errno;
  std::fclose(f);
  if (failed) throw InputError(path + ": cannot read file: " + std::strerror(e));
  return text;
}

std::string pointer_string(const Json::json_pointer& p) {
  std::string s = p.to_string();
  return s.empty() ? "/" : s;
}

void fail(const std::string& source, const Json::json_pointer& where, const std::string& message) {
  throw InputError(source + ": " + pointer_string(where) + ": " + message);
}

namespace {

// Walks every value; the first non-finite number is an error (nlohmann reads 1e999 as inf).
void check_finite(const Json& j, const Json::json_pointer& at, const std::string& source) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) fail(source, at, "number is not finite");
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) check_finite(*it, at / it.key(), source);
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) check_finite(j[i], at / i, source);
}

struct CompiledSchema {
  Json json;
  valijson::Schema schema;
};

const CompiledSchema& compiled(std::string_view name) {
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<CompiledSchema>, std::less<>> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(name);
  if (it != cache.end()) return *it->second;
  auto c = std::make_unique<CompiledSchema>();
  c->json = Json::parse(schema_text(name));
  valijson::SchemaParser parser;
  valijson::adapters::NlohmannJsonAdapter adapter(c->json);
  parser.populateSchema(adapter, c->schema);
  return *cache.emplace(std::string(name), std::move(c)).first->second;
}

// valijson contexts look like {"<root>", "[steps]", "[3]", "[yaw]"}.
std::vector<std::string> context_tokens(const std::vector<std::string>& ctx) {
  std::vector<std::string> out;
  for (const auto& c : ctx) {
    if (c == "<root>") continue;
    if (c.size() >= 2 && c.front() == '[' && c.back() == ']')
      out.push_back(c.substr(1, c.size() - 2));
    else
      out.push_back(c);
  }
  return out;
}

const Json* resolve_ref(const Json& root, const Json* node) {
  for (int guard = 0; node && node->is_object() && node->contains("$ref") && guard < 32; ++guard) {
    std::string ref = (*node)["$ref"].get<std::string>();
    if (ref.rfind("#", 0) != 0) return node;
    ref = ref.substr(1);
    Json::json_pointer p(ref);
    if (!root.contains(p)) return node;
    node = &root[p];
  }
  return node;
}

// The schema node describing the instance at `tokens` (following properties, items,
// additionalProperties and local $refs); nullptr when it cannot be determined.
const Json* schema_at(const Json& root, const std::vector<std::string>& tokens) {
  const Json* node = resolve_ref(root, &root);
  for (const auto& t : tokens) {
    if (!node || !node->is_object()) return nullptr;
    const Json* next = nullptr;
    if (node->contains("properties") && (*node)["properties"].contains(t))
      next = &(*node)["properties"][t];
    else if (node->contains("items") && !t.empty() && std::isdigit(static_cast<unsigned char>(t[0]))) {
      const Json& items = (*node)["items"];
      if (items.is_array()) {
        std::size_t i = std::stoul(t);
        next = i < items.size() ? &items[i] : nullptr;
      } else {
        next = &items;
      }
    } else if (node->contains("additionalProperties") && (*node)["additionalProperties"].is_object())
      next = &(*node)["additionalProperties"];
    node = resolve_ref(root, next);
  }
  return node;
}

std::string describe_type(const Json& t) {
  auto one = [](const std::string& s) { return s == "integer" ? std::string("integer") : s; };
  if (t.is_string()) return one(t.get<std::string>());
  std::string out;
  for (std::size_t i = 0; i < t.size(); ++i) out += (i ? " or " : "") + one(t[i].get<std::string>());
  return out;
}

// Edit distance with adjacent transpositions (optimal string alignment), for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// "unknown field" for `key` of an object described by schema node `object`: the nearest
// known key when it is close (a typo), else the known keys.
std::string unknown_field(const std::string& key, const Json* object) {
  std::vector<std::string> known;
  if (object && object->contains("properties"))
    for (auto it = (*object)["properties"].begin(); it != (*object)["properties"].end(); ++it) known.push_back(it.key());
  const bool own = object && object->contains("patternProperties") && (*object)["patternProperties"].contains("^x-");
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : known) {
    const std::size_t dist = edit_distance(key, k);
    if (dist < best_d) best = k, best_d = dist;
  }
  if (!best.empty() && best_d <= std::max<std::size_t>(2, std::min(key.size(), best.size()) / 3))
    return "unknown field; did you mean \"" + best + "\"?";
  std::string m = "unknown field";
  if (!known.empty()) {
    m += "; expected one of ";
    for (std::size_t i = 0; i < known.size(); ++i) m += (i ? ", \"" : "\"") + known[i] + "\"";
  }
  if (own) m += " (or a block of your own named \"x-...\")";
  return m;
}

// Turns valijson's description into a short "expected ..." message using the schema.
std::string friendly(const std::string& desc, const Json* node, const Json& instance) {
  auto starts = [&](const char* s) { return desc.rfind(s, 0) == 0; };
  if (starts("Value type not permitted") && node && node->contains("type"))
    return "expected " + describe_type((*node)["type"]);
  if (starts("Missing required property")) {
    auto a = desc.find('\''), b = desc.rfind('\'');
    return "missing required field \"" + desc.substr(a + 1, b - a - 1) + "\"";
  }
  if (starts("Expected number") && node) {
    std::string m = "expected a number";
    if (node->contains("exclusiveMinimum")) m += " > " + format_number((*node)["exclusiveMinimum"].get<double>());
    if (node->contains("minimum")) m += " >= " + format_number((*node)["minimum"].get<double>());
    if (node->contains("exclusiveMaximum")) m += " < " + format_number((*node)["exclusiveMaximum"].get<double>());
    if (node->contains("maximum")) m += " <= " + format_number((*node)["maximum"].get<double>());
    return m + ", got " + instance.dump();
  }
  if (starts("Failed to match against any enum") && node && node->contains("enum")) {
    std::string m = "expected one of ";
    const Json& e = (*node)["enum"];
    for (std::size_t i = 0; i < e.size(); ++i) m += (i ? ", " : "") + e[i].dump();
    return m + ", got " + instance.dump();
  }
  if (starts("Failed to match expected value set by 'const'") && node && node->contains("const"))
    return "expected " + (*node)["const"].dump() + ", got " + instance.dump();
  if (starts("Array should contain no fewer than") && node && node->contains("minItems"))
    return "expected at least " + (*node)["minItems"].dump() + " items, got " + std::to_string(instance.size());
  if ((starts("Array should contain no more than") || starts("Array contains more items")) && node &&
      node->contains("maxItems"))
    return "expected at most " + (*node)["maxItems"].dump() + " items, got " + std::to_string(instance.size());
  if (starts("Failed to validate against additional properties")) return "unknown field";
  if (starts("Failed to match regex")) return "does not match pattern " + (node && node->contains("pattern") ? (*node)["pattern"].dump() : std::string());
  std::string d = desc;
  if (!d.empty() && d.back() == '.') d.pop_back();
  if (!d.empty()) d[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(d[0])));
  return d;
}

}  // namespace

Document parse_document(std::string_view text, const std::string& source, std::string_view schema) {
  Document doc{source, {}};
  try {
    doc.root = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for 1e999
    std::string what = e.what();
    auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(source + ": malformed JSON: " + what);
  }
  check_finite(doc.root, Json::json_pointer(), source);
  if (schema.empty()) return doc;

  const CompiledSchema& cs = compiled(schema);
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(doc.root);
  if (validator.validate(cs.schema, target, &results)) return doc;

  // The most specific error is the one with the deepest context; among equals, the first.
  const valijson::ValidationResults::Error* best = nullptr;
  std::vector<std::string> best_tokens;
  valijson::ValidationResults::Error err;
  std::vector<valijson::ValidationResults::Error> all;
  while (results.popError(err)) all.push_back(err);
  for (const auto& e : all) {
    auto tokens = context_tokens(e.context);
    if (!best || tokens.size() > best_tokens.size()) {
      best = &e;
      best_tokens = tokens;
    }
  }
  Json::json_pointer where;
  for (const auto& t : best_tokens) where /= t;
  // An unknown field is reported at the field itself, with the nearest known one.
  const std::string& desc = best->description;
  if (desc.rfind("Object contains a property that could not be validated", 0) == 0 && desc.size() > 2 &&
      desc.find('\'') != std::string::npos) {
    const std::size_t b = desc.rfind('\''), a = desc.rfind('\'', b - 1);
    if (a != std::string::npos && a < b) {
      const std::string key = desc.substr(a + 1, b - a - 1);
      fail(source, where / key, unknown_field(key, schema_at(cs.json, best_tokens)));
    }
  }
  const Json& instance = doc.root.contains(where) ? doc.root[where] : doc.root;
  fail(source, where, friendly(desc, schema_at(cs.json, best_tokens), instance));
}

Document load_document(const std::string& path, std::string_view schema) {
  return parse_document(read_text(path), source_name(path), schema);
}

bool Node::has(const std::string& key) const { return json_->is_object() && json_->contains(key); }

Node Node::operator[](const std::string& key) const {
  if (!json_->is_object()) fail("expected object");
  auto it = json_->find(key);
  if (it == json_->end()) fail("missing required field \"" + key + "\"");
  return Node(source_, &*it, path_ / key);
}

Node Node::operator[](std::size_t index) const {
  if (!json_->is_array()) fail("expected array");
  if (index >= json_->size()) fail("expected at least " + std::to_string(index + 1) + " items");
  return Node(source_, &(*json_)[index], path_ / index);
}

std::size_t Node::size() const { return json_->size(); }

double Node::number() const {
  if (!json_->is_number()) fail("expected number");
  double v = json_->get<double>();
  if (!std::isfinite(v)) fail("number is not finite");
  return v;
}

double Node::number_or(const std::string& key, double fallback) const {
  return has(key) ? (*this)[key].number() : fallback;
}

std::string Node::string() const {
  if (!json_->is_string()) fail("expected string");
  return json_->get<std::string>();
}

bool Node::boolean() const {
  if (!json_->is_boolean()) fail("expected boolean");
  return json_->get<bool>();
}

}  // namespace gaitkit::io
