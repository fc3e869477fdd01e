#include "tarsus/core/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

namespace tarsus {

int64_t currentRssKb() {
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return -1;
    long long size = 0, resident = 0;
    const int n = std::fscanf(f, "%lld %lld", &size, &resident);
    std::fclose(f);
    const long page = sysconf(_SC_PAGESIZE);
    if (n != 2 || page <= 0) return -1;
    return int64_t(resident) * int64_t(page) / 1024;
}

int64_t peakRssKb() {
    rusage ru{};
    if (getrusage(RUSAGE_SELF, &ru) != 0) return -1;
    return int64_t(ru.ru_maxrss);  // KiB on Linux
}

}  // namespace tarsus
