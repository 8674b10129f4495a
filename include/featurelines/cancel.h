#pragma once
//! \file cancel.h
//! \brief Cooperative cancellation (Ctrl-C) and progress reporting for long runs.
#include <functional>
#include <string_view>

namespace fl {

//! Async-signal-safe: only sets a flag. Stages poll it and throw Cancelled.
void request_cancel() noexcept;
bool cancel_requested() noexcept;
void reset_cancel() noexcept;
//! Throws Cancelled if a cancel was requested.
void throw_if_cancelled();

//! Progress callback: stage name and fraction in [0, 1]. Called from the calling thread only.
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

}  // namespace fl
