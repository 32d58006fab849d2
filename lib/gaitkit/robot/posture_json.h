#pragma once
// The posture document gaitkit.posture/1 (schemas/posture.schema.json).
#include <string>

#include "gaitkit/io/json.h"
#include "gaitkit/robot/posture.h"

namespace gaitkit::robot {

/// A validated posture document as a Posture (source = the document's source).
Posture posture_from_document(const io::Document& doc);
/// Reads FILE or "-".
Posture load_posture(const std::string& path);
/// The document of a posture.
io::Json posture_to_json(const Posture& p);

}  // namespace gaitkit::robot
