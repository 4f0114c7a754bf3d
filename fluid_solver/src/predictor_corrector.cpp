// The time integrators of the fluid model -- the predictor-corrector scheme (2-47) and velocity
// Verlet -- the checks that stop a run, and the nets a case switches on, in the order of one
// step.
#include "fsi/core/error.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/particle_shifting.hpp"

#include <algorithm>
#include <cmath>

namespace fsi::fluid {

// Predictor (2-47): half a step with the rates at n.
void FluidModel::predictor(double dt) {
    FluidParticles& p = particles_;
    const Index nf = p.count();
#pragma omp parallel for if (parallel_) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        p.rho[i] = p.rho_start[i] + 0.5 * dt * p.drhodt[i];
        p.v[i] = p.v_start[i] + 0.5 * dt * p.dvdt[i];
        p.x[i] = p.x_start[i] + 0.5 * dt * p.v[i];
    }
}

// Corrector (2-47): the whole step from n with the rates at n + 1/2.
void FluidModel::corrector(double dt) {
    FluidParticles& p = particles_;
    const Index nf = p.count();
#pragma omp parallel for if (parallel_) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        p.rho[i] = p.rho_start[i] + dt * p.drhodt[i];
        p.v[i] = p.v_start[i] + dt * p.dvdt[i];
        p.x[i] = p.x_start[i] + dt * p.v[i];
    }
}

// The checks after a stage: NaN/Inf, a particle outside the domain, a density collapse.
void FluidModel::check_stage(double t) const {
    const Index failure = find_failure(particles_, params_, parallel_);
    if (failure >= 0) {
        throw core::SimulationError(describe_failure(particles_, params_, failure, t, step_ + 1));
    }
}

// The nets a case switches on, after the positions of the step are final. Returns whether one
// of them moved a particle.
bool FluidModel::apply_guards(double t) {
    const std::int64_t events = wall_guard_.events + solid_guard_.events;
    if (params_.guard_solid && ghosts_.external_count() > 0) {
        ghosts_.update_kinematics(t, motion_);
        solid_guard_.apply(particles_, ghosts_, points_, parallel_);
    }
    wall_guard_.apply(particles_, params_, motion_, t);
    return wall_guard_.events + solid_guard_.events != events;
}

// Particle shifting (particle_shifting.hpp) of the positions of the step, with the lists,
// weights and kernel fill of the last evaluation (predictor-corrector: the mid-step one, after
// the corrector; Verlet: the step start's, before the evaluation at the new positions, so that
// the end-of-step rates are those of the shifted state). Before the guards, so that their
// events count what the shifting left to do.
void FluidModel::apply_shifting(double dt) {
    if (params_.shifting != Shifting::fickian) {
        return;
    }
    if (!shift_gradient_current_) { // computed by the last evaluation's shape pass otherwise
        concentration_gradient(points_, particles_, ghosts_, kernel_, params_.rest_density,
                               shift_gradient_, parallel_);
    }
    shift_gradient_current_ = false;
    const double largest =
        shift_particles(particles_, shift_gradient_, particles_.fill, params_.shifting_fill,
                        params_.shifting_coefficient, h_, dt, parallel_);
    largest_shift_ = std::max(largest_shift_, largest);
}

// Predictor-corrector (2-47): rates at n, half a step, rates at n + 1/2, the whole step.
void FluidModel::predictor_corrector_stages(double dt) {
    evaluate_at(time_);
    predictor(dt);
    wrap_periodic(particles_, params_);
    apply_equation_of_state(particles_, params_, parallel_);
    check_stage(time_ + 0.5 * dt);
    evaluate_at(time_ + 0.5 * dt, true);
    corrector(dt);
    apply_shifting(dt);
    wrap_periodic(particles_, params_);
    apply_guards(time_ + dt);
}

// Velocity Verlet with one rate evaluation per step. With the rates a_n, D_n of the state at
// the step start (the evaluation that ended the previous step):
//   x_{n+1} = x_n + dt v_n + dt^2 a_n / 2                       (exact for a constant a)
//   rates a_{n+1}, D_{n+1} at x_{n+1} with the predicted v* = v_n + dt a_n, rho* = rho_n + dt D_n
//   v_{n+1} = v_n + dt (a_n + a_{n+1}) / 2,  rho_{n+1} = rho_n + dt (D_n + D_{n+1}) / 2.
// The rates of the step start are evaluated afresh when the state was changed after the last
// evaluation (first step, density filter, a guard event, a failed step, set_fluid_state).
void FluidModel::verlet_stages(double dt) {
    FluidParticles& p = particles_;
    const Index nf = p.count();
    if (!rates_current_) {
        evaluate_at(time_, true);
    }
    rates_current_ = false;
    dvdt_start_.assign(p.dvdt.begin(), p.dvdt.end());
    drhodt_start_.assign(p.drhodt.begin(), p.drhodt.end());
    reaction_start_.assign(ghosts_.reaction.begin(), ghosts_.reaction.end());
#pragma omp parallel for if (parallel_) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        p.x[i] = p.x_start[i] + dt * (p.v_start[i] + (0.5 * dt) * dvdt_start_[i]);
        p.v[i] = p.v_start[i] + dt * dvdt_start_[i];
        p.rho[i] = p.rho_start[i] + dt * drhodt_start_[i];
    }
    apply_shifting(dt); // before the evaluation at x_{n+1}: its rates stay those of the state
    wrap_periodic(p, params_);
    apply_equation_of_state(p, params_, parallel_);
    check_stage(time_ + dt);
    evaluate_at(time_ + dt, true);
#pragma omp parallel for if (parallel_) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        p.v[i] = p.v_start[i] + (0.5 * dt) * (dvdt_start_[i] + p.dvdt[i]);
        p.rho[i] = p.rho_start[i] + (0.5 * dt) * (drhodt_start_[i] + p.drhodt[i]);
    }
    rates_current_ = !apply_guards(time_ + dt);
}

// After a successful step, before the next: the particles that left through the open top
// (left_through_open_top; the failure checks let them pass) are taken out of every array
// indexed by fluid particle. The ghosts' rows of the point fields [nf, nf + ng) shift down with
// the fluid count (their wall shape tensors are kept), the Verlet candidates are searched
// again and the points and lists rebuilt at t, so that the last evaluation's lists match the
// compacted arrays (outputs, a checkpoint, the next step). No net acts above the open top:
// the wall guard leaves it alone (guard_top is off) and the solid guard only moves particles
// out of the solid.
void FluidModel::remove_escaped(double t) {
    last_removed_.clear();
    if (!params_.open_top) {
        return;
    }
    const Index nf = particles_.count();
    escaped_.assign(nf, 0);
    for (Index i = 0; i < nf; ++i) {
        if (left_through_open_top(particles_, params_, i)) {
            escaped_[i] = 1;
            last_removed_.push_back(
                {particles_.id[i], particles_.x[i], particles_.v[i], particles_.m[i]});
        }
    }
    if (last_removed_.empty()) {
        return;
    }
    for (const RemovedParticle& removed : last_removed_) {
        ++removed_;
        removed_mass_ += removed.mass;
    }
    particles_.remove(escaped_);
    fields_.remove_fluid(escaped_);
    solid_guard_.resize_fluid(particles_.count());
    points_.invalidate();
    update_points(t);
    rates_current_ = false; // the neighbours of the removed particles lost a term
}

void FluidModel::step(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt)) {
        throw core::SimulationError("fluid: t = " + std::to_string(time_) +
                                    " s: invalid time step " + std::to_string(dt));
    }
    if (params_.sort_interval > 0 && step_ > 0 && step_ % params_.sort_interval == 0) {
        sort_particles();
    }
    particles_.save_step_start(parallel_);
    const bool verlet = params_.integrator == TimeIntegrator::velocity_verlet;
    try {
        if (verlet) {
            verlet_stages(dt);
        } else {
            predictor_corrector_stages(dt);
        }
        apply_equation_of_state(particles_, params_, parallel_);
        check_stage(time_ + dt);
    } catch (const core::SimulationError& error) {
        rates_current_ = false;
        std::vector<Vec>& guard_impulse = solid_guard_.impulses();
        std::fill(guard_impulse.begin(), guard_impulse.end(), Vec::Zero());
        particles_.restore_step_start();
        apply_equation_of_state(particles_, params_, parallel_);
        const std::string what = error.what();
        if (what.rfind("fluid:", 0) == 0) {
            throw;
        }
        throw core::SimulationError("fluid: t = " + std::to_string(time_) + " s, step " +
                                    std::to_string(step_ + 1) + ": " + what);
    }
    // The impulse on each external ghost is what the fluid's momentum update used: dt times
    // the reaction of the corrector stage, or the mean of the two ends' reactions (Verlet).
    std::vector<Vec>& guard_impulse = solid_guard_.impulses();
    const Index ng = ghosts_.count();
    for (Index s = 0; s < ng; ++s) {
        const Vec stage_impulse = verlet
                                      ? Vec((0.5 * dt) * (reaction_start_[s] + ghosts_.reaction[s]))
                                      : Vec(dt * ghosts_.reaction[s]);
        ghosts_.impulse[s] += stage_impulse + guard_impulse[s];
        guard_impulse[s].setZero();
    }
    remove_escaped(time_ + dt);
    total_fallbacks_ += fallbacks_;
    time_ += dt;
    ++step_;
    if (params_.density_filter_interval > 0 && step_ % params_.density_filter_interval == 0) {
        apply_density_filter();
    }
}

} // namespace fsi::fluid
