#include "fsi/solid/solid_model.hpp"

#include "fsi/core/error.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace fsi::solid {

namespace {
// Below this many particles the OpenMP fork/join costs more than the loop (and on a loaded
// machine far more): run serially.
constexpr Index kParallelMinParticles = 4000;

double ramp(double t, double ramp_time) {
    if (ramp_time <= 0.0) {
        return 1.0;
    }
    return std::min(t / ramp_time, 1.0);
}

void require(bool ok, const std::string& what) {
    if (!ok) {
        throw core::ConfigError("solid: " + what);
    }
}
} // namespace

SolidModel::SolidModel(std::vector<Vec> reference_positions, std::vector<double> volumes, double dx,
                       const SolidParameters& parameters)
    : parameters_(parameters), dx_(dx), reference_(std::move(reference_positions)),
      volume_(std::move(volumes)) {
    const SolidParameters& p = parameters_;
    require(!reference_.empty(), "the body has no particles");
    require(reference_.size() == volume_.size(), "one volume per particle expected");
    require(dx > 0.0, "dx must be > 0");
    require(p.density > 0.0, "density must be > 0 [kg/m^3]");
    require(p.horizon > dx, "horizon must be larger than dx (typically 3 dx)");
    require(p.stabilisation >= 0.0, "stabilisation coefficient must be >= 0");
    require(p.damping >= 0.0, "damping coefficient must be >= 0 [1/s]");
    require(p.critical_stretch >= 0.0, "critical stretch must be >= 0 (0 = no failure)");
    for (double v : volume_) {
        require(v > 0.0, "particle volumes must be > 0");
    }
    if (p.model == MaterialModel::drucker_prager) {
        require(kDim == 3 || p.plane == PlaneModel::plane_strain,
                "the Drucker-Prager model is implemented for plane strain only");
        drucker_prager_ =
            drucker_prager_parameters(p.cohesion, p.friction_angle, p.dilatancy_angle);
    }
    elastic_ = elastic_constants(p.youngs_modulus, p.poisson_ratio, p.plane);

    bonds_ = build_bond_family(reference_, volume_, p.horizon, p.influence);
    const Index n = size();
    const double kappa = elastic_.bulk_modulus();
    const double micromodulus = kDim == 2
                                    ? 12.0 * kappa / (std::numbers::pi * std::pow(p.horizon, 3))
                                    : 18.0 * kappa / (std::numbers::pi * std::pow(p.horizon, 4));
    stabilisation_modulus_ = p.stabilisation * micromodulus / p.horizon;

    current_ = reference_;
    displacement_.assign(n, Vec::Zero());
    velocity_.assign(n, Vec::Zero());
    acceleration_.assign(n, Vec::Zero());
    internal_force_.assign(n, Vec::Zero());
    load_force_.assign(n, Vec::Zero());
    coupling_force_.assign(n, Vec::Zero());
    mass_.resize(n);
    for (Index i = 0; i < n; ++i) {
        mass_[i] = p.density * volume_[i];
    }
    dual_.assign(bonds_.bond_count(), Basis::Zero());
    fit_.assign(n, Coefficients::Zero());
    order_.assign(n, 0);
    deformation_gradient_.assign(n, Mat::Identity());
    piola_.assign(n, Mat::Zero());
    cauchy_.assign(n, Mat::Zero());
    energy_density_.assign(n, 0.0);
    plastic_strain_.assign(n, Mat3::Zero());
    plastic_strain_trial_.assign(n, Mat3::Zero());
    intact_count_.assign(n, 0);
    released_.assign(n, 0);
    velocity_region_of_.assign(n, -1);
    mirror_of_.assign(n, -1);

    double max_weight = 0.0;
    for (Index i = 0; i < n; ++i) {
        double sum = 0.0;
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            sum += bonds_.weighted_volume[b];
        }
        max_weight = std::max(max_weight, sum);
    }
    const double wave_speed_squared = elastic_.p_wave_modulus() / p.density;
    stable_time_step_ = 1.0 / std::sqrt(wave_speed_squared / (dx * dx) +
                                        4.0 * stabilisation_modulus_ * max_weight / p.density);
    update_shape_tensors();
    update_internal_forces();
    for (Index i = 0; i < n; ++i) {
        acceleration_[i] = internal_force_[i] / mass_[i] + p.body_acceleration;
    }
}

void SolidModel::add_velocity_region(std::span<const Index> particles, const Vec& velocity,
                                     double ramp_time) {
    const Index region = static_cast<Index>(velocity_regions_.size());
    velocity_regions_.push_back({velocity, ramp_time});
    for (Index i : particles) {
        FSI_ASSERT(i >= 0 && i < size());
        velocity_region_of_[i] = region;
        velocity_[i] = prescribed_velocity(i, time_);
        acceleration_[i] = Vec::Zero();
    }
}

void SolidModel::add_displacement_region(std::span<const Index> particles,
                                         std::span<const Vec> displacements, double ramp_time) {
    FSI_ASSERT(particles.size() == displacements.size());
    for (std::size_t k = 0; k < particles.size(); ++k) {
        const Index i = particles[k];
        velocity_region_of_[i] = -1;
        mirror_of_[i] = -2; // marks a prescribed displacement
        displaced_.push_back(i);
        displacement_target_.push_back(displacements[k]);
        displacement_ramp_.push_back(ramp_time);
        displacement_[i] = displacements[k] * ramp(time_, ramp_time);
        velocity_[i] = (ramp_time > 0.0 && time_ < ramp_time) ? Vec(displacements[k] / ramp_time)
                                                              : Vec(Vec::Zero());
        current_[i] = reference_[i] + displacement_[i];
    }
    update_internal_forces();
}

void SolidModel::add_mirror_region(std::span<const Index> particles,
                                   std::span<const Index> partners) {
    FSI_ASSERT(particles.size() == partners.size());
    for (std::size_t k = 0; k < particles.size(); ++k) {
        const Index i = particles[k];
        const Index p = partners[k];
        if (mirror_of_[p] != -1 || velocity_region_of_[p] >= 0 || p == i) {
            throw core::ConfigError("solid: the mirror image of the clamped particle at (" +
                                    std::to_string(reference_[i][0]) + ", " +
                                    std::to_string(reference_[i][1]) +
                                    ") is itself constrained; the clamped layer must be "
                                    "thinner than the free body behind the plane");
        }
        velocity_region_of_[i] = -1;
        mirror_of_[i] = p;
        mirrored_.push_back(i);
        displacement_[i] = -displacement_[p];
        velocity_[i] = -velocity_[p];
        current_[i] = reference_[i] + displacement_[i];
    }
    update_internal_forces();
}

void SolidModel::add_load(std::span<const Index> particles, std::span<const Vec> forces,
                          double ramp_time) {
    FSI_ASSERT(particles.size() == forces.size());
    loads_.push_back({std::vector<Index>(particles.begin(), particles.end()),
                      std::vector<Vec>(forces.begin(), forces.end()), ramp_time});
}

std::size_t SolidModel::add_notch(const Vec& a, const Vec& b) {
    const std::size_t broken = break_bonds_crossing(bonds_, reference_, a, b);
    update_shape_tensors();
    update_internal_forces();
    return broken;
}

void SolidModel::set_initial_velocities(std::span<const Vec> velocities) {
    FSI_ASSERT(velocities.size() == velocity_.size());
    for (Index i = 0; i < size(); ++i) {
        if (velocity_region_of_[i] < 0) {
            velocity_[i] = velocities[i];
        }
    }
}

void SolidModel::set_external_forces(std::span<const Index> particles,
                                     std::span<const Vec> forces) {
    FSI_ASSERT(particles.size() == forces.size());
    std::fill(coupling_force_.begin(), coupling_force_.end(), Vec::Zero());
    for (std::size_t k = 0; k < particles.size(); ++k) {
        coupling_force_[particles[k]] = forces[k];
    }
    // a(t) used by the next half kick includes the new force.
    for (Index i = 0; i < size(); ++i) {
        if (velocity_region_of_[i] < 0) {
            acceleration_[i] =
                (internal_force_[i] + load_force_[i] + coupling_force_[i]) / mass_[i] +
                parameters_.body_acceleration - parameters_.damping * velocity_[i];
        }
    }
}

void SolidModel::clear_external_forces() {
    set_external_forces({}, {});
}

void SolidModel::gather_positions(std::span<const Index> particles, std::span<Vec> out) const {
    for (std::size_t k = 0; k < particles.size(); ++k) {
        out[k] = current_[particles[k]];
    }
}
void SolidModel::gather_velocities(std::span<const Index> particles, std::span<Vec> out) const {
    for (std::size_t k = 0; k < particles.size(); ++k) {
        out[k] = velocity_[particles[k]];
    }
}
void SolidModel::gather_accelerations(std::span<const Index> particles, std::span<Vec> out) const {
    for (std::size_t k = 0; k < particles.size(); ++k) {
        out[k] = acceleration_[particles[k]];
    }
}
void SolidModel::gather_volumes(std::span<const Index> particles, std::span<double> out) const {
    for (std::size_t k = 0; k < particles.size(); ++k) {
        out[k] = volume_[particles[k]];
    }
}

SolidModel::State SolidModel::checkpoint() const {
    State s;
    s.time = time_;
    s.step = step_;
    s.displacement = displacement_;
    s.velocity = velocity_;
    s.acceleration = acceleration_;
    s.internal_force = internal_force_;
    s.intact = bonds_.intact;
    s.released = released_;
    s.plastic_strain = plastic_strain_;
    s.energies = work_;
    s.released_count = released_count_;
    return s;
}

void SolidModel::restore(const State& s) {
    FSI_ASSERT(s.displacement.size() == displacement_.size());
    time_ = s.time;
    step_ = s.step;
    displacement_ = s.displacement;
    velocity_ = s.velocity;
    acceleration_ = s.acceleration;
    bonds_.intact = s.intact;
    released_ = s.released;
    plastic_strain_ = s.plastic_strain;
    work_ = s.energies;
    released_count_ = s.released_count;
    for (Index i = 0; i < size(); ++i) {
        current_[i] = reference_[i] + displacement_[i];
    }
    update_shape_tensors();
    compute_stress();
    compute_forces();
    internal_force_ = s.internal_force;
}

Vec SolidModel::prescribed_velocity(Index i, double t) const {
    const VelocityRegion& region = velocity_regions_[velocity_region_of_[i]];
    return region.velocity * ramp(t, region.ramp_time);
}

void SolidModel::update_shape_tensors() {
    const Index n = size();
    const double threshold = parameters_.min_shape_conditioning;
    const double delta = parameters_.horizon;
    const bool second = parameters_.kinematics == Kinematics::second_order;
    // Eigenvalue ratio below which the quadratic fit is considered ill-posed (the point then
    // uses the first-order model).
    constexpr double kMinQuadraticConditioning = 1e-8;
    for (;;) {
        int unusable = 0;
#pragma omp parallel for schedule(static) reduction(+ : unusable) if (n >= kParallelMinParticles)
        for (Index i = 0; i < n; ++i) {
            if (released_[i]) {
                continue;
            }
            Index count = 0;
            BasisMatrix M = BasisMatrix::Zero();
            for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
                if (bonds_.intact[b]) {
                    ++count;
                    const Basis p = taylor_basis(bonds_.xi[b], delta);
                    M.noalias() += bonds_.weighted_volume[b] * p * p.transpose();
                }
            }
            intact_count_[i] = count;
            const Mat K = M.topLeftCorner<kDim, kDim>(); // (2-34) / delta^2
            if (!shape_tensor_usable(K, count, threshold)) {
                order_[i] = 0;
                ++unusable;
                continue;
            }
            order_[i] = 1;
            BasisMatrix inverse = BasisMatrix::Zero();
            if (second && count >= kBasis) {
                const Eigen::SelfAdjointEigenSolver<BasisMatrix> eigen(M);
                const auto& values = eigen.eigenvalues();
                if (values[0] > kMinQuadraticConditioning * values[kBasis - 1]) {
                    inverse = eigen.eigenvectors() * values.cwiseInverse().asDiagonal() *
                              eigen.eigenvectors().transpose();
                    order_[i] = 2;
                }
            }
            if (order_[i] == 1) {
                inverse.topLeftCorner<kDim, kDim>() = K.inverse();
            }
            for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
                dual_[b] = inverse * taylor_basis(bonds_.xi[b], delta);
            }
        }
        if (unusable == 0) {
            return;
        }
        // Release the points whose shape tensor is singular: break all their bonds (both
        // directions), then re-check their former neighbours.
        for (Index i = 0; i < n; ++i) {
            if (released_[i] || order_[i] != 0) {
                continue;
            }
            released_[i] = 1;
            ++released_count_;
            for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
                bonds_.intact[b] = 0;
                bonds_.intact[bonds_.mirror[b]] = 0;
                dual_[b] = Basis::Zero();
            }
            fit_[i] = Coefficients::Zero();
            deformation_gradient_[i] = Mat::Identity();
            piola_[i] = Mat::Zero();
            cauchy_[i] = Mat::Zero();
            energy_density_[i] = 0.0;
        }
    }
}

bool SolidModel::break_overstretched_bonds() {
    const double s0 = parameters_.critical_stretch;
    if (s0 <= 0.0) {
        return false;
    }
    const Index n = size();
    int broken = 0;
#pragma omp parallel for schedule(static) reduction(+ : broken) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            if (!bonds_.intact[b]) {
                continue;
            }
            const double length = bonds_.xi[b].norm();
            const double stretch =
                ((current_[bonds_.neighbour[b]] - current_[i]).norm() - length) / length;
            if (stretch > s0) {
                bonds_.intact[b] = 0; // the mirror bond sees the same stretch bit for bit
                ++broken;
            }
        }
    }
    return broken > 0;
}

void SolidModel::compute_stress() {
    const Index n = size();
    const MaterialModel model = parameters_.model;
    const double delta = parameters_.horizon;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        if (released_[i]) {
            continue;
        }
        Coefficients C = Coefficients::Zero();
        const Vec yi = current_[i];
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            if (bonds_.intact[b]) {
                const Vec Y = current_[bonds_.neighbour[b]] - yi;
                C.noalias() += bonds_.weighted_volume[b] * Y * dual_[b].transpose();
            }
        }
        fit_[i] = C;
        const Mat F = C.leftCols<kDim>() / delta; // (2-36)
        deformation_gradient_[i] = F;
        Mat P;
        switch (model) {
        case MaterialModel::linear_elastic:
            P = linear_elastic_stress(F, elastic_);
            cauchy_[i] = P;
            energy_density_[i] = linear_elastic_energy(F, elastic_);
            break;
        case MaterialModel::saint_venant_kirchhoff:
            P = saint_venant_kirchhoff_piola(F, elastic_);
            cauchy_[i] = cauchy_from_piola(P, F);
            energy_density_[i] = saint_venant_kirchhoff_energy(F, elastic_);
            break;
        case MaterialModel::drucker_prager: {
            const PlasticUpdate update =
                drucker_prager_update(F, plastic_strain_[i], elastic_, drucker_prager_);
            P = update.stress;
            cauchy_[i] = P;
            energy_density_[i] = update.energy;
            plastic_strain_trial_[i] = update.plastic_strain;
            break;
        }
        }
        piola_[i] = P;
    }
}

void SolidModel::compute_forces() {
    const Index n = size();
    const double G = stabilisation_modulus_;
    const double inverse_delta = 1.0 / parameters_.horizon;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        Vec force = Vec::Zero();
        const Mat& Pi = piola_[i];
        const Coefficients& Ci = fit_[i];
        const Vec yi = current_[i];
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            if (!bonds_.intact[b]) {
                continue;
            }
            const Index j = bonds_.neighbour[b];
            // (T_I<xi_IJ> - T_J<xi_JI>) V_J with T<xi> = omega P g (2-33).
            const Vec gi = dual_[b].head<kDim>() * inverse_delta;
            const Vec gj = dual_[bonds_.mirror[b]].head<kDim>() * inverse_delta;
            Vec pair = Pi * gi - piola_[j] * gj;
            if (G > 0.0) {
                // z_I<xi_IJ> - z_J<xi_JI> = 2 Y - C_I p(xi) + C_J p(-xi).
                const Vec Y = current_[j] - yi;
                const Basis p = taylor_basis(bonds_.xi[b], parameters_.horizon);
                Basis p_back = p;
                p_back.head<kDim>() = -p.head<kDim>();
                pair += G * (2.0 * Y - Ci * p + fit_[j] * p_back);
            }
            force.noalias() += bonds_.weighted_volume[b] * pair;
        }
        internal_force_[i] = volume_[i] * force;
    }
}

void SolidModel::update_internal_forces() {
    if (break_overstretched_bonds()) {
        update_shape_tensors();
    }
    compute_stress();
    compute_forces();
}

void SolidModel::set_displacements(std::span<const Vec> displacements) {
    FSI_ASSERT(displacements.size() == displacement_.size());
    for (Index i = 0; i < size(); ++i) {
        displacement_[i] = displacements[i];
        current_[i] = reference_[i] + displacement_[i];
    }
}

void SolidModel::step(double dt) {
    FSI_ASSERT(dt > 0.0);
    const Index n = size();
    const double c = parameters_.damping;
    const Vec& b = parameters_.body_acceleration;
    const double t_half = time_ + 0.5 * dt;
    const double t_new = time_ + dt;

    // Loads at mid step (for the work) are the mean of the ramp; ramps are linear, so the
    // midpoint value is exact for the work of a constant-velocity half step.
    std::fill(load_force_.begin(), load_force_.end(), Vec::Zero());
    for (const Load& load : loads_) {
        const double scale = ramp(t_half, load.ramp_time);
        for (std::size_t k = 0; k < load.particles.size(); ++k) {
            load_force_[load.particles[k]] += scale * load.forces[k];
        }
    }

    // First half kick and drift.
    double external_work = 0.0;
    double dissipated = 0.0;
    for (Index i = 0; i < n; ++i) {
        Vec v_half;
        if (velocity_region_of_[i] >= 0) {
            v_half = prescribed_velocity(i, t_half);
        } else if (mirror_of_[i] != -1) {
            v_half = velocity_[i]; // mirrored or displaced: replaced below
        } else {
            v_half = velocity_[i] + 0.5 * dt * acceleration_[i];
            external_work += dt * (load_force_[i] + coupling_force_[i] + mass_[i] * b).dot(v_half);
            dissipated += dt * c * mass_[i] * v_half.squaredNorm();
        }
        velocity_[i] = v_half;
        displacement_[i] += dt * v_half;
        current_[i] = reference_[i] + displacement_[i];
    }
    for (std::size_t k = 0; k < displaced_.size(); ++k) {
        const Index i = displaced_[k];
        const double r0 = ramp(time_, displacement_ramp_[k]);
        const double r1 = ramp(t_new, displacement_ramp_[k]);
        velocity_[i] = displacement_target_[k] * ((r1 - r0) / dt);
        displacement_[i] = displacement_target_[k] * r1;
        current_[i] = reference_[i] + displacement_[i];
    }
    for (Index i : mirrored_) {
        const Index p = mirror_of_[i];
        displacement_[i] = -displacement_[p];
        velocity_[i] = -velocity_[p];
        current_[i] = reference_[i] + displacement_[i];
    }
    work_.external_work += external_work;
    work_.dissipated += dissipated;
    time_ = t_new;
    ++step_;

    std::fill(load_force_.begin(), load_force_.end(), Vec::Zero());
    for (const Load& load : loads_) {
        const double scale = ramp(t_new, load.ramp_time);
        for (std::size_t k = 0; k < load.particles.size(); ++k) {
            load_force_[load.particles[k]] += scale * load.forces[k];
        }
    }
    update_internal_forces();

    // Second half kick (damping implicit), prescribed velocities. A particle faster than ten
    // P-wave speeds means the integration has become unstable.
    const double max_speed_squared = 100.0 * elastic_.p_wave_modulus() / parameters_.density;
    int bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        if (velocity_region_of_[i] >= 0) {
            const VelocityRegion& region = velocity_regions_[velocity_region_of_[i]];
            velocity_[i] = prescribed_velocity(i, t_new);
            acceleration_[i] = (region.ramp_time > 0.0 && t_new < region.ramp_time)
                                   ? Vec(region.velocity / region.ramp_time)
                                   : Vec(Vec::Zero());
            continue;
        }
        const Vec a = (internal_force_[i] + load_force_[i] + coupling_force_[i]) / mass_[i] + b;
        const Vec v = (velocity_[i] + 0.5 * dt * a) / (1.0 + 0.5 * c * dt);
        velocity_[i] = v;
        acceleration_[i] = a - c * v;
        if (!v.allFinite() || !displacement_[i].allFinite() ||
            v.squaredNorm() > max_speed_squared) {
            ++bad;
        }
    }
    for (std::size_t k = 0; k < displaced_.size(); ++k) {
        const Index i = displaced_[k];
        const double T = displacement_ramp_[k];
        velocity_[i] = (T > 0.0 && t_new < T) ? Vec(displacement_target_[k] / T) : Vec(Vec::Zero());
        acceleration_[i] = Vec::Zero();
    }
    for (Index i : mirrored_) {
        velocity_[i] = -velocity_[mirror_of_[i]];
        acceleration_[i] = -acceleration_[mirror_of_[i]];
    }
    if (parameters_.model == MaterialModel::drucker_prager) {
        plastic_strain_.swap(plastic_strain_trial_);
        plastic_strain_trial_ = plastic_strain_;
    }
    if (bad > 0) {
        for (Index i = 0; i < n; ++i) {
            if (!velocity_[i].allFinite() || !displacement_[i].allFinite() ||
                velocity_[i].squaredNorm() > max_speed_squared) {
                std::ostringstream message;
                message << "solid: unstable (non-finite or faster than 10 P-wave speeds) state "
                           "of particle "
                        << i << " at reference (" << reference_[i].transpose()
                        << ") at t = " << time_ << " s (step " << step_ << "); " << bad
                        << " particles affected. The time step may be too large.";
                throw core::SimulationError(message.str());
            }
        }
    }
}

void SolidModel::damage(std::span<double> out) const {
    FSI_ASSERT(out.size() == reference_.size());
    for (Index i = 0; i < size(); ++i) {
        double all = 0.0;
        double intact = 0.0;
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            const double v = volume_[bonds_.neighbour[b]];
            all += v;
            intact += bonds_.intact[b] ? v : 0.0;
        }
        out[i] = all > 0.0 ? 1.0 - intact / all : 0.0;
    }
}

std::size_t SolidModel::broken_bond_count() const {
    std::size_t broken = 0;
    for (Index i = 0; i < size(); ++i) {
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            // Count a pair once: from the lower index, broken in either direction.
            if (bonds_.neighbour[b] > i && !(bonds_.intact[b] && bonds_.intact[bonds_.mirror[b]])) {
                ++broken;
            }
        }
    }
    return broken;
}

SolidEnergies SolidModel::energies() const {
    SolidEnergies e = work_;
    const double G = stabilisation_modulus_;
    e.strain = 0.0;
    e.stabilisation = 0.0;
    e.kinetic = 0.0;
    for (Index i = 0; i < size(); ++i) {
        e.kinetic += 0.5 * mass_[i] * velocity_[i].squaredNorm();
        if (released_[i]) {
            continue;
        }
        e.strain += volume_[i] * energy_density_[i];
        if (G > 0.0) {
            double w = 0.0;
            const Coefficients& C = fit_[i];
            for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
                if (bonds_.intact[b]) {
                    const Vec z = current_[bonds_.neighbour[b]] - current_[i] -
                                  C * taylor_basis(bonds_.xi[b], parameters_.horizon);
                    w += bonds_.weighted_volume[b] * z.squaredNorm();
                }
            }
            e.stabilisation += 0.5 * G * volume_[i] * w;
        }
    }
    e.strain += e.stabilisation;
    return e;
}

double SolidModel::hourglass_indicator() const {
    double non_affine = 0.0;
    double relative = 0.0;
    for (Index i = 0; i < size(); ++i) {
        if (released_[i]) {
            continue;
        }
        const Coefficients& C = fit_[i];
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            if (!bonds_.intact[b]) {
                continue;
            }
            const Vec Y = current_[bonds_.neighbour[b]] - current_[i];
            non_affine += (Y - C * taylor_basis(bonds_.xi[b], parameters_.horizon)).squaredNorm();
            relative += (Y - bonds_.xi[b]).squaredNorm();
        }
    }
    return relative > 0.0 ? std::sqrt(non_affine / relative) : 0.0;
}

Vec SolidModel::reaction(std::span<const Index> particles) const {
    Vec sum = Vec::Zero();
    for (Index i : particles) {
        sum -= internal_force_[i] + load_force_[i] + coupling_force_[i];
    }
    return sum;
}

} // namespace fsi::solid
