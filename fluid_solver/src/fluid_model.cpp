#include "fsi/fluid/fluid_model.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/loop_schedule.hpp"
#include "fsi/fluid/density_filter_pass.hpp"
#include "fsi/fluid/free_surface.hpp"
#include "fsi/fluid/particle_shifting.hpp"

#include <algorithm>
#include <cmath>

namespace fsi::fluid {

namespace {

// Below this many points (fluid + ghosts) the loops run serially: a parallel region costs
// more than it saves there, and much more when another job deschedules one of the threads.
constexpr Index kParallelPoints = 4096;

} // namespace

FluidModel::FluidModel(const FluidParameters& parameters, const FluidInit& fluid,
                       const WallInit& walls, const WallMotion& motion)
    : params_(parameters), kernel_(parameters.smoothing_length(), parameters.support_over_h),
      motion_(motion), h_(parameters.smoothing_length()), v0_(std::pow(parameters.dx, core::kDim)),
      m0_(lattice_shape_value(kernel_, parameters.dx)),
      particles_(make_particles(fluid, parameters.rest_density, v0_)),
      points_(parameters.support_radius(), parameters.neighbour_skin * parameters.support_radius()),
      scheme_(parameters, kernel_, m0_) {
    core::use_default_loop_schedule(); // static blocks for schedule(runtime), unless OMP_SCHEDULE
    apply_equation_of_state(particles_, params_, parallel_);
    if (params_.sort_interval < 0) {
        throw core::Error("fluid: sort_interval = " + std::to_string(params_.sort_interval) +
                          " must be >= 0 (0 = no spatial sorting)");
    }
    ghosts_.set_walls(walls, v0_);
    add_external_ghosts({}, {}, false); // sizes every array
}

void FluidModel::add_external_ghosts(std::span<const Vec> positions,
                                     std::span<const double> volumes, bool no_slip) {
    if (step_ > 0) {
        throw core::Error("fluid: external ghosts must be declared before the first step");
    }
    ghosts_.add_external(positions, volumes, no_slip, params_.rest_density);
    const Index nf = particles_.count();
    fields_.size(nf, ghosts_, v0_, m0_);
    solid_guard_.configure(ghosts_, nf);
    scheme_.wall_shape_ready = false;
    points_.invalidate();
    parallel_ = nf + ghosts_.count() >= kParallelPoints;
}

void FluidModel::set_external_state(double time, std::span<const Vec> positions,
                                    std::span<const Vec> velocities,
                                    std::span<const Vec> accelerations) {
    ghosts_.set_external_state(time, positions, velocities, accelerations);
}

std::span<const Vec> FluidModel::external_reactions() const {
    return std::span<const Vec>(ghosts_.reaction).subspan(ghosts_.wall_count);
}
std::span<const Vec> FluidModel::external_impulses() const {
    return std::span<const Vec>(ghosts_.impulse).subspan(ghosts_.wall_count);
}
std::span<const double> FluidModel::external_pressures() const {
    return std::span<const double>(ghosts_.p).subspan(ghosts_.wall_count);
}
void FluidModel::reset_external_impulses() {
    for (auto& impulse : ghosts_.impulse) {
        impulse.setZero();
    }
}

void FluidModel::sort_particles() {
    Box box = params_.domain;
    const double margin = 2.0 * (points_.support + points_.skin);
    box.lower.array() -= margin;
    box.upper.array() += margin;
    if (sort_.apply(particles_, box, h_)) {
        points_.invalidate();
        // The shifting gradient of the last evaluation goes with its particles (Verlet shifts
        // with it after the sort at the start of a step, before the next evaluation).
        if (shift_gradient_current_ &&
            shift_gradient_.size() == static_cast<std::size_t>(particles_.count())) {
            sort_.permute(shift_gradient_);
        }
    }
}

// Ghosts at time t, the points and their neighbour lists, the thin-structure pair blocking.
void FluidModel::update_points(double t) {
    ghosts_.update_kinematics(t, motion_);
    const bool thin = params_.one_sided_external && ghosts_.external_count() > 0;
    const bool ghost_pairs = params_.ghost_shape == GhostShape::own_kind || thin;
    points_.update(particles_, ghosts_, params_, kernel_, ghost_pairs, parallel_);
    shift_gradient_current_ = false; // the lists changed
    thin_.blocked_pairs = 0;
    if (thin) {
        thin_.update(points_, ghosts_, particles_.count(), parallel_);
    }
}

void FluidModel::evaluate_rates() {
    evaluate_at(time_);
    rates_current_ = true;
}

void FluidModel::evaluate_at(double t, bool shifting_gradient) {
    update_points(t);
    // The kernel fill (and the gradient particle shifting will use) in the shape pass.
    FillOutputs fill;
    if (params_.tension == Tension::free_surface || params_.shifting == Shifting::fickian) {
        particles_.fill.resize(static_cast<std::size_t>(particles_.count()));
        fill.fill = particles_.fill.data();
    }
    const bool gradient = shifting_gradient && params_.shifting == Shifting::fickian;
    if (gradient) {
        shift_gradient_.resize(static_cast<std::size_t>(particles_.count()));
        fill.gradient = shift_gradient_.data();
    }
    ++evaluations_;
    fallbacks_ = scheme_.evaluate(particles_, ghosts_, points_, fields_, parallel_, fill);
    shift_gradient_current_ = gradient;
}

void FluidModel::apply_density_filter() {
    update_points(time_);
    filter_densities(particles_, fields_, points_, params_, kernel_, parallel_);
    apply_equation_of_state(particles_, params_, parallel_);
    rates_current_ = false;
}

TimeStepLimits FluidModel::stable_time_step() const {
    double v_max = 0.0;
    double a_max = params_.gravity.norm();
    const Index nf = particles_.count();
    for (Index i = 0; i < nf; ++i) {
        v_max = std::max(v_max, particles_.v[i].norm());
        a_max = std::max(a_max, particles_.dvdt[i].norm());
    }
    return fluid::stable_time_step(h_, params_.sound_speed, v_max, params_.rest_density,
                                   params_.viscosity, a_max, params_.cfl, params_.viscous_number,
                                   params_.force_number);
}

void FluidModel::set_fluid_state(std::span<const Vec> positions, std::span<const Vec> velocities,
                                 std::span<const double> densities) {
    const Index nf = particles_.count();
    if (static_cast<Index>(positions.size()) != nf || static_cast<Index>(velocities.size()) != nf ||
        static_cast<Index>(densities.size()) != nf) {
        throw core::Error("fluid: set_fluid_state with a wrong particle count");
    }
    for (Index i = 0; i < nf; ++i) {
        particles_.x[i] = positions[i];
        particles_.v[i] = velocities[i];
        particles_.rho[i] = densities[i];
    }
    apply_equation_of_state(particles_, params_, parallel_);
    rates_current_ = false;
}

std::vector<Vec> FluidModel::gradient(std::span<const double> f_fluid,
                                      std::span<const double> f_ghost) const {
    const Index nf = particles_.count();
    std::vector<Vec> out(nf, Vec::Zero());
    auto value = [&](Index o) { return o < nf ? f_fluid[o] : f_ghost[o - nf]; };
    for (Index i = 0; i < nf; ++i) {
        for (Index q = points_.list.offsets[i]; q < points_.list.offsets[i + 1]; ++q) {
            const Index k = points_.list.indices[q];
            const Index o = points_.origin[k];
            const Vec xij = points_.x[k] - points_.x[i];
            out[i] += (points_.weight[q] * fields_.volume[o] * (value(o) - f_fluid[i])) *
                      (fields_.minv[i] * xij);
        }
    }
    return out;
}

std::vector<double> FluidModel::divergence(std::span<const Vec> f_fluid,
                                           std::span<const Vec> f_ghost) const {
    const Index nf = particles_.count();
    std::vector<double> out(nf, 0.0);
    auto value = [&](Index o) { return o < nf ? f_fluid[o] : f_ghost[o - nf]; };
    for (Index i = 0; i < nf; ++i) {
        for (Index q = points_.list.offsets[i]; q < points_.list.offsets[i + 1]; ++q) {
            const Index k = points_.list.indices[q];
            const Index o = points_.origin[k];
            const Vec xij = points_.x[k] - points_.x[i];
            out[i] += points_.weight[q] * fields_.volume[o] *
                      (value(o) - f_fluid[i]).dot(fields_.minv[i] * xij);
        }
    }
    return out;
}

} // namespace fsi::fluid
