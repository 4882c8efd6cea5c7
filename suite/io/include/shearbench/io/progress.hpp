#pragma once
// Progress of a long run on a terminal: steps done, rate and time left, at most
// a few times a second, on standard error and only when it is a terminal (so
// logs and pipes stay clean).

#include <chrono>
#include <cstdint>
#include <string>

namespace shearbench {

class Progress {
 public:
  Progress(std::string label, std::uint64_t total_steps, bool enabled);
  void update(std::uint64_t steps_done);
  void finish();

  // True when standard error is a terminal.
  [[nodiscard]] static bool terminal();

 private:
  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace shearbench
