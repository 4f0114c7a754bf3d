#pragma once
// The interface residual of the explicit schemes and the amplification check built on it
// (docs/coupling.md, "Interface-residual check").
//
// In window n the fluid moves its ghost particles along a kinematic prediction of the solid
// from its state at t_{n-1} (x_{n-1} + v_{n-1} tau + a_{n-1} tau^2 / 2, both schemes); the
// solid then returns where it really went, x_n. Per particle the difference is the residual a
// partitioned scheme leaves at the interface (an implicit scheme iterates it to zero):
//
//   r_n,i = (x_n,i - x_{n-1},i) - (v_{n-1},i dt + a_{n-1},i dt^2 / 2)   [m]
//
// For a smooth motion it is O(dt^3). The added-mass instability of staggered explicit
// coupling (Causin, Gerbeau & Nobile 2005) is an interface error that the next window returns
// amplified and with the opposite sign, r_n = -lambda r_{n-1} with lambda = m_added / m_solid:
// a geometric growth at the window frequency. The check estimates lambda from the data: over
// windows in which the residual flips direction (cos(r_n, r_{n-1}) < -kAlternationCosine),
// the geometric mean of |r_n| / |r_{n-1}| over the last N such consecutive windows. A mean
// above the limit (> 1: growing) sustained over N windows is the instability's signature.

#include "fsi/coupling/messages.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace fsi::coupler {

// A window counts as alternating when its residual points against the previous one by more
// than 60 degrees (cos < -0.5); noise has no preferred direction, the added-mass mode flips.
inline constexpr double kAlternationCosine = 0.5;

// The interface residual of one window, from the solid state at its start (x, v, a) and its
// end (x_end), window length dt: r_i = (x_end,i - x_i) - (v_i dt + a_i dt^2 / 2) [m], written
// to `r` (same size as the inputs).
void prediction_residual(std::span<const core::Vec> x, std::span<const core::Vec> v,
                         std::span<const core::Vec> a, std::span<const core::Vec> x_end, double dt,
                         std::span<core::Vec> r);

// || r ||_2 over the particles [m].
double residual_norm(std::span<const core::Vec> r);

// cos of the angle between two residual fields (sum_i r_i . s_i / (|r| |s|)); 0 if either is
// zero.
double residual_cosine(std::span<const core::Vec> r, std::span<const core::Vec> s);

// The amplification factor of an alternating interface error, from the per-window series of
// the residual norm |r_n| and cos(r_n, r_{n-1}): the geometric mean of |r_n| / |r_{n-1}| over
// the last `windows` consecutive alternating windows. Holds a ring buffer allocated at
// construction; push() does not allocate.
class AmplificationEstimate {
  public:
    explicit AmplificationEstimate(std::int64_t windows);
    // Window n: residual norm |r_n| [m] and cos(r_n, r_{n-1}) (any value for n = 1).
    void push(double norm, double cosine);
    // Geometric mean of |r_k| / |r_{k-1}| over the last `windows` windows if they were all
    // alternating, else NaN (no sustained alternation).
    [[nodiscard]] double factor() const;
    [[nodiscard]] std::int64_t streak() const { return streak_; } // consecutive alternating
    [[nodiscard]] std::int64_t windows() const { return static_cast<std::int64_t>(log_.size()); }

    // Checkpoint and restart: archive(name, member) for every member (core checkpoint file).
    template <class Archive> void archive(Archive& a) {
        a("residual.estimate.log", log_);
        a("residual.estimate.streak", streak_);
        a("residual.estimate.pushed", pushed_);
        a("residual.estimate.previous", previous_);
    }

  private:
    std::vector<double> log_; // ring of log(|r_k| / |r_{k-1}|)
    std::int64_t streak_ = 0;
    std::int64_t pushed_ = 0;
    double previous_ = 0.0; // |r_{n-1}|
};

// The coupler's monitor: the residual field of each window and the amplification estimate.
// Allocates in start() only.
class InterfaceResidualMonitor {
  public:
    explicit InterfaceResidualMonitor(std::int64_t windows) : estimate_(windows) {}

    // Solid state at t_begin (window 0).
    void start(const coupling::InterfaceData& solid);
    // Solid state at the end of window n (length dt).
    void end_window(const coupling::InterfaceData& solid, double dt);

    [[nodiscard]] double residual() const { return norm_; }                   // |r_n| [m]
    [[nodiscard]] double step() const { return step_; }                       // |x_n - x_{n-1}| [m]
    [[nodiscard]] double cosine() const { return cosine_; }                   // cos(r_n, r_{n-1})
    [[nodiscard]] double amplification() const { return estimate_.factor(); } // NaN: none
    [[nodiscard]] const AmplificationEstimate& estimate() const { return estimate_; }

    // Checkpoint and restart: archive(name, member) for every member (core checkpoint file).
    template <class Archive> void archive(Archive& a) {
        estimate_.archive(a);
        a("residual.norm", norm_);
        a("residual.step", step_);
        a("residual.cosine", cosine_);
        a("residual.x", x_);
        a("residual.v", v_);
        a("residual.a", a_);
        a("residual.r", r_);
        a("residual.r_prev", r_prev_);
    }

  private:
    AmplificationEstimate estimate_;
    double norm_ = 0.0;
    double step_ = 0.0;
    double cosine_ = 0.0;
    std::vector<core::Vec> x_; // solid state at the window start
    std::vector<core::Vec> v_;
    std::vector<core::Vec> a_;
    std::vector<core::Vec> r_;      // r_n
    std::vector<core::Vec> r_prev_; // r_{n-1}
};

} // namespace fsi::coupler
