#pragma once
// Loading what the demo shows: scenes, terrain meshes and creature species.

#include <string>

#include "demo_app.h"

namespace tarsus::demo {

/// A creature (name or file) with its gait: `gait_ref` (name or file) or, when empty,
/// the creature's default gait. Names resolve in `assets_dir`, files against the
/// working folder.
Result<Species> loadSpeciesFiles(const std::string& creature_ref, const std::string& assets_dir,
                                 const std::string& gait_ref);

}  // namespace tarsus::demo
