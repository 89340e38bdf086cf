#include "tlm/simulate.h"

#include <pthread.h>

#include <cstddef>

// The sanitizer's fiber interface, weak so that a build without it links and skips the calls
// (the same declarations as <sanitizer/common_interface_defs.h>, which a plain build may lack).
// NOLINTBEGIN(bugprone-reserved-identifier, readability-identifier-naming): the runtime's names.
extern "C" {
void __sanitizer_start_switch_fiber(void** fake_stack_save, const void* bottom, size_t size)
    __attribute__((weak));
void __sanitizer_finish_switch_fiber(void* fake_stack_save, const void** bottom_old,
                                     size_t* size_old) __attribute__((weak));
}
// NOLINTEND(bugprone-reserved-identifier, readability-identifier-naming)

namespace vp {

void restore_sanitizer_main_stack() {
  if (__sanitizer_start_switch_fiber == nullptr || __sanitizer_finish_switch_fiber == nullptr)
    return;
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0)
    return;
  void* bottom = nullptr;
  size_t size = 0;
  const bool known = pthread_attr_getstack(&attr, &bottom, &size) == 0;
  pthread_attr_destroy(&attr);
  if (!known || bottom == nullptr || size == 0)
    return;
  void* fake_stack = nullptr;
  __sanitizer_start_switch_fiber(&fake_stack, bottom, size);
  __sanitizer_finish_switch_fiber(fake_stack, nullptr, nullptr);
}

void simulate() {
  sc_core::sc_start();
  restore_sanitizer_main_stack();
}

void simulate(const sc_core::sc_time& duration) {
  sc_core::sc_start(duration);
  restore_sanitizer_main_stack();
}

} // namespace vp
