#include "fsi/fluid/fluid_particles.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fsi::fluid {

namespace {

std::string format_vec(const Vec& x) {
    std::ostringstream s;
    s.precision(6);
    s << "(";
    for (int d = 0; d < core::kDim; ++d) {
        s << (d ? ", " : "") << x(d);
    }
    s << ")";
    return s.str();
}

bool finite(const Vec& x) {
    return x.allFinite();
}

} // namespace

FluidParticles make_particles(const FluidInit& init, double rest_density, double volume) {
    FluidParticles particles;
    const Index n = static_cast<Index>(init.position.size());
    particles.x = init.position;
    particles.v = init.velocity.empty() ? std::vector<Vec>(n, Vec::Zero()) : init.velocity;
    if (static_cast<Index>(particles.v.size()) != n) {
        throw core::Error("fluid: initial velocity count does not match the particle count");
    }
    particles.rho = init.density.empty() ? std::vector<double>(n, rest_density) : init.density;
    if (static_cast<Index>(particles.rho.size()) != n) {
        throw core::Error("fluid: initial density count does not match the particle count");
    }
    particles.m.resize(n);
    particles.p.resize(n);
    for (Index i = 0; i < n; ++i) {
        particles.m[i] = particles.rho[i] * volume;
    }
    particles.dvdt.assign(n, Vec::Zero());
    particles.tau.assign(n, Mat::Zero());
    particles.drhodt.assign(n, 0.0);
    particles.x_start = particles.x;
    particles.v_start = particles.v;
    particles.rho_start = particles.rho;
    particles.id.resize(n);
    for (Index i = 0; i < n; ++i) {
        particles.id[i] = static_cast<ParticleId>(i);
    }
    return particles;
}

void FluidParticles::save_step_start(bool parallel) {
    const Index n = count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < n; ++i) {
        x_start[i] = x[i];
        v_start[i] = v[i];
        rho_start[i] = rho[i];
    }
}

void FluidParticles::restore_step_start() {
    x = x_start;
    v = v_start;
    rho = rho_start;
}

void FluidParticles::remove(std::span<const std::uint8_t> flagged) {
    if (static_cast<Index>(flagged.size()) != count()) {
        throw core::Error("fluid: remove with " + std::to_string(flagged.size()) + " flags for " +
                          std::to_string(count()) + " particles (internal error)");
    }
    erase_flagged(x, flagged);
    erase_flagged(v, flagged);
    erase_flagged(dvdt, flagged);
    erase_flagged(rho, flagged);
    erase_flagged(p, flagged);
    erase_flagged(m, flagged);
    erase_flagged(drhodt, flagged);
    erase_flagged(tau, flagged);
    erase_flagged(id, flagged);
    erase_flagged(x_start, flagged);
    erase_flagged(v_start, flagged);
    erase_flagged(rho_start, flagged);
    if (fill.size() == flagged.size()) { // sized only with Tension::free_surface
        erase_flagged(fill, flagged);
    }
}

void apply_equation_of_state(FluidParticles& particles, const FluidParameters& parameters,
                             bool parallel) {
    const double rho0 = parameters.rest_density;
    const double c0 = parameters.sound_speed;
    const double gamma = parameters.gamma;
    const Index n = particles.count();
    double* const rho = particles.rho.data();
    double* const p = particles.p.data();
    switch (parameters.tension) {
    case Tension::none:
#pragma omp parallel for if (parallel) schedule(runtime)
        for (Index i = 0; i < n; ++i) {
            p[i] = tait_pressure(rho[i], rho0, c0, gamma);
        }
        break;
    case Tension::reset_density:
        // The density itself is raised to rho0: the expansion the continuity equation gave is
        // lost, and with it every p < 0.
#pragma omp parallel for if (parallel) schedule(runtime)
        for (Index i = 0; i < n; ++i) {
            rho[i] = std::max(rho[i], rho0);
            p[i] = tait_pressure(rho[i], rho0, c0, gamma);
        }
        break;
    case Tension::free_surface: {
        // The surface condition where the kernel fill of the last evaluation says a particle is
        // at the surface; tension elsewhere. Before the first evaluation: no surface known.
        const bool known = static_cast<Index>(particles.fill.size()) == n;
        const double* const fill = particles.fill.data();
        const double threshold = parameters.free_surface_fill;
        const double p_min = parameters.pressure_floor;
#pragma omp parallel for if (parallel) schedule(runtime)
        for (Index i = 0; i < n; ++i) {
            if (known) {
                rho[i] = free_surface_density(rho[i], rho0, fill[i], threshold);
            }
            p[i] = floored_pressure(tait_pressure(rho[i], rho0, c0, gamma), p_min);
        }
        break;
    }
    case Tension::pressure_floor: {
        // The pressure is bounded, the density is not touched.
        const double p_min = parameters.pressure_floor;
#pragma omp parallel for if (parallel) schedule(runtime)
        for (Index i = 0; i < n; ++i) {
            p[i] = floored_pressure(tait_pressure(rho[i], rho0, c0, gamma), p_min);
        }
        break;
    }
    }
}

void wrap_periodic(FluidParticles& particles, const FluidParameters& parameters) {
    if (!parameters.periodic_x) {
        return;
    }
    const double lower = parameters.periodic_lower;
    const double length = parameters.periodic_length;
    for (Vec& x : particles.x) {
        if (x(0) < lower) {
            x(0) += length;
        } else if (x(0) >= lower + length) {
            x(0) -= length;
        }
    }
}

// Every per-particle array that outlives a step is permuted here; the others (the step-start
// copies, the point arrays, the lists) are rebuilt from them before they are read. The order
// depends on the positions only, so it is the same for any number of threads.
bool SpatialSort::apply(FluidParticles& particles, const Box& box, double cell) {
    core::morton_order(particles.x, box, cell, order_, keys_);
    const std::span<const Index> order = order_;
    if (std::is_sorted(order.begin(), order.end())) {
        return false; // already in this order
    }
    core::apply_permutation(order, particles.x, vec_);
    core::apply_permutation(order, particles.v, vec_);
    core::apply_permutation(order, particles.dvdt, vec_);
    core::apply_permutation(order, particles.rho, double_);
    core::apply_permutation(order, particles.p, double_);
    core::apply_permutation(order, particles.m, double_);
    core::apply_permutation(order, particles.drhodt, double_);
    if (particles.fill.size() == order.size()) { // read by the next EOS (Tension::free_surface)
        core::apply_permutation(order, particles.fill, double_);
    }
    core::apply_permutation(order, particles.tau, mat_);
    core::apply_permutation(order, particles.id, id_);
    ++sorts;
    return true;
}

void SpatialSort::permute(std::vector<Vec>& values) {
    core::apply_permutation(std::span<const Index>(order_), values, vec_);
}

bool left_through_open_top(const FluidParticles& particles, const FluidParameters& parameters,
                           Index i) {
    const Vec& x = particles.x[i];
    if (!parameters.open_top || !finite(x) || !finite(particles.v[i]) ||
        !std::isfinite(particles.rho[i]) ||
        !(x(core::kVertical) > parameters.domain.upper(core::kVertical))) {
        return false;
    }
    for (int d = 0; d < core::kDim; ++d) {
        if (d != core::kVertical &&
            !(x(d) >= parameters.domain.lower(d) && x(d) <= parameters.domain.upper(d))) {
            return false; // out through a side as well: not the open top alone
        }
    }
    return true;
}

Index find_failure(const FluidParticles& particles, const FluidParameters& parameters,
                   bool parallel) {
    const double low = parameters.min_density_ratio * parameters.rest_density;
    const double high = parameters.max_density_ratio * parameters.rest_density;
    const Index n = particles.count();
    const Vec* const x = particles.x.data();
    const Vec* const v = particles.v.data();
    const double* const rho = particles.rho.data();
    // The lowest failing index (a min reduction: the same for any number of threads); run
    // twice per step, so serial it would be a few per cent of a two-thread step.
    Index first = n;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(min : first)
    for (Index i = 0; i < n; ++i) {
        if (!finite(x[i]) || !finite(v[i]) || !std::isfinite(rho[i]) ||
            (!parameters.domain.contains(x[i]) &&
             !left_through_open_top(particles, parameters, i)) ||
            rho[i] < low || rho[i] > high) {
            first = std::min(first, i);
        }
    }
    return first < n ? first : -1;
}

std::string describe_failure(const FluidParticles& particles, const FluidParameters& parameters,
                             Index i, double t, std::int64_t step) {
    const Vec& x = particles.x[i];
    const Vec& v = particles.v[i];
    const double rho = particles.rho[i];
    std::ostringstream s;
    s.precision(6);
    s << "fluid: t = " << t << " s, step " << step << ": fluid particle " << particles.id[i]
      << " at " << format_vec(x) << ": ";
    if (!finite(x) || !finite(v) || !std::isfinite(rho)) {
        s << "non-finite state (NaN/Inf): velocity " << format_vec(v) << ", density " << rho;
    } else if (!parameters.domain.contains(x) && !left_through_open_top(particles, parameters, i)) {
        s << "left the domain " << format_vec(parameters.domain.lower) << " - "
          << format_vec(parameters.domain.upper) << " (velocity " << format_vec(v)
          << (parameters.open_top ? "; a closed face: only a particle out through the open top "
                                    "alone is removed"
                                  : "")
          << ")";
    } else {
        s << "density collapse: rho = " << rho << " kg/m^3 outside ["
          << parameters.min_density_ratio << ", " << parameters.max_density_ratio
          << "] x rho0 = " << parameters.rest_density
          << " (time step too large or sound speed too low?)";
    }
    return s.str();
}

std::string describe_removal(const RemovedParticle& particle, double t, std::int64_t step,
                             std::int64_t removed_in_all, double removed_mass) {
    std::ostringstream s;
    s.precision(6);
    s << "fluid: t = " << t << " s, step " << step << ": fluid particle " << particle.id << " at "
      << format_vec(particle.position) << " left the domain through the open top (velocity "
      << format_vec(particle.velocity) << "): removed (" << removed_in_all
      << " removed in all, mass " << removed_mass << (core::kDim == 2 ? " kg/m)" : " kg)");
    return s.str();
}

} // namespace fsi::fluid
