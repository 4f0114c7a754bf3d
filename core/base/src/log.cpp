// Log lines and the progress line on stderr (fsi_base: standard library only).

#include "fsi/core/log.hpp"

#include <cmath>
#include <cstdio>
#include <mutex>

namespace fsi::core {

namespace {

// One mutex for every line written to stderr, so lines of several threads never interleave.
std::mutex& stderr_mutex() {
    static std::mutex mutex;
    return mutex;
}

void write_stderr_line(const std::string& line) {
    const std::lock_guard<std::mutex> lock(stderr_mutex());
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fputc('\n', stderr);
    std::fflush(stderr);
}

void log_line(std::string_view component, std::string_view level, std::string_view message) {
    std::string line;
    line.reserve(component.size() + level.size() + message.size() + 8);
    line += '[';
    line += component;
    line += "] ";
    line += level;
    line += message;
    write_stderr_line(line);
}

std::string format_number(const char* format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), format, value);
    return buffer;
}

// "42 s", "3 min 05 s", "2 h 07 min".
std::string format_duration(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0.0) {
        return "?";
    }
    const auto total = static_cast<long long>(std::llround(seconds));
    char buffer[64];
    if (total < 60) {
        std::snprintf(buffer, sizeof(buffer), "%lld s", total);
    } else if (total < 3600) {
        std::snprintf(buffer, sizeof(buffer), "%lld min %02lld s", total / 60, total % 60);
    } else {
        std::snprintf(buffer, sizeof(buffer), "%lld h %02lld min", total / 3600,
                      (total % 3600) / 60);
    }
    return buffer;
}

} // namespace

Progress::Progress(std::string name, double t_end, bool quiet, double interval_seconds)
    : name_(std::move(name)), t_end_(t_end), quiet_(quiet), interval_(interval_seconds),
      start_(std::chrono::steady_clock::now()), last_(start_), first_(start_) {}

void Progress::update(double time, std::int64_t step) {
    const auto now = std::chrono::steady_clock::now();
    if (!started_) {
        // The first call fixes the origin of the rates (a restarted run may begin at t > 0).
        started_ = true;
        first_time_ = time;
        first_step_ = step;
        last_step_ = step;
        first_ = now;
        last_ = now;
        return;
    }
    if (quiet_) {
        return;
    }
    const double since_last = std::chrono::duration<double>(now - last_).count();
    if (since_last < interval_) {
        return;
    }
    const double elapsed = std::chrono::duration<double>(now - first_).count();
    const double steps_per_second =
        since_last > 0.0 ? static_cast<double>(step - last_step_) / since_last : 0.0;
    const double simulated = time - first_time_;
    const double eta = simulated > 0.0 ? (t_end_ - time) * elapsed / simulated : std::nan("");
    const double percent = t_end_ > 0.0 ? 100.0 * time / t_end_ : 0.0;

    std::string line = "[" + name_ + "] t = " + format_number("%.4g", time) + " s / " +
                       format_number("%.4g", t_end_) + " s (" + format_number("%.1f", percent) +
                       " %), " + format_number("%.0f", steps_per_second) + " steps/s, ETA " +
                       format_duration(eta);
    write_stderr_line(line);
    last_ = now;
    last_step_ = step;
}

void Progress::finish(double time, std::int64_t step) {
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - start_).count();
    const std::int64_t steps = started_ ? step - first_step_ : step;
    const double rate = wall > 0.0 ? static_cast<double>(steps) / wall : 0.0;
    write_stderr_line("[" + name_ + "] finished at t = " + format_number("%.6g", time) +
                      " s: " + std::to_string(steps) + " steps in " + format_number("%.3g", wall) +
                      " s wall (" + format_number("%.0f", rate) + " steps/s)");
}

void log_info(std::string_view component, std::string_view message) {
    log_line(component, "", message);
}

void log_warning(std::string_view component, std::string_view message) {
    log_line(component, "warning: ", message);
}

void log_error(std::string_view component, std::string_view message) {
    log_line(component, "error: ", message);
}

} // namespace fsi::core
