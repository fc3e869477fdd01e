#pragma once
// Finding shipped assets without machine-specific paths. The assets folder is, in
// order: an explicit folder (a program's --assets), the TARSUS_ASSETS environment
// variable, then folders relative to the running executable and, when tarsus was loaded
// from a shared library (libtarsus_c.so, the Python module), relative to that library:
// ../../../assets (the source tree seen from build/<preset>/bin), ../share/tarsus/assets
// and the installed share/tarsus/assets seen from the library folder (an install),
// ../assets; then the assets of an install into the prefix tarsus was configured with
// (`cmake --install` without --prefix), and finally ./assets. A folder qualifies when it
// holds creatures/. A program linking an installed tarsus statically from elsewhere may
// pass the folder explicitly: find_package(tarsus) sets TARSUS_ASSETS_DIR, and
// `pkg-config --variable=assetsdir tarsus` prints it.

#include <string>

#include "tarsus/core/result.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"
#include "tarsus/scene/json_file.h"

namespace tarsus::scene {

/// The assets folder, or an error listing where it looked.
Result<std::string> findAssetsDir(const std::string& explicit_dir = {});

/// Is `ref` a file reference (ends in .json or holds a '/') rather than a name?
bool isFileReference(const std::string& ref);

/// assets_dir/creatures/NAME.json for a name; a file reference resolved against base_dir.
std::string creaturePath(const std::string& ref, const std::string& base_dir,
                         const std::string& assets_dir);
/// assets_dir/gaits/NAME.json for a name; a file reference resolved against base_dir.
std::string gaitPath(const std::string& ref, const std::string& base_dir,
                     const std::string& assets_dir);

/// Loads a creature by name or file. An unknown name says so and where it looked.
Result<loco::CreatureDesc> loadCreatureRef(const std::string& ref, const std::string& base_dir,
                                           const std::string& assets_dir,
                                           Warnings* warnings = nullptr);
/// Loads a gait by name or file.
Result<loco::GaitDesc> loadGaitRef(const std::string& ref, const std::string& base_dir,
                                   const std::string& assets_dir, Warnings* warnings = nullptr);

}  // namespace tarsus::scene
