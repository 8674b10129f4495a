#pragma once
// Progress on stderr for long runs: only on a terminal, throttled, cleared at the end.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>

#include "featurelines/cancel.h"

namespace fl::app {

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void operator()(std::string_view stage, double fraction) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::string(stage) == last_stage_ && fraction < 1.0 && now - last_ < std::chrono::milliseconds(100))
      return;
    last_ = now;
    last_stage_ = stage;
    std::fprintf(stderr, "\r\033[Kfeaturelines: %.*s %3.0f%%", int(stage.size()), stage.data(),
                 100.0 * fraction);
    std::fflush(stderr);
    shown_ = true;
  }
  void done() {
    if (enabled_ && shown_) std::fprintf(stderr, "\r\033[K");
  }
  ~Progress() { done(); }
  ProgressFn callback() {
    return [this](std::string_view s, double f) { (*this)(s, f); };
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::string last_stage_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace fl::app
