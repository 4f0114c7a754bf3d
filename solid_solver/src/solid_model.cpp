#include "fsi/solid/solid_model.hpp"

#include "fsi/core/error.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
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
    require(p.time_step_safety > 0.0 && p.time_step_safety <= 1.0,
            "time step safety must be in (0, 1]");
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
    step_mass_ = mass_;
    damping_now_ = p.damping;
    if (p.damping_type == DampingType::adaptive_dynamic_relaxation) {
        // Fictitious density: dt = 1 is time_step_safety times the stability estimate.
        const double stiffness = elastic_.p_wave_modulus() / (dx * dx) +
                                 4.0 * stabilisation_modulus_ * max_weight; // [Pa/m^2]
        const double fictitious_density =
            stiffness / (p.time_step_safety * p.time_step_safety); // [kg/m^3 per s^2]
        for (Index i = 0; i < n; ++i) {
            step_mass_[i] = fictitious_density * volume_[i];
        }
        stable_time_step_ = 1.0 / p.time_step_safety;
        damping_now_ = 0.0;
        relaxation_acceleration_.assign(n, Vec::Zero());
    }
    update_shape_tensors();
    update_internal_forces();
    for (Index i = 0; i < n; ++i) {
        acceleration_[i] =
            internal_force_[i] / step_mass_[i] + p.body_acceleration * (mass_[i] / step_mass_[i]);
    }
}

void SolidModel::add_velocity_region(std::span<const Index> particles, const Vec& velocity,
                                     double ramp_time) {
    std::array<bool, kDim> all;
    all.fill(true);
    add_velocity_region(particles, velocity, ramp_time, all);
}

void SolidModel::add_velocity_region(std::span<const Index> particles, const Vec& velocity,
                                     double ramp_time, const std::array<bool, kDim>& constrained) {
    const Index region = static_cast<Index>(velocity_regions_.size());
    Vec mask;
    for (int d = 0; d < kDim; ++d) {
        mask[d] = constrained[d] ? 1.0 : 0.0;
    }
    velocity_regions_.push_back({velocity, ramp_time, mask});
    const Vec free = Vec::Ones() - mask;
    for (Index i : particles) {
        FSI_ASSERT(i >= 0 && i < size());
        velocity_region_of_[i] = region;
        velocity_[i] =
            mask.cwiseProduct(prescribed_velocity(i, time_)) + free.cwiseProduct(velocity_[i]);
        acceleration_[i] = free.cwiseProduct(acceleration_[i]);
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
                (internal_force_[i] + load_force_[i] + coupling_force_[i]) / step_mass_[i] +
                parameters_.body_acceleration * (mass_[i] / step_mass_[i]) -
                damping_now_ * velocity_[i];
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
            update_bond_sums();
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

void SolidModel::update_bond_sums() {
    const Index n = size();
    const double inverse_delta = 1.0 / parameters_.horizon;
    const std::size_t bonds = bonds_.bond_count();
    sum_weighted_gradient_.resize(n);
    sum_weighted_basis_.resize(n);
    int second = 0;
    for (Index i = 0; i < n; ++i) {
        second += order_[i] == 2 ? 1 : 0;
    }
    any_second_order_ = second > 0;
    // Only the arrays of the kernel in use are kept.
    if (any_second_order_) {
        weighted_dual_.resize(bonds);
        weighted_back_basis_.resize(bonds);
        weighted_dual_head_ = {};
        weighted_back_basis_head_ = {};
    } else {
        weighted_dual_head_.resize(bonds);
        weighted_back_basis_head_.resize(bonds);
        weighted_dual_ = {};
        weighted_back_basis_ = {};
    }
    weighted_back_gradient_.resize(bonds);
    intact_weight_.resize(bonds);
    const bool second_order = any_second_order_;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        Vec g_sum = Vec::Zero();
        Basis p_sum = Basis::Zero();
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            const double w = bonds_.intact[b] ? bonds_.weighted_volume[b] : 0.0;
            const Basis p = taylor_basis(bonds_.xi[b], parameters_.horizon);
            Basis p_back = p;
            p_back.head<kDim>() = -p.head<kDim>();
            intact_weight_[b] = w;
            weighted_back_gradient_[b] = w * dual_[bonds_.mirror[b]].head<kDim>() * inverse_delta;
            if (second_order) {
                weighted_dual_[b] = w * dual_[b];
                weighted_back_basis_[b] = w * p_back;
            } else {
                weighted_dual_head_[b] = w * dual_[b].head<kDim>();
                weighted_back_basis_head_[b] = w * p_back.head<kDim>();
            }
            g_sum += w * dual_[b].head<kDim>() * inverse_delta;
            p_sum += w * p;
        }
        sum_weighted_gradient_[i] = g_sum;
        sum_weighted_basis_[i] = p_sum;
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
    if (any_second_order_) {
        compute_stress_kernel<true>();
    } else {
        compute_stress_kernel<false>();
    }
}

// F_I = C_I[:, :kDim] / delta with C_I = sum_b omega V Y_b q_b^T; a first-order model has
// q_b = (K^-1 xi delta, 0), so only the first kDim columns are accumulated.
template <bool kSecondOrder> void SolidModel::compute_stress_kernel() {
    constexpr int kColumns = kSecondOrder ? kBasis : kDim;
    const Index n = size();
    const MaterialModel model = parameters_.model;
    const double delta = parameters_.horizon;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        if (released_[i]) {
            continue;
        }
        Eigen::Matrix<double, kDim, kColumns> C = Eigen::Matrix<double, kDim, kColumns>::Zero();
        const Vec yi = current_[i];
        const Index end = bonds_.end(i);
        for (Index b = bonds_.begin(i); b < end; ++b) {
            // Broken bonds carry weight 0 (update_bond_sums).
            const Vec Y = current_[bonds_.neighbour[b]] - yi;
            if constexpr (kSecondOrder) {
                C.noalias() += Y * weighted_dual_[b].transpose();
            } else {
                C.noalias() += Y * weighted_dual_head_[b].transpose();
            }
        }
        Coefficients& fit = fit_[i];
        fit.leftCols<kColumns>() = C;
        if constexpr (!kSecondOrder) {
            fit.rightCols<kBasis - kDim>().setZero();
        }
        const Mat F = C.template leftCols<kDim>() / delta; // (2-36)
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
    if (any_second_order_) {
        compute_forces_kernel<true>();
    } else {
        compute_forces_kernel<false>();
    }
}

// f_I = V_I sum_b omega V_J [P_I g_IJ - P_J g_JI + G (2 Y - C_I p(xi) + C_J p(-xi))]
//     = V_I [P_I S_g + G (2 sum omega V Y - C_I S_p) - sum_b omega V_J (P_J g_JI - G C_J p(-xi))]
// with S_g = sum omega V g_IJ and S_p = sum omega V p(xi) precomputed (update_bond_sums):
// one pass over the bonds of I, reading only I's contiguous (pre-weighted) bond rows and
// P_J, C_J, y_J.
template <bool kSecondOrder> void SolidModel::compute_forces_kernel() {
    const Index n = size();
    const double G = stabilisation_modulus_;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        if (released_[i]) {
            internal_force_[i] = Vec::Zero();
            continue;
        }
        Vec neighbour_sum = Vec::Zero(); // sum omega V (P_J g_JI - G C_J p(-xi))
        Vec bond_sum = Vec::Zero();      // sum omega V Y
        const Vec yi = current_[i];
        const Index end = bonds_.end(i);
        // Broken bonds carry weight 0 (update_bond_sums): no branch in the loop.
        if (G > 0.0) {
            for (Index b = bonds_.begin(i); b < end; ++b) {
                const Index j = bonds_.neighbour[b];
                Vec term = piola_[j] * weighted_back_gradient_[b];
                if constexpr (kSecondOrder) {
                    term.noalias() -= G * (fit_[j] * weighted_back_basis_[b]);
                } else {
                    term.noalias() -= G * (fit_[j].leftCols<kDim>() * weighted_back_basis_head_[b]);
                }
                neighbour_sum += term;
                bond_sum.noalias() += intact_weight_[b] * (current_[j] - yi);
            }
        } else {
            for (Index b = bonds_.begin(i); b < end; ++b) {
                neighbour_sum.noalias() += piola_[bonds_.neighbour[b]] * weighted_back_gradient_[b];
            }
        }
        Vec force = piola_[i] * sum_weighted_gradient_[i] - neighbour_sum;
        if (G > 0.0) {
            force.noalias() += G * (2.0 * bond_sum - fit_[i] * sum_weighted_basis_[i]);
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
    const bool relaxation = parameters_.damping_type == DampingType::adaptive_dynamic_relaxation;
    const double t_half = time_ + 0.5 * dt;
    const double t_new = time_ + dt;
    checkpoint(step_start_);

    // Loads at mid step (for the work) are the mean of the ramp; ramps are linear, so the
    // midpoint value is exact for the work of a constant-velocity half step.
    sum_loads(t_half);
    kick_and_drift(dt, t_half, t_new);
    time_ = t_new;
    ++step_;

    sum_loads(t_new);
    update_internal_forces();
    if (relaxation) {
        update_relaxation_damping(dt);
    }

    // A particle faster than ten P-wave speeds means the integration has become unstable.
    const double max_speed_squared = relaxation
                                         ? std::numeric_limits<double>::infinity()
                                         : 100.0 * elastic_.p_wave_modulus() / parameters_.density;
    const int bad = second_half_kick(dt, t_new, max_speed_squared);
    if (parameters_.model == MaterialModel::drucker_prager) {
        plastic_strain_.swap(plastic_strain_trial_);
        plastic_strain_trial_ = plastic_strain_;
    }
    if (bad > 0) {
        undo_unstable_step(bad, max_speed_squared);
    }
}

void SolidModel::sum_loads(double t) {
    std::fill(load_force_.begin(), load_force_.end(), Vec::Zero());
    for (const Load& load : loads_) {
        const double scale = ramp(t, load.ramp_time);
        for (std::size_t k = 0; k < load.particles.size(); ++k) {
            load_force_[load.particles[k]] += scale * load.forces[k];
        }
    }
}

void SolidModel::kick_and_drift(double dt, double t_half, double t_new) {
    const Index n = size();
    const Vec& b = parameters_.body_acceleration;
    // First half kick and drift. A velocity region prescribes its constrained components; the
    // others move freely.
    double external_work = 0.0;
    double dissipated = 0.0;
    const double c_old = damping_now_;
    for (Index i = 0; i < n; ++i) {
        Vec v_half;
        if (mirror_of_[i] != -1) {
            v_half = velocity_[i]; // mirrored or displaced: replaced below
        } else {
            v_half = velocity_[i] + 0.5 * dt * acceleration_[i];
            Vec free = Vec::Ones();
            if (velocity_region_of_[i] >= 0) {
                const Vec& mask = velocity_regions_[velocity_region_of_[i]].constrained;
                free -= mask;
                v_half =
                    mask.cwiseProduct(prescribed_velocity(i, t_half)) + free.cwiseProduct(v_half);
            }
            const Vec v_free = free.cwiseProduct(v_half);
            external_work += dt * (load_force_[i] + coupling_force_[i] + mass_[i] * b).dot(v_free);
            dissipated += dt * c_old * step_mass_[i] * v_free.squaredNorm();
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
}

void SolidModel::update_relaxation_damping(double dt) {
    const Index n = size();
    // Rayleigh's quotient of the local diagonal stiffness (Kilic & Madenci 2010), from the
    // change of the internal acceleration over the step; serial sum (deterministic).
    double numerator = 0.0;
    double denominator = 0.0;
    for (Index i = 0; i < n; ++i) {
        if (velocity_region_of_[i] >= 0 || mirror_of_[i] != -1 || released_[i]) {
            continue;
        }
        const Vec a = internal_force_[i] / step_mass_[i];
        const Vec& u = displacement_[i];
        for (int d = 0; d < kDim; ++d) {
            const double v = velocity_[i][d];
            if (relaxation_started_ && v != 0.0) {
                const double k = -(a[d] - relaxation_acceleration_[i][d]) / (dt * v);
                numerator += u[d] * k * u[d];
            }
            denominator += u[d] * u[d];
        }
        relaxation_acceleration_[i] = a;
    }
    relaxation_started_ = true;
    double c = 0.0;
    if (denominator > 0.0 && numerator > 0.0) {
        c = 2.0 * std::sqrt(numerator / denominator);
    }
    damping_now_ = std::min(c, 1.9 / dt);
}

int SolidModel::second_half_kick(double dt, double t_new, double max_speed_squared) {
    const Index n = size();
    const Vec& b = parameters_.body_acceleration;
    // Second half kick (damping implicit), prescribed velocities.
    const double c = damping_now_;
    int bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad) if (n >= kParallelMinParticles)
    for (Index i = 0; i < n; ++i) {
        const Vec a = (internal_force_[i] + load_force_[i] + coupling_force_[i]) / step_mass_[i] +
                      b * (mass_[i] / step_mass_[i]);
        Vec v = (velocity_[i] + 0.5 * dt * a) / (1.0 + 0.5 * c * dt);
        Vec acceleration = a - c * v;
        if (velocity_region_of_[i] >= 0) {
            const VelocityRegion& region = velocity_regions_[velocity_region_of_[i]];
            const Vec& mask = region.constrained;
            const Vec free = Vec::Ones() - mask;
            const Vec prescribed_acceleration = (region.ramp_time > 0.0 && t_new < region.ramp_time)
                                                    ? Vec(region.velocity / region.ramp_time)
                                                    : Vec(Vec::Zero());
            v = mask.cwiseProduct(prescribed_velocity(i, t_new)) + free.cwiseProduct(v);
            acceleration =
                mask.cwiseProduct(prescribed_acceleration) + free.cwiseProduct(acceleration);
        }
        velocity_[i] = v;
        acceleration_[i] = acceleration;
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
    return bad;
}

void SolidModel::undo_unstable_step(int bad, double max_speed_squared) {
    const Index n = size();
    for (Index i = 0; i < n; ++i) {
        if (!velocity_[i].allFinite() || !displacement_[i].allFinite() ||
            velocity_[i].squaredNorm() > max_speed_squared) {
            std::ostringstream message;
            message << "solid: unstable (non-finite or faster than 10 P-wave speeds) state "
                       "of particle "
                    << i << " at reference (" << reference_[i].transpose() << ") at t = " << time_
                    << " s (step " << step_ << "); " << bad
                    << " particles affected. The time step may be too large. The state of "
                       "the last good step (t = "
                    << step_start_.time << " s) is kept.";
            restore(step_start_);
            throw core::SimulationError(message.str());
        }
    }
}

} // namespace fsi::solid
