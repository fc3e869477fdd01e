#include "tarsus/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace tarsus {

Status writeFileAtomic(const std::string& path, std::string_view contents) {
    if (path.empty()) return Error{"(empty path): cannot save to an empty file name"};
    std::string tmp = path + ".tmp-XXXXXX";
    const int fd = ::mkstemp(tmp.data());
    if (fd < 0) return Error{path + ": cannot create a temporary file: " + std::strerror(errno)};
    // mkstemp creates 0600; give saved files the usual permissions.
    ::fchmod(fd, 0644);
    size_t done = 0;
    while (done < contents.size()) {
        const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            const std::string why = std::strerror(errno);
            ::close(fd);
            ::unlink(tmp.c_str());
            return Error{path + ": write failed: " + why};
        }
        done += size_t(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        const std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        return Error{path + ": flush failed: " + why};
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        return Error{path + ": rename failed: " + why};
    }
    return {};
}

Result<std::string> readFile(const std::string& path, size_t max_bytes) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return Error{path + ": cannot open: " + std::strerror(errno)};
    struct stat st {};
    if (::fstat(::fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        std::fclose(f);
        return Error{path + ": is a directory, expected a file"};
    }
    std::string out;
    char buf[1 << 16];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
        if (out.size() + n > max_bytes) {
            std::fclose(f);
            return Error{path + ": file too large (over " + std::to_string(max_bytes) + " bytes)"};
        }
        out.append(buf, n);
    }
    const bool err = std::ferror(f) != 0;
    std::fclose(f);
    if (err) return Error{path + ": read error"};
    return out;
}

}  // namespace tarsus
