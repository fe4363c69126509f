// SPDX-License-Identifier: GPL-2.0-or-later
// A stand-in for the few HAL/RTAPI functions a kinematics module imports (genhexkins:
// hal_init, hal_malloc, hal_pin_*_new[f], hal_ready, hal_exit, rtapi_print[_msg]), so a
// test program can dlopen a module and call it directly. Pins are plain zeroed storage,
// found again by name.
#pragma once
#include <string>

namespace fake_hal {
/// Address of the pin's value (hal_float_t*, hal_u32_t*, ... as the module created it), or
/// nullptr when no module created a pin of that name.
void* pin(const std::string& name);
template <typename T>
volatile T* pinAs(const std::string& name) {
  return static_cast<volatile T*>(pin(name));
}
/// Everything the modules printed through rtapi_print/rtapi_print_msg since the last call.
std::string takeMessages();
}  // namespace fake_hal
