#pragma once
// Solid guard (FluidParameters::guard_solid): after a step, a fluid particle whose centre lies
// inside the solid -- where the solid volume fraction c(x) of the external ghosts exceeds 1/2
// -- is put back out across the surface c = 1/2, and the momentum it loses goes to the
// ghosts it was inside as an impulse (so the window forces still balance the fluid's momentum
// change exactly). A net: every event is counted and reported.

#include "fsi/core/kernel.hpp"
#include "fsi/core/types.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace fsi::fluid {

using core::Index;
using core::Vec;

struct FluidParticles;
struct GhostSet;
class NeighbourCache;

// Solid volume fraction at a point from the external ghosts (the solid's particles) around it:
//   c(x) = sum_s V_s W(|x - x_s|),  grad c = sum_s V_s W'(r) (x - x_s) / r          [1, 1/m]
// W the Gaussian kernel (2-17) with h = 1.2 dx_s (dx_s = V_s^(1/d), the solid's spacing), so
// c -> 1 deep in a body, 0 away from it, and c = 1/2 on a flat face half a spacing outside its
// last row of particles: {c > 1/2} is the solid, a smoothed union of its particles' cells.
// Also the fraction-weighted solid velocity sum_s V_s W v_s (divide by c).
struct SolidFraction {
    double fraction = 0.0;
    Vec gradient = Vec::Zero();
    Vec velocity_sum = Vec::Zero();
};
inline void add_solid_particle(SolidFraction& c, const core::GaussianKernel& kernel, const Vec& x,
                               const Vec& solid_position, double solid_volume,
                               const Vec& solid_velocity) {
    const Vec d = x - solid_position;
    const double r = d.norm();
    const double w = kernel.value(r);
    if (w <= 0.0) {
        return;
    }
    c.fraction += solid_volume * w;
    c.velocity_sum += (solid_volume * w) * solid_velocity;
    if (r > 0.0) {
        c.gradient += (solid_volume * kernel.derivative(r) / r) * d;
    }
}

// Correction of a fluid particle found inside the solid (c > 1/2), the solid analogue of the
// tank's wall guard. n = -grad c / |grad c| is the outward normal; the particle is mirrored
// across the surface c = 1/2 to first order, x' = x + (2 (c - 1/2) / |grad c| + dx_s / 20) n
// (the depth counted at most half a solid spacing, so a particle is never thrown across a
// thin structure; the clearance dx_s / 20 keeps it outside the surface by more than the
// ghosts' kinematic extrapolation error inside a coupling window, microns), and the normal
// component of its velocity relative to the solid's v_s (= velocity_sum / c) is removed if it
// points inwards: v' = v - min((v - v_s) . n, 0) n (an inelastic stop, as at the tank walls).
struct SolidGuardCorrection {
    Vec position = Vec::Zero();
    Vec velocity = Vec::Zero();
    Vec normal = Vec::Zero();
};
inline SolidGuardCorrection solid_guard_correction(const Vec& x, const Vec& v,
                                                   const SolidFraction& c, double solid_spacing) {
    SolidGuardCorrection out{x, v, Vec::Zero()};
    const double slope = c.gradient.norm();
    if (!(c.fraction > 0.5) || !(slope > 0.0)) {
        return out;
    }
    out.normal = -c.gradient / slope;
    const double depth = std::min((c.fraction - 0.5) / slope, 0.5 * solid_spacing);
    out.position = x + (2.0 * depth + 0.05 * solid_spacing) * out.normal;
    const Vec solid_velocity = c.velocity_sum / c.fraction;
    const double approach = (v - solid_velocity).dot(out.normal);
    if (approach < 0.0) {
        out.velocity = v - approach * out.normal;
    }
    return out;
}

class SolidGuard {
  public:
    // The guard's kernel from the external ghosts' mean spacing dx_s (h = 1.2 dx_s) and the
    // per-particle and per-ghost scratch; called whenever the ghost set changes.
    void configure(const GhostSet& ghosts, Index fluid_count);
    // The per-particle scratch for another fluid count (particles removed or restored).
    void resize_fluid(Index fluid_count);
    // Puts back the fluid particles found inside the solid at time t (ghost positions at t).
    // Their candidate ghosts are the external ghosts of their row in the corrector's list.
    void apply(FluidParticles& particles, const GhostSet& ghosts, const NeighbourCache& points,
               bool parallel);
    // Impulse per ghost of the corrections of this step [N s/m]: added to the ghosts'
    // impulses when the step succeeds, dropped when it fails.
    std::vector<Vec>& impulses() { return impulse_; }
    double spacing() const { return spacing_; }

    std::int64_t events = 0; // particles put back since the start
    double max_depth = 0.0;  // deepest penetration corrected [m] (first-order estimate)

  private:
    double spacing_ = 0.0;                         // dx_s = mean external ghost volume^(1/d)
    core::GaussianKernel kernel_{1.0};             // h = 1.2 dx_s
    std::vector<SolidGuardCorrection> correction_; // per fluid particle (this step)
    std::vector<std::uint8_t> hit_;
    std::vector<Vec> impulse_; // per ghost
};

} // namespace fsi::fluid
