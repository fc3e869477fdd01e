// The C API's error channel, version and asset lookup (tarsus/c/tarsus.h).

#include <cstdio>

#include "capi_internal.h"
#include "tarsus/scene/assets.h"

namespace tarsus::capi {
namespace {

// The last failure on each thread: a host calling from several threads reads its own.
thread_local std::string t_last_error;

}  // namespace

tarsus_status fail(tarsus_status status, const char* function,
                   const std::string& message) noexcept {
    try {
        t_last_error = std::string(function) + ": " + message;
    } catch (...) {
        // Out of memory while formatting: keep what can be kept without allocating.
        t_last_error.clear();
    }
    return status;
}

std::string formatFloat(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(v));
    return buf;
}

std::string formatVec(const float* v, int n) {
    std::string out = "(";
    for (int i = 0; i < n; ++i) out += (i ? ", " : "") + formatFloat(v[i]);
    return out + ")";
}

}  // namespace tarsus::capi

using namespace tarsus;
using capi::fail;

extern "C" {

const char* tarsus_status_name(tarsus_status status) {
    switch (status) {
        case TARSUS_OK: return "TARSUS_OK";
        case TARSUS_ERROR_NULL_ARGUMENT: return "TARSUS_ERROR_NULL_ARGUMENT";
        case TARSUS_ERROR_INVALID_ARGUMENT: return "TARSUS_ERROR_INVALID_ARGUMENT";
        case TARSUS_ERROR_BAD_FILE: return "TARSUS_ERROR_BAD_FILE";
        case TARSUS_ERROR_NOT_FOUND: return "TARSUS_ERROR_NOT_FOUND";
        case TARSUS_ERROR_UNKNOWN_ID: return "TARSUS_ERROR_UNKNOWN_ID";
        case TARSUS_ERROR_BUFFER_TOO_SMALL: return "TARSUS_ERROR_BUFFER_TOO_SMALL";
        case TARSUS_ERROR_OUT_OF_MEMORY: return "TARSUS_ERROR_OUT_OF_MEMORY";
        case TARSUS_ERROR_INTERNAL: return "TARSUS_ERROR_INTERNAL";
        default: return "TARSUS_ERROR_UNKNOWN_STATUS";
    }
}

const char* tarsus_last_error(void) { return capi::t_last_error.c_str(); }

const char* tarsus_version(void) { return TARSUS_VERSION_STRING; }

tarsus_status tarsus_assets_dir(char* buffer, size_t capacity, size_t* length) {
    constexpr const char* fn = "tarsus_assets_dir";
    return capi::guard(fn, [&]() -> tarsus_status {
        const auto dir = scene::findAssetsDir();
        if (!dir) return fail(TARSUS_ERROR_NOT_FOUND, fn, dir.error());
        if (length) *length = dir->size();
        if (buffer == nullptr || capacity < dir->size() + 1)
            return fail(TARSUS_ERROR_BUFFER_TOO_SMALL, fn,
                        "buffer: needs " + std::to_string(dir->size() + 1) + " bytes, got " +
                            std::to_string(buffer ? capacity : 0));
        std::memcpy(buffer, dir->c_str(), dir->size() + 1);
        return TARSUS_OK;
    });
}

}  // extern "C"
