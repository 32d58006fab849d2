#pragma once
// JSON Schemas of schemas/*.schema.json, compiled into the library (see
// cmake/embed_schemas.cmake) so installed tools need no data files.
#include <string>
#include <string_view>
#include <vector>

namespace gaitkit::io {

struct EmbeddedSchema {
  const char* name;  ///< file name without ".schema.json", e.g. "footsteps"
  const char* text;
};

const std::vector<EmbeddedSchema>& embedded_schemas();

/// Text of the named schema; throws std::out_of_range for an unknown name.
std::string_view schema_text(std::string_view name);

}  // namespace gaitkit::io
