// SPDX-License-Identifier: GPL-2.0-or-later
#include "fake_hal.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace {
std::map<std::string, void*>& pins() {
  static std::map<std::string, void*> p;
  return p;
}
std::string& messages() {
  static std::string m;
  return m;
}
int g_next_comp = 1;

int newPin(const std::string& name, void** data_ptr_addr) {
  void* storage = std::calloc(1, 16);
  if (storage == nullptr) return -1;
  pins()[name] = storage;  // a reloaded module re-creates its pins; the old storage leaks (test only)
  *data_ptr_addr = storage;
  return 0;
}

std::string format(const char* fmt, va_list ap) {
  char buffer[2048];
  std::vsnprintf(buffer, sizeof buffer, fmt, ap);
  return buffer;
}
}  // namespace

namespace fake_hal {
void* pin(const std::string& name) {
  const auto it = pins().find(name);
  return it == pins().end() ? nullptr : it->second;
}
std::string takeMessages() {
  std::string m;
  m.swap(messages());
  return m;
}
}  // namespace fake_hal

// The C ABI of hal.h / rtapi.h (LinuxCNC 2.9): pointers to pin storage are returned through
// `void**`-compatible out-parameters; the enum arguments are ints.
extern "C" {
int hal_init(const char*) { return g_next_comp++; }
int hal_ready(int) { return 0; }
int hal_exit(int) { return 0; }
void* hal_malloc(long size) { return std::calloc(1, static_cast<std::size_t>(size)); }

#define FAKE_HAL_NEWF(type)                                                         \
  int hal_pin_##type##_newf(int, void** data_ptr_addr, int, const char* fmt, ...) { \
    va_list ap;                                                                     \
    va_start(ap, fmt);                                                              \
    const std::string name = format(fmt, ap);                                       \
    va_end(ap);                                                                     \
    return newPin(name, data_ptr_addr);                                             \
  }                                                                                 \
  int hal_pin_##type##_new(const char* name, int, void** data_ptr_addr, int) { return newPin(name, data_ptr_addr); }
FAKE_HAL_NEWF(bit)
FAKE_HAL_NEWF(float)
FAKE_HAL_NEWF(u32)
FAKE_HAL_NEWF(s32)
#undef FAKE_HAL_NEWF

void rtapi_print(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  messages() += format(fmt, ap);
  va_end(ap);
}
void rtapi_print_msg(int, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  messages() += format(fmt, ap);
  va_end(ap);
}
}
