#pragma once
// FNV-1a 64-bit hashing of raw bytes, for pose hashes and determinism tests.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace tarsus {

class Hasher {
public:
    void bytes(const void* data, size_t size) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < size; ++i) {
            h_ ^= p[i];
            h_ *= 0x100000001B3ull;
        }
    }
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>, "hash only plain data");
        bytes(&v, sizeof(T));
    }
    uint64_t digest() const { return h_; }
    /// 16 lowercase hex digits.
    std::string hex() const;

private:
    uint64_t h_ = 0xCBF29CE484222325ull;
};

inline std::string Hasher::hex() const {
    static const char* kDigits = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 0; i < 16; ++i) s[15 - i] = kDigits[(h_ >> (4 * i)) & 0xF];
    return s;
}

}  // namespace tarsus
