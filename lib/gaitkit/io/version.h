#pragma once
// The version of gaitkit the tools print with --version: the project version and, when
// built from a git checkout, the revision ("0.1.0 (git 12d5df4)"; "-dirty" when the
// checkout had uncommitted changes). Generated at build time by cmake/version.cmake.

namespace gaitkit::io {

const char* version_string();

}  // namespace gaitkit::io
