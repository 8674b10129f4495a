#include "featurelines/cancel.h"

#include <atomic>

#include "featurelines/errors.h"

namespace fl {
namespace {
// A lock-free atomic flag is async-signal-safe to set from a SIGINT handler.
std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free);
}  // namespace

void request_cancel() noexcept { g_cancel.store(true, std::memory_order_relaxed); }
bool cancel_requested() noexcept { return g_cancel.load(std::memory_order_relaxed); }
void reset_cancel() noexcept { g_cancel.store(false, std::memory_order_relaxed); }
void throw_if_cancelled() {
  if (cancel_requested()) throw Cancelled();
}

}  // namespace fl
