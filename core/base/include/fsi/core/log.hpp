#pragma once
// Log lines and the progress line, on stderr (part of fsi_base: standard library only, so
// that the coupling library can log without the rest of the core).

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace fsi::core {

// Progress line at most every `interval` seconds of wall time:
//   [fluid] t = 0.1234 s / 2 s (6.2 %), 412 steps/s, ETA 3 min 05 s
class Progress {
  public:
    Progress(std::string name, double t_end, bool quiet, double interval_seconds = 1.0);
    void update(double time, std::int64_t step);
    void finish(double time, std::int64_t step);

  private:
    std::string name_;
    double t_end_;
    bool quiet_;
    double interval_;
    std::chrono::steady_clock::time_point start_, last_, first_;
    std::int64_t last_step_ = 0;
    std::int64_t first_step_ = 0;
    double first_time_ = 0.0;
    bool started_ = false;
};

// Log lines on stderr, prefixed with the component: "[fluid] warning: ...".
void log_info(std::string_view component, std::string_view message);
void log_warning(std::string_view component, std::string_view message);
void log_error(std::string_view component, std::string_view message);

} // namespace fsi::core
