#pragma once
/// sc_start for the platform: runs the simulation, then repairs what SystemC's coroutine
/// switches leave wrong in an AddressSanitizer build.

#include <systemc>

namespace vp {

/// sc_core::sc_start(), then restore_sanitizer_main_stack().
void simulate();
/// sc_core::sc_start(duration), then restore_sanitizer_main_stack().
void simulate(const sc_core::sc_time& duration);

/// Tells AddressSanitizer, when it is present, the real bounds of the calling thread's stack.
///
/// SystemC 2.3.4 announces each coroutine switch to the sanitizer, but a switch back to the
/// main coroutine passes an empty stack (it never recorded where the main stack is). Every
/// later `throw` on the main stack then cannot unpoison the frames it unwinds ("ASan is
/// ignoring requested __asan_handle_no_return ... top: 0x000000000000"), and the next
/// uninstrumented code that reuses that stack (libfmt's buffers, for one) is reported as a
/// stack-buffer-overflow. Announcing a switch from this stack to itself, with bounds from
/// pthread_getattr_np, ends that. Without the sanitizer runtime this does nothing.
void restore_sanitizer_main_stack();

} // namespace vp
