#include "tarsus/scene/assets.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"

namespace tarsus::scene {
namespace fs = std::filesystem;

namespace {

bool qualifies(const fs::path& dir) {
    std::error_code ec;
    return fs::is_directory(dir / "creatures", ec);
}

fs::path executableDir() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe.parent_path();
}

// The folder of the file this code was loaded from: the executable when tarsus is
// linked statically, the shared library otherwise (libtarsus_c.so, the Python module).
const char kModuleAnchor = 0;
fs::path moduleDir() {
    Dl_info info{};
    if (dladdr(&kModuleAnchor, &info) == 0 || info.dli_fname == nullptr || !*info.dli_fname)
        return {};
    std::error_code ec;
    const fs::path file = fs::canonical(info.dli_fname, ec);
    return ec ? fs::path() : file.parent_path();
}

// Candidates relative to the folder a program or library was loaded from.
void addRelativeCandidates(const fs::path& dir, std::vector<fs::path>& out) {
    out.push_back(dir / "../../../assets");  // the source tree, from build/<preset>/bin
    out.push_back(dir / "../share/tarsus/assets");
    // From an installed library's folder (LIBDIR may be lib/x86_64-linux-gnu).
    out.push_back(dir / TARSUS_LIBDIR_TO_ASSETS);
    out.push_back(dir / "../assets");
}

}  // namespace

Result<std::string> findAssetsDir(const std::string& explicit_dir) {
    if (!explicit_dir.empty()) {
        if (qualifies(explicit_dir)) return fs::path(explicit_dir).lexically_normal().string();
        return Error{explicit_dir + ": not an assets folder (expected a creatures/ folder in it)"};
    }
    if (const char* env = std::getenv("TARSUS_ASSETS"); env && *env) {
        if (qualifies(env)) return fs::path(env).lexically_normal().string();
        return Error{std::string("TARSUS_ASSETS=") + env +
                     ": not an assets folder (expected a creatures/ folder in it)"};
    }
    std::vector<fs::path> candidates;
    const fs::path exe = executableDir();
    if (!exe.empty()) addRelativeCandidates(exe, candidates);
    if (const fs::path module = moduleDir(); !module.empty() && module != exe)
        addRelativeCandidates(module, candidates);
    // Where `cmake --install` puts them for the prefix this library was configured with.
    candidates.push_back(TARSUS_INSTALLED_ASSETS_DIR);
    candidates.push_back("assets");
    std::string looked;
    for (const fs::path& c : candidates) {
        if (qualifies(c)) return c.lexically_normal().string();
        looked += (looked.empty() ? "" : ", ") + c.lexically_normal().string();
    }
    return Error{"no assets folder found (looked in " + looked +
                 "); pass --assets DIR or set TARSUS_ASSETS"};
}

bool isFileReference(const std::string& ref) {
    return ref.find('/') != std::string::npos ||
           (ref.size() >= 5 && ref.compare(ref.size() - 5, 5, ".json") == 0);
}

std::string creaturePath(const std::string& ref, const std::string& base_dir,
                         const std::string& assets_dir) {
    if (isFileReference(ref)) return resolvePath(base_dir, ref);
    return (fs::path(assets_dir) / "creatures" / (ref + ".json")).string();
}

std::string gaitPath(const std::string& ref, const std::string& base_dir,
                     const std::string& assets_dir) {
    if (isFileReference(ref)) return resolvePath(base_dir, ref);
    return (fs::path(assets_dir) / "gaits" / (ref + ".json")).string();
}

namespace {

// Names known in a folder of the assets, for "unknown creature" messages.
std::string namesIn(const fs::path& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".json") names.push_back(it->path().stem().string());
    std::sort(names.begin(), names.end());
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out.empty() ? "none" : out;
}

template <class Load>
auto loadRef(const std::string& what, const std::string& folder, const std::string& ref,
             const std::string& path, const std::string& assets_dir, Load load)
    -> decltype(load(path)) {
    if (ref.empty()) return Error{"(empty " + what + " name)"};
    std::error_code ec;
    if (!isFileReference(ref) && !fs::exists(path, ec))
        return Error{"unknown " + what + " \"" + ref + "\": no " + path +
                     " (known: " + namesIn(fs::path(assets_dir) / folder) + ")"};
    return load(path);
}

}  // namespace

Result<loco::CreatureDesc> loadCreatureRef(const std::string& ref, const std::string& base_dir,
                                           const std::string& assets_dir, Warnings* warnings) {
    const std::string path = creaturePath(ref, base_dir, assets_dir);
    return loadRef("creature", "creatures", ref, path, assets_dir,
                   [&](const std::string& p) { return loadCreature(p, warnings); });
}

Result<loco::GaitDesc> loadGaitRef(const std::string& ref, const std::string& base_dir,
                                   const std::string& assets_dir, Warnings* warnings) {
    const std::string path = gaitPath(ref, base_dir, assets_dir);
    return loadRef("gait", "gaits", ref, path, assets_dir,
                   [&](const std::string& p) { return loadGait(p, warnings); });
}

}  // namespace tarsus::scene
