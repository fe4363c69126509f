#pragma once
// Whether this test binary runs under AddressSanitizer: GCC defines __SANITIZE_ADDRESS__, clang
// (the sanitizer tree of scripts/run-tests.sh, cmake/clang-sanitize.cmake) only answers
// __has_feature(address_sanitizer). Tests that are slow under the sanitizer run the same
// checks on shorter records there.
namespace hexapose::test {
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif
}  // namespace hexapose::test
