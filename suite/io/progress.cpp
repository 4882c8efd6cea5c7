#include <shearbench/io/progress.hpp>

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace shearbench {

Progress::Progress(std::string label, std::uint64_t total_steps, bool enabled)
    : label_(std::move(label)),
      total_(total_steps),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

bool Progress::terminal() { return isatty(STDERR_FILENO) == 1; }

void Progress::update(std::uint64_t steps_done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_print_ < std::chrono::milliseconds(250) && steps_done < total_) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(steps_done) / elapsed : 0.0;
  const double left = rate > 0.0 ? static_cast<double>(total_ - steps_done) / rate : 0.0;
  fmt::print(stderr, "\r{}: step {}/{} ({:.0f}%), {:.3g} steps/s, {:.0f} s left   ", label_, steps_done, total_,
             100.0 * static_cast<double>(steps_done) / static_cast<double>(total_), rate, left);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_) return;
  update(total_);
  fmt::print(stderr, "\n");
}

}  // namespace shearbench
