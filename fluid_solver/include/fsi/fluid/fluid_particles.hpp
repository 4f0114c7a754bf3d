#pragma once
// The fluid particles' state as structure-of-arrays, and the passes that act on it alone: the
// equation of state, the periodic wrap, the spatial sort, the checks that stop a run.
//
// Storage order is not identity: the spatial sort permutes every array together, and id[i] is
// the persistent id (the index in FluidInit) of the particle stored at i.

#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fsi::fluid {

struct FluidParticles {
    // State that outlives a step.
    std::vector<Vec> x, v, dvdt;
    std::vector<double> rho, p, m, drhodt;
    std::vector<Mat> tau; // viscous stress 2 mu eps_dot
    std::vector<ParticleId> id;
    // The state at the start of the step (restored when a step fails; scratch otherwise).
    std::vector<Vec> x_start, v_start;
    std::vector<double> rho_start;
    // Kernel fill of the last evaluation (free_surface.hpp), computed for Tension::free_surface
    // only; scratch, rebuilt by every evaluation (empty or of another length: not yet known).
    std::vector<double> fill;

    Index count() const { return static_cast<Index>(x.size()); }
    void save_step_start(bool parallel);
    void restore_step_start();
    // Drops the particles with flagged[i] != 0 (flagged.size() == count()) from every array,
    // the step-start copies included; the others keep their relative order and their ids.
    void remove(std::span<const std::uint8_t> flagged);
};

// Keeps the entries of `values` whose index i is past the flags or has flagged[i] == 0, in
// order: the fluid rows [0, flagged.size()) of a point array are compacted, the rows after
// them (ghosts) shift down unchanged.
template <class T>
void erase_flagged(std::vector<T>& values, std::span<const std::uint8_t> flagged) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (i < flagged.size() && flagged[i] != 0) {
            continue;
        }
        if (kept != i) {
            values[kept] = std::move(values[i]);
        }
        ++kept;
    }
    values.resize(kept);
}

// Particles from FluidInit (velocity and density defaulted), mass rho dx^d, ids 0..n-1.
// Throws core::Error when the arrays of `init` differ in length.
FluidParticles make_particles(const FluidInit& init, double rest_density, double volume);

// p = Tait(rho) (2-6) for every particle, with the tension treatment of parameters.tension:
// reset_density first raises densities below rho0 to rho0; pressure_floor bounds p below by
// parameters.pressure_floor and leaves rho as it is; free_surface raises them to rho0 only
// where particles.fill is below parameters.free_surface_fill (docs/fluid.md "Tension").
void apply_equation_of_state(FluidParticles& particles, const FluidParameters& parameters,
                             bool parallel);

// Positions wrapped into [periodic_lower, periodic_lower + periodic_length) along x.
void wrap_periodic(FluidParticles& particles, const FluidParameters& parameters);

// Z-order sort of the fluid arrays over cells of `cell` (core::morton_order), so that
// particles close in space stay close in memory as the flow mixes them.
class SpatialSort {
  public:
    // Returns true when the order changed (then every neighbour list is stale).
    bool apply(FluidParticles& particles, const Box& box, double cell);
    // A per-particle array of the order before the last apply that changed it, put in the new
    // order (what apply does to the particles' own arrays).
    void permute(std::vector<Vec>& values);
    std::int64_t sorts = 0; // sorts that changed the order

  private:
    std::vector<Index> order_;
    std::vector<std::uint64_t> keys_;
    std::vector<Vec> vec_;
    std::vector<double> double_;
    std::vector<Mat> mat_;
    std::vector<ParticleId> id_;
};

// Whether particle i has left the domain through its open top (FluidParameters::open_top):
// finite position, velocity and density, above domain.upper(kVertical) and inside the domain
// along every other axis. Such a particle is spray to be removed, not a failure.
bool left_through_open_top(const FluidParticles& particles, const FluidParameters& parameters,
                           Index i);

// The lowest storage index of a particle that is not finite, has left the domain other than
// through an open top (left_through_open_top) or whose density is outside
// [min_density_ratio, max_density_ratio] rho0; -1 if none.
Index find_failure(const FluidParticles& particles, const FluidParameters& parameters,
                   bool parallel);
// "fluid: t = .. s, step ..: fluid particle ID at (x, y): <cause>".
std::string describe_failure(const FluidParticles& particles, const FluidParameters& parameters,
                             Index i, double t, std::int64_t step);

// A fluid particle taken out of the run through the open top, as FluidModel records it.
struct RemovedParticle {
    ParticleId id = 0;
    Vec position = Vec::Zero();
    Vec velocity = Vec::Zero();
    double mass = 0.0;
};
// "fluid: t = .. s, step ..: fluid particle ID at (x, y) left the domain through the open top
// (velocity (..)): removed (N removed in all, mass M)".
std::string describe_removal(const RemovedParticle& particle, double t, std::int64_t step,
                             std::int64_t removed_in_all, double removed_mass);

} // namespace fsi::fluid
