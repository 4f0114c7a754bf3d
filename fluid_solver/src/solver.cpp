#include "fsi/fluid/solver.hpp"

#include "fsi/core/error.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace fsi::fluid {

namespace {

// Below this many points (fluid + ghosts) the loops run serially: a parallel region costs
// more than it saves there, and much more when another job deschedules one of the threads.
constexpr Index kParallelPoints = 4096;

constexpr int kWallGroup = 0;
constexpr int kExternalGroup = 1;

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

// Isotropic shape tensor value m0 = tr(M) / d of a full square lattice of spacing dx.
double lattice_shape_value(const core::GaussianKernel& kernel, double dx) {
    const double support = kernel.support_radius();
    const int n = static_cast<int>(std::ceil(support / dx)) + 1;
    const double volume = std::pow(dx, core::kDim);
    double trace = 0.0;
    if constexpr (core::kDim == 2) {
        for (int i = -n; i <= n; ++i) {
            for (int j = -n; j <= n; ++j) {
                const double r2 = dx * dx * (i * i + j * j);
                trace += kernel.value_squared(r2) * r2 * volume;
            }
        }
    } else {
        for (int i = -n; i <= n; ++i) {
            for (int j = -n; j <= n; ++j) {
                for (int k = -n; k <= n; ++k) {
                    const double r2 = dx * dx * (i * i + j * j + k * k);
                    trace += kernel.value_squared(r2) * r2 * volume;
                }
            }
        }
    }
    return trace / core::kDim;
}

} // namespace

FluidSolver::FluidSolver(const FluidParameters& parameters, const FluidInit& fluid,
                         const WallInit& walls, const WallMotion& motion)
    : params_(parameters), kernel_(parameters.smoothing_length(), parameters.support_over_h),
      motion_(motion) {
    h_ = params_.smoothing_length();
    laplacian_viscosity_ =
        params_.viscous_operator == ViscousOperator::laplacian && params_.viscosity > 0.0;
    sph_pressure_ = params_.pressure_gradient == PressureGradient::sph;
    artificial_stress_on_ = params_.artificial_stress > 0.0;
    w_dx_ = kernel_.value(params_.dx);
    artificial_viscosity_scale_ =
        params_.artificial_viscosity * h_ * params_.sound_speed * params_.rest_density;
    skin_ = params_.neighbour_skin * params_.support_radius();
    support_ = params_.support_radius();
    v0_ = std::pow(params_.dx, core::kDim);
    m0_ = lattice_shape_value(kernel_, params_.dx);

    nf_ = static_cast<Index>(fluid.position.size());
    x_ = fluid.position;
    v_ = fluid.velocity.empty() ? std::vector<Vec>(nf_, Vec::Zero()) : fluid.velocity;
    if (static_cast<Index>(v_.size()) != nf_) {
        throw core::Error("fluid: initial velocity count does not match the particle count");
    }
    rho_ = fluid.density.empty() ? std::vector<double>(nf_, params_.rest_density) : fluid.density;
    if (static_cast<Index>(rho_.size()) != nf_) {
        throw core::Error("fluid: initial density count does not match the particle count");
    }
    m_.resize(nf_);
    p_.resize(nf_);
    for (Index i = 0; i < nf_; ++i) {
        m_[i] = rho_[i] * v0_;
    }
    update_pressure();
    dvdt_.assign(nf_, Vec::Zero());
    tau_.assign(nf_, Mat::Zero());
    drhodt_.assign(nf_, 0.0);
    x_start_ = x_;
    v_start_ = v_;
    rho_start_ = rho_;
    id_.resize(nf_);
    for (Index i = 0; i < nf_; ++i) {
        id_[i] = static_cast<ParticleId>(i);
    }
    if (params_.sort_interval < 0) {
        throw core::Error("fluid: sort_interval = " + std::to_string(params_.sort_interval) +
                          " must be >= 0 (0 = no spatial sorting)");
    }

    n_wall_ = static_cast<Index>(walls.position.size());
    gx_ref_ = walls.position;
    gkind_.assign(n_wall_, walls.moving ? GhostKind::moving_wall : GhostKind::fixed_wall);
    gno_slip_ = walls.no_slip.empty() ? std::vector<std::uint8_t>(n_wall_, 0) : walls.no_slip;
    ggroup_.assign(n_wall_, kWallGroup);
    gvol_.assign(n_wall_, v0_);
    gv_ref_.assign(n_wall_, Vec::Zero());
    ga_ref_.assign(n_wall_, Vec::Zero());
    ng_ = 0;
    add_external_ghosts({}, {}, false); // sizes every array
    cells_ = nullptr;
}

void FluidSolver::add_external_ghosts(std::span<const Vec> positions,
                                      std::span<const double> volumes, bool no_slip) {
    if (step_ > 0) {
        throw core::Error("fluid: external ghosts must be declared before the first step");
    }
    if (positions.size() != volumes.size()) {
        throw core::Error("fluid: external ghost positions and volumes differ in count");
    }
    for (std::size_t k = 0; k < positions.size(); ++k) {
        gx_ref_.push_back(positions[k]);
        gv_ref_.push_back(Vec::Zero());
        ga_ref_.push_back(Vec::Zero());
        gvol_.push_back(volumes[k]);
        gkind_.push_back(GhostKind::external);
        gno_slip_.push_back(no_slip ? 1 : 0);
        ggroup_.push_back(kExternalGroup);
    }
    ng_ = static_cast<Index>(gx_ref_.size());
    gx_ = gx_ref_;
    gv_.assign(ng_, Vec::Zero());
    ga_.assign(ng_, Vec::Zero());
    gvisc_.assign(ng_, Vec::Zero());
    greaction_.assign(ng_, Vec::Zero());
    gimpulse_.assign(ng_, Vec::Zero());
    gp_.assign(ng_, 0.0);
    gaxis_.assign(ng_, Vec::Zero());
    gp_plus_.assign(ng_, 0.0);
    gp_minus_.assign(ng_, 0.0);
    gsigma_plus_.assign(ng_, Mat::Zero());
    gsigma_minus_.assign(ng_, Mat::Zero());
    gp_over_rho2_plus_.assign(ng_, 0.0);
    gp_over_rho2_minus_.assign(ng_, 0.0);
    grho_.assign(ng_, params_.rest_density);
    gm_.resize(ng_);
    for (Index s = 0; s < ng_; ++s) {
        gm_[s] = params_.rest_density * gvol_[s];
    }
    const Index n = nf_ + ng_;
    all_x_.reserve(params_.periodic_x ? 2 * n : n);
    origin_.reserve(params_.periodic_x ? 2 * n : n);
    visc_v_.assign(n, Vec::Zero());
    cont_v_.assign(n, Vec::Zero());
    vol_.assign(n, v0_);
    mass_all_.assign(n, 0.0);
    p_over_rho2_.assign(n, 0.0);
    artificial_stress_.assign(n, 0.0);
    minv_.assign(n, Mat::Identity() / m0_);
    sigma_minv_.assign(n, Mat::Zero());
    for (Index s = 0; s < ng_; ++s) {
        vol_[nf_ + s] = gvol_[s];
    }
    // The solid guard's kernel: h = 1.2 dx_s of the external ghosts' mean spacing.
    double external_volume = 0.0;
    for (Index s = n_wall_; s < ng_; ++s) {
        external_volume += gvol_[s];
    }
    if (ng_ > n_wall_) {
        solid_spacing_ =
            std::pow(external_volume / static_cast<double>(ng_ - n_wall_), 1.0 / core::kDim);
        solid_kernel_ = core::GaussianKernel(1.2 * solid_spacing_, 3.0);
    }
    guard_correction_.assign(nf_, SolidGuardCorrection{});
    guard_hit_.assign(nf_, 0);
    guard_impulse_.assign(ng_, Vec::Zero());
    wall_shape_ready_ = false;
    candidates_valid_ = false;
    parallel_ = n >= kParallelPoints;
}

void FluidSolver::set_external_state(double time, std::span<const Vec> positions,
                                     std::span<const Vec> velocities,
                                     std::span<const Vec> accelerations) {
    const std::size_t n = static_cast<std::size_t>(ng_ - n_wall_);
    if (positions.size() != n || velocities.size() != n || accelerations.size() != n) {
        throw core::Error("fluid: external ghost state has " + std::to_string(positions.size()) +
                          " entries, expected " + std::to_string(n));
    }
    external_time_ = time;
    for (std::size_t k = 0; k < n; ++k) {
        gx_ref_[n_wall_ + k] = positions[k];
        gv_ref_[n_wall_ + k] = velocities[k];
        ga_ref_[n_wall_ + k] = accelerations[k];
    }
}

std::span<const Vec> FluidSolver::external_reactions() const {
    return std::span<const Vec>(greaction_).subspan(n_wall_);
}
std::span<const Vec> FluidSolver::external_impulses() const {
    return std::span<const Vec>(gimpulse_).subspan(n_wall_);
}
std::span<const double> FluidSolver::external_pressures() const {
    return std::span<const double>(gp_).subspan(n_wall_);
}
void FluidSolver::reset_external_impulses() {
    for (auto& impulse : gimpulse_) {
        impulse.setZero();
    }
}

void FluidSolver::update_ghost_kinematics(double t) {
    const Vec d = motion_.displacement(t);
    const Vec u = motion_.velocity(t);
    const Vec a = motion_.acceleration(t);
    for (Index s = 0; s < n_wall_; ++s) {
        if (gkind_[s] == GhostKind::moving_wall) {
            gx_[s] = gx_ref_[s] + d;
            gv_[s] = u;
            ga_[s] = a;
        } else {
            gx_[s] = gx_ref_[s];
            gv_[s].setZero();
            ga_[s].setZero();
        }
    }
    const double tau = t - external_time_;
    for (Index s = n_wall_; s < ng_; ++s) {
        gx_[s] = gx_ref_[s] + gv_ref_[s] * tau + 0.5 * tau * tau * ga_ref_[s];
        gv_[s] = gv_ref_[s] + ga_ref_[s] * tau;
        ga_[s] = ga_ref_[s];
    }
}

// The fluid arrays in Z-order over cells of h, so that the neighbours of a particle lie in a
// small window of memory at any number of particles. Every per-fluid-particle array that
// outlives a step is permuted here; the others (x_start_, the combined point arrays, the
// lists) are rebuilt from them before they are read. The order depends on the positions only,
// so it is the same for any number of threads.
void FluidSolver::sort_particles() {
    Box box = params_.domain;
    const double margin = 2.0 * (support_ + skin_);
    box.lower.array() -= margin;
    box.upper.array() += margin;
    core::morton_order(x_, box, h_, sort_order_, sort_keys_);
    const std::span<const Index> order = sort_order_;
    if (std::is_sorted(order.begin(), order.end())) {
        return; // already in this order
    }
    core::apply_permutation(order, x_, sort_vec_);
    core::apply_permutation(order, v_, sort_vec_);
    core::apply_permutation(order, dvdt_, sort_vec_);
    core::apply_permutation(order, rho_, sort_double_);
    core::apply_permutation(order, p_, sort_double_);
    core::apply_permutation(order, m_, sort_double_);
    core::apply_permutation(order, drhodt_, sort_double_);
    core::apply_permutation(order, tau_, sort_mat_);
    core::apply_permutation(order, id_, sort_id_);
    candidates_valid_ = false;
    ++sorts_;
}

void FluidSolver::find_neighbours() {
    const Index n = nf_ + ng_;
    all_x_.resize(n);
    origin_.resize(n);
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        all_x_[i] = x_[i];
        origin_[i] = i;
    }
    for (Index s = 0; s < ng_; ++s) {
        all_x_[nf_ + s] = gx_[s];
        origin_[nf_ + s] = nf_ + s;
    }
    if (params_.periodic_x) {
        const double lower = params_.periodic_lower;
        const double length = params_.periodic_length;
        for (Index k = 0; k < n; ++k) {
            const Vec x = all_x_[k];
            if (x(0) < lower + support_) {
                all_x_.push_back(x + length * Vec::UnitX());
                origin_.push_back(k);
            } else if (x(0) >= lower + length - support_) {
                all_x_.push_back(x - length * Vec::UnitX());
                origin_.push_back(k);
            }
        }
    }
    const double search_radius = support_ + skin_;
    if (!cells_) {
        Box box = params_.domain;
        const double margin = 2.0 * search_radius;
        box.lower.array() -= margin;
        box.upper.array() += margin;
        cells_ = std::make_unique<core::CellList>(box, search_radius);
    }
    // Candidate pairs within support + skin (a Verlet list), searched again only when a point
    // has moved by more than 0.45 skin since the last search: then every pair now within the
    // support was a candidate (|x_IJ| grew or shrank by less than 0.9 skin).
    bool search = params_.periodic_x || !candidates_valid_ || candidate_x_.size() != all_x_.size();
    if (!search) {
        double moved2 = 0.0;
#pragma omp parallel for if (parallel_) schedule(static) reduction(max : moved2)
        for (Index k = 0; k < n; ++k) {
            moved2 = std::max(moved2, core::squared_distance(all_x_[k], candidate_x_[k]));
        }
        const double limit = 0.45 * skin_;
        search = !(moved2 < limit * limit);
    }
    if (search) {
        cells_->build(all_x_);
        // Lists in cell-visit order (not ascending): the fluid is in Z-order, not in the
        // cell list's order, and sorting each list would cost several times the search.
        cells_->query(std::span<const Vec>(all_x_.data(), static_cast<std::size_t>(n)),
                      search_radius, true, candidates_, false);
        candidate_x_.assign(all_x_.begin(), all_x_.end());
        candidates_valid_ = true;
        ++neighbour_searches_;
    }

    // The neighbour list proper: candidates with |x_IJ| < support (the same test as the cell
    // list's, so the lists are those of a fresh search, in the same order), and the
    // kernel weight of every listed pair, computed once per evaluation. Ghost rows keep only
    // their fluid neighbours unless a ghost-ghost sum needs the others (own-kind shape tensors,
    // side axes of one-sided ghosts).
    const double support2 = support_ * support_;
    const bool ghost_pairs = params_.ghost_shape == GhostShape::own_kind ||
                             (params_.one_sided_external && ng_ > n_wall_);
    // Two passes over the candidates, with no candidate-sized buffers: pass 1 counts the kept
    // candidates of each row (the CSR offsets), pass 2 recomputes the same test and writes the
    // kept indices and their weights straight into the CSR rows. Per listed pair and
    // evaluation that streams 8 bytes per candidate (its index, twice) and 12 per pair (index
    // and weight, written once), against 16 and 24 with kept/r2 copies and a copy pass.
    const Index* const candidate = candidates_.indices.data();
    const Index* const candidate_offset = candidates_.offsets.data();
    const Vec* const x = all_x_.data();
    const Index* const origin = origin_.data();
    const Index n_fluid = nf_;
    neighbours_.offsets.resize(static_cast<std::size_t>(n) + 1);
    neighbours_.offsets[0] = 0;
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Vec xi = x[i];
        Index count = 0;
        if (i < n_fluid || ghost_pairs) {
#pragma omp simd reduction(+ : count)
            for (Index q = candidate_offset[i]; q < candidate_offset[i + 1]; ++q) {
                count += core::squared_distance(x[candidate[q]], xi) < support2;
            }
        } else {
            for (Index q = candidate_offset[i]; q < candidate_offset[i + 1]; ++q) {
                const Index k = candidate[q];
                count += (core::squared_distance(x[k], xi) < support2) & (origin[k] < n_fluid);
            }
        }
        neighbours_.offsets[i + 1] = count;
    }
    for (Index i = 0; i < n; ++i) {
        neighbours_.offsets[i + 1] += neighbours_.offsets[i];
    }
    neighbours_.indices.resize(static_cast<std::size_t>(neighbours_.offsets[n]));
    pair_w_.resize(neighbours_.indices.size());
    Index* const listed = neighbours_.indices.data();
    double* const weight = pair_w_.data();
    const Index* const offset = neighbours_.offsets.data();
    // Pass 2: chunks of a row's candidates are compacted in small stack buffers (branch-free:
    // the cursor advances by the test), then copied to the row with their weights, an exp
    // per pair in a vectorised loop. A row whose count differs from pass 1 (impossible unless
    // the compiler evaluates the same expression differently twice) is reported, not written
    // out of bounds.
    constexpr Index kChunk = 128;
    bool mismatch = false;
#pragma omp parallel for if (parallel_) schedule(static) reduction(|| : mismatch)
    for (Index i = 0; i < n; ++i) {
        const Vec xi = x[i];
        const bool fluid_row = i < n_fluid || ghost_pairs;
        Index out = offset[i];
        for (Index q0 = candidate_offset[i]; q0 < candidate_offset[i + 1]; q0 += kChunk) {
            const Index q1 = std::min(q0 + kChunk, candidate_offset[i + 1]);
            Index kept[kChunk];
            double r2[kChunk];
            Index m = 0;
            for (Index q = q0; q < q1; ++q) {
                const Index k = candidate[q];
                const double d2 = core::squared_distance(x[k], xi);
                kept[m] = k;
                r2[m] = d2;
                m += (d2 < support2) & (fluid_row | (origin[k] < n_fluid));
            }
            if (m > offset[i + 1] - out) {
                mismatch = true;
                m = offset[i + 1] - out;
            }
#pragma omp simd
            for (Index c = 0; c < m; ++c) {
                listed[out + c] = kept[c];
                weight[out + c] = kernel_.value_squared_in_support(r2[c]);
            }
            out += m;
        }
        mismatch = mismatch || out != offset[i + 1];
    }
    if (mismatch) {
        throw core::SimulationError("fluid: the neighbour filter counted a different number of "
                                    "pairs in its two passes (inconsistent floating-point "
                                    "evaluation; build without -ffast-math)");
    }
    blocked_pairs_ = 0;
    if (params_.one_sided_external && ng_ > n_wall_) {
        compute_side_axes();
        block_cross_pairs();
    }
}

// Side axis of each external ghost: the eigenvector of the smallest eigenvalue of
// sum_J w (x_J - x_s)(x_J - x_s)^T over its external-ghost neighbours, i.e. the thin direction
// of the solid around it (the normal of a plate, for surface and inner particles alike). Its
// sign is arbitrary: it only labels the two sides.
void FluidSolver::compute_side_axes() {
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index s = n_wall_; s < ng_; ++s) {
        const Index i = nf_ + s;
        Mat spread = Mat::Zero();
        int count = 0;
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index o = origin_[neighbours_.indices[q]];
            if (o < nf_ || gkind_[o - nf_] != GhostKind::external) {
                continue;
            }
            const Vec xsj = all_x_[neighbours_.indices[q]] - all_x_[i];
            spread += pair_w_[q] * (xsj * xsj.transpose());
            ++count;
        }
        if (count < core::kDim) {
            gaxis_[s].setZero(); // isolated ghost: no side split
            continue;
        }
        Eigen::SelfAdjointEigenSolver<Mat> eigen;
        eigen.computeDirect(spread);
        gaxis_[s] = eigen.eigenvectors().col(0).normalized();
    }
}

// A fluid pair (I, J) is blocked when an external ghost s, a neighbour of I, lies within
// 0.6 of its spacing V_s^(1/d) of the segment I-J with I and J strictly on opposite sides of
// its axis. A segment crossing a lattice row of spacing dx passes within dx/2 of one of its
// points, so no pair crosses a plate of one or more rows. Flags found from either end are made
// symmetric, and a blocked pair gets weight 0 (it drops out of every sum).
void FluidSolver::block_cross_pairs() {
    constexpr double kBlockRadius = 0.6; // > 1/2: a crossing segment passes within dx/2
    pair_blocked_.assign(neighbours_.indices.size(), 0);
#pragma omp parallel for if (parallel_) schedule(dynamic, 64)
    for (Index i = 0; i < nf_; ++i) {
        const Index begin = neighbours_.offsets[i];
        const Index end = neighbours_.offsets[i + 1];
        bool near_solid = false;
        for (Index q = begin; q < end && !near_solid; ++q) {
            const Index o = origin_[neighbours_.indices[q]];
            near_solid = o >= nf_ && gkind_[o - nf_] == GhostKind::external;
        }
        if (!near_solid) {
            continue;
        }
        const Vec xi = all_x_[i];
        for (Index q = begin; q < end; ++q) {
            const Index k = neighbours_.indices[q];
            if (origin_[k] >= nf_) {
                continue;
            }
            const Vec xij = all_x_[k] - xi;
            const double length2 = xij.squaredNorm();
            for (Index r = begin; r < end; ++r) {
                const Index ks = neighbours_.indices[r];
                const Index o = origin_[ks];
                if (o < nf_ || gkind_[o - nf_] != GhostKind::external) {
                    continue;
                }
                const Vec& n = gaxis_[o - nf_];
                const Vec xis = all_x_[ks] - xi;
                const double side_i = -xis.dot(n);
                const double side_j = (xij - xis).dot(n);
                if (!((side_i > 0.0 && side_j < 0.0) || (side_i < 0.0 && side_j > 0.0))) {
                    continue;
                }
                const double t = length2 > 0.0 ? std::clamp(xis.dot(xij) / length2, 0.0, 1.0) : 0.0;
                const double radius = kBlockRadius * std::pow(gvol_[o - nf_], 1.0 / core::kDim);
                if ((t * xij - xis).squaredNorm() < radius * radius) {
                    pair_blocked_[q] = 1;
                    break;
                }
            }
        }
    }
    Index blocked = 0;
    for (Index i = 0; i < nf_; ++i) {
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            if (!pair_blocked_[q]) {
                continue;
            }
            const Index j = origin_[neighbours_.indices[q]];
            for (Index r = neighbours_.offsets[j]; r < neighbours_.offsets[j + 1]; ++r) {
                if (origin_[neighbours_.indices[r]] == i) {
                    pair_blocked_[r] = 1;
                }
            }
        }
    }
    for (Index i = 0; i < nf_; ++i) {
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            if (pair_blocked_[q]) {
                pair_w_[q] = 0.0;
                ++blocked;
            }
        }
    }
    blocked_pairs_ = blocked / 2;
}

const Mat& FluidSolver::sigma_minv_seen(Index a, Index b, const Vec& xab) const {
    if (!params_.one_sided_external || a < nf_ || b >= nf_ ||
        gkind_[a - nf_] != GhostKind::external) {
        return sigma_minv_[a];
    }
    // b (fluid) on the + side of ghost a: (x_b - x_a) . n_a > 0.
    return xab.dot(gaxis_[a - nf_]) > 0.0 ? gsigma_plus_[a - nf_] : gsigma_minus_[a - nf_];
}

Vec FluidSolver::pair_force(Index a, Index b, const Vec& xab, double w) const {
    // xab is exactly -xba (IEEE subtraction), so the side tests of the two orders agree and
    // f_ab = -f_ba holds bit for bit with one-sided ghost pressures too.
    Vec f = params_.one_sided_external
                ? Vec((sigma_minv_seen(a, b, xab) + sigma_minv_seen(b, a, -xab)) * xab)
                : Vec((sigma_minv_[a] + sigma_minv_[b]) * xab);
    const Mat minv_sum = minv_[a] + minv_[b];
    if (artificial_viscosity_scale_ > 0.0) {
        // pi_IJ of (2-27) without a branch (0 for receding pairs: adds an exact zero);
        // alpha h c0 rho0 pi_IJ is the coefficient of (2-26).
        const double vx = (cont_v_[b] - cont_v_[a]).dot(xab);
        const double pi = std::min(vx, 0.0) / (xab.squaredNorm() + 0.01 * h_ * h_);
        const double coefficient = artificial_viscosity_scale_ * pi;
        f += (coefficient * 0.5) * (minv_sum * xab);
    }
    if (laplacian_viscosity_) {
        // mu lap(v) as a pair sum: lap v ~ sum_J w (v_J - v_I) tr(M_I^-1 + M_J^-1) / d V_J,
        // exact for a quadratic field on a full isotropic lattice (M = m0 I: 2 / m0).
        f += (params_.viscosity * minv_sum.trace() / core::kDim) * (visc_v_[b] - visc_v_[a]);
    }
    f *= vol_[a] * vol_[b] * w;
    if (sph_pressure_) {
        f += sph_pressure_force(a, b, xab);
    }
    if (artificial_stress_on_ && (artificial_stress_[a] > 0.0 || artificial_stress_[b] > 0.0)) {
        f += artificial_stress_force(a, b, xab, w);
    }
    return f;
}

double FluidSolver::pressure_over_density2_seen(Index a, Index b, const Vec& xab) const {
    if (!params_.one_sided_external || a < nf_ || b >= nf_ ||
        gkind_[a - nf_] != GhostKind::external) {
        return p_over_rho2_[a];
    }
    return xab.dot(gaxis_[a - nf_]) > 0.0 ? gp_over_rho2_plus_[a - nf_]
                                          : gp_over_rho2_minus_[a - nf_];
}

// Textbook SPH pressure force on a from b (Monaghan 1992), x_ab = x_b - x_a:
//   f_ab = -m_a m_b (p_a / rho_a^2 + p_b / rho_b^2) grad_a W_ab,
//   grad_a W_ab = (-dW/dr / r) x_ab                                              [N/m in 2D]
// Antisymmetric like the ULPH pair force (grad_a W_ab = -grad_b W_ba).
Vec FluidSolver::sph_pressure_force(Index a, Index b, const Vec& xab) const {
    const double r = xab.norm();
    if (!(r > 0.0)) {
        return Vec::Zero();
    }
    const double gradient_factor = -kernel_.derivative(r) / r;
    const double p_over_rho2 =
        pressure_over_density2_seen(a, b, xab) + pressure_over_density2_seen(b, a, -xab);
    return (-mass_all_[a] * mass_all_[b] * p_over_rho2 * gradient_factor) * xab;
}

// Artificial stress of the pair (Monaghan 2000) in the form of the pressure gradient in use;
// the ghosts' R is from their two-sided pressure (2-42).
Vec FluidSolver::artificial_stress_force(Index a, Index b, const Vec& xab, double w) const {
    const double phi_n = artificial_stress_weight(w, w_dx_, params_.artificial_stress_exponent);
    if (!sph_pressure_) {
        return ulph_artificial_stress_force(vol_[a], vol_[b], w, phi_n, artificial_stress_[a],
                                            minv_[a], artificial_stress_[b], minv_[b], xab);
    }
    const double r = xab.norm();
    if (!(r > 0.0)) {
        return Vec::Zero();
    }
    return sph_artificial_stress_force(mass_all_[a], mass_all_[b], artificial_stress_[a],
                                       artificial_stress_[b], phi_n, -kernel_.derivative(r) / r,
                                       xab);
}

namespace {

// What the plain pair force reads (no periodic images, so point k is particle k; no one-sided
// ghosts, SPH pressure or artificial stress), as raw pointers the compiler can keep in
// registers across a row.
struct PlainPairData {
    const Vec* x;
    const Mat* sigma_minv;
    const Mat* minv;
    const Vec* cont_v;
    const Vec* visc_v;
    const double* vol;
    double av_scale;  // alpha h c0 rho0
    double av_eps;    // 0.01 h^2
    double viscosity; // mu
};

// std::min(a, b) = (b < a) ? b : a as a min instruction: GCC compiles std::min(vx, 0.0) of the
// artificial viscosity to a conditional jump, mispredicted for about every other pair
// (approaching and receding neighbours alternate). Same value, signed zeros and NaNs included.
[[gnu::always_inline]] inline double min_no_branch(double a, double b) {
#if defined(__SSE2__)
    return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
    return std::min(a, b);
#endif
}

// FluidSolver::pair_force for the plain case, the same operations in the same order (the same
// bits), with the optional terms chosen at compile time.
template <bool kArtificialViscosity, bool kLaplacian>
[[gnu::always_inline]] inline Vec plain_pair_force(const PlainPairData& d, Index a, Index b,
                                                   const Vec& xab, double w) {
    Vec f = (d.sigma_minv[a] + d.sigma_minv[b]) * xab;
    const Mat minv_sum = d.minv[a] + d.minv[b];
    if constexpr (kArtificialViscosity) {
        const double vx = (d.cont_v[b] - d.cont_v[a]).dot(xab);
        const double pi = min_no_branch(vx, 0.0) / (xab.squaredNorm() + d.av_eps);
        const double coefficient = d.av_scale * pi;
        f += (coefficient * 0.5) * (minv_sum * xab);
    }
    if constexpr (kLaplacian) {
        f += (d.viscosity * minv_sum.trace() / core::kDim) * (d.visc_v[b] - d.visc_v[a]);
    }
    f *= d.vol[a] * d.vol[b] * w;
    return f;
}

} // namespace

// The momentum pass and the ghost reactions with the plain pair force (evaluate_at): the same
// sums in the same order as the general loops, without the origin_ indirection (origin_[k] ==
// k without periodic images) and without run-time switches inside the pair loop.
template <bool kArtificialViscosity, bool kLaplacian>
void FluidSolver::plain_force_passes(const Vec& g) {
    const PlainPairData d{all_x_.data(),
                          sigma_minv_.data(),
                          minv_.data(),
                          cont_v_.data(),
                          visc_v_.data(),
                          vol_.data(),
                          artificial_viscosity_scale_,
                          0.01 * h_ * h_,
                          params_.viscosity};
    const Index* offsets = neighbours_.offsets.data();
    const Index* indices = neighbours_.indices.data();
    const double* weights = pair_w_.data();
    const Index nf = nf_;
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf; ++i) {
        const Vec xi = d.x[i];
        Vec force = Vec::Zero();
        for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
            const Index k = indices[q];
            force += plain_pair_force<kArtificialViscosity, kLaplacian>(d, i, k, d.x[k] - xi,
                                                                        weights[q]);
        }
        dvdt_[i] = force / m_[i] + g;
    }
#pragma omp parallel for if (parallel_) schedule(dynamic, 64)
    for (Index s = 0; s < ng_; ++s) {
        const Index i = nf + s;
        const Vec xi = d.x[i];
        Vec force = Vec::Zero();
        for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
            const Index k = indices[q];
            if (k < nf) {
                force += plain_pair_force<kArtificialViscosity, kLaplacian>(d, i, k, d.x[k] - xi,
                                                                            weights[q]);
            }
        }
        greaction_[s] = force;
    }
}

// The fused shape-tensor / velocity-gradient / divergence pass of evaluate_at over the fluid
// rows; returns the number of shape-tensor fallbacks. kImages: periodic images present (point
// k stands for particle origin_[k]; otherwise origin_[k] == k and the lookup is skipped).
template <bool kImages, bool kVelocityGradient> Index FluidSolver::shape_pass(double p_in_stress) {
    const double mu = params_.viscosity;
    const Index* offsets = neighbours_.offsets.data();
    const Index* indices = neighbours_.indices.data();
    const double* weights = pair_w_.data();
    const Index* origin = origin_.data();
    const Vec* x = all_x_.data();
    const Vec* cont_v = cont_v_.data();
    const Vec* visc_v = visc_v_.data();
    const double* vol = vol_.data();
    Index fallbacks = 0;
#pragma omp parallel for if (parallel_) schedule(static) reduction(+ : fallbacks)
    for (Index i = 0; i < nf_; ++i) {
        Mat shape = Mat::Zero();
        Mat visc_sum = Mat::Zero();
        Mat cont_sum = Mat::Zero();
        const Vec xi = x[i];
        const Vec vi = v_[i];
        const Index begin = offsets[i];
        const Index end = offsets[i + 1];
        for (Index q = begin; q < end; ++q) {
            const Index k = indices[q];
            const Index o = kImages ? origin[k] : k;
            const Vec xij = x[k] - xi;
            const double wv = weights[q] * vol[o];
            shape += wv * (xij * xij.transpose());
            cont_sum += (wv * (cont_v[o] - vi)) * xij.transpose();
            if constexpr (kVelocityGradient) {
                visc_sum += (wv * (visc_v[o] - vi)) * xij.transpose();
            }
        }
        const ShapeInverse inv = invert_shape_tensor(
            shape, static_cast<int>(end - begin), params_.min_neighbours, params_.rcond_min, m0_);
        minv_[i] = inv.inverse;
        fallbacks += inv.fallback ? 1 : 0;
        const double div_v = (inv.inverse.array() * cont_sum.array()).sum();
        drhodt_[i] = -rho_[i] * div_v;
        if constexpr (kVelocityGradient) {
            const Mat eps_dot = strain_rate(visc_sum * inv.inverse);
            tau_[i] = 2.0 * mu * eps_dot;
            sigma_minv_[i] = newtonian_stress(p_in_stress * p_[i], mu, eps_dot) * inv.inverse;
        } else {
            sigma_minv_[i] = (-p_in_stress * p_[i]) * inv.inverse;
        }
    }
    return fallbacks;
}

void FluidSolver::evaluate_rates() {
    evaluate_at(time_);
}

void FluidSolver::evaluate_at(double t) {
    update_ghost_kinematics(t);
    find_neighbours();
    const double rho0 = params_.rest_density;
    const double c0 = params_.sound_speed;
    const double gamma = params_.gamma;
    const double mu = params_.viscosity;

#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        vol_[i] = m_[i] / rho_[i];
        mass_all_[i] = m_[i];
        visc_v_[i] = v_[i];
        cont_v_[i] = v_[i];
        p_over_rho2_[i] = p_[i] / (rho_[i] * rho_[i]);
        if (artificial_stress_on_) {
            const double r = artificial_stress(p_[i], params_.artificial_stress);
            artificial_stress_[i] = sph_pressure_ ? r / (rho_[i] * rho_[i]) : r;
        }
    }
    // The pressure enters sigma M^-1 of the ULPH pair force, or (sph) only the SPH term.
    const double p_in_stress = sph_pressure_ ? 0.0 : 1.0;

    // Ghost shape tensors from ghosts of their own group only (rigid walls: once).
    const bool walls_done = wall_shape_ready_;
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index s = 0; s < ng_; ++s) {
        if (walls_done && ggroup_[s] == kWallGroup) {
            continue;
        }
        const Index i = nf_ + s;
        if (params_.ghost_shape == GhostShape::lattice) {
            minv_[i] = Mat::Identity() / m0_;
            continue;
        }
        Mat shape = Mat::Zero();
        int count = 0;
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            if (o < nf_ || ggroup_[o - nf_] != ggroup_[s]) {
                continue;
            }
            const Vec xij = all_x_[k] - all_x_[i];
            shape += (pair_w_[q] * gvol_[o - nf_]) * (xij * xij.transpose());
            ++count;
        }
        minv_[i] = invert_shape_tensor(shape, count, params_.min_neighbours, params_.rcond_min, m0_)
                       .inverse;
    }
    wall_shape_ready_ = true;

    // Ghost pressure (2-42), density (inverse EOS), mass (2-45), velocities (2-40/2-41).
    const Vec g = params_.gravity;
#pragma omp parallel for if (parallel_) schedule(dynamic, 64)
    for (Index s = 0; s < ng_; ++s) {
        const Index i = nf_ + s;
        double sum_w = 0.0;
        double sum_pw = 0.0;
        Vec sum_rho_xw = Vec::Zero();
        Vec sum_vw = Vec::Zero();
        // One-sided sums (2-42) over the fluid on the + side of the ghost's axis.
        const bool split = params_.one_sided_external && gkind_[s] == GhostKind::external;
        double plus_w = 0.0;
        double plus_pw = 0.0;
        Vec plus_rho_xw = Vec::Zero();
        double minus_w = 0.0;
        double minus_pw = 0.0;
        Vec minus_rho_xw = Vec::Zero();
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            if (o >= nf_) {
                continue;
            }
            const Vec xsf = all_x_[k] - all_x_[i];
            const double w = pair_w_[q];
            sum_w += w;
            sum_pw += p_[o] * w;
            sum_rho_xw += (rho_[o] * w) * xsf;
            sum_vw += w * v_[o];
            if (split && xsf.dot(gaxis_[s]) > 0.0) {
                plus_w += w;
                plus_pw += p_[o] * w;
                plus_rho_xw += (rho_[o] * w) * xsf;
            } else if (split) {
                minus_w += w;
                minus_pw += p_[o] * w;
                minus_rho_xw += (rho_[o] * w) * xsf;
            }
        }
        const auto ghost_pressure = [&](double w_sum, double pw_sum, const Vec& rho_xw_sum) {
            const double value = wall_pressure(pw_sum, rho_xw_sum, w_sum, g, ga_[s]);
            return params_.clamp_negative_wall_pressure ? std::max(value, 0.0) : value;
        };
        const double p = ghost_pressure(sum_w, sum_pw, sum_rho_xw);
        if (split) {
            gp_plus_[s] = ghost_pressure(plus_w, plus_pw, plus_rho_xw);
            gp_minus_[s] = ghost_pressure(minus_w, minus_pw, minus_rho_xw);
            gsigma_plus_[s] = (-p_in_stress * gp_plus_[s]) * minv_[i];
            gsigma_minus_[s] = (-p_in_stress * gp_minus_[s]) * minv_[i];
            const double rho_plus = tait_density(gp_plus_[s], rho0, c0, gamma);
            const double rho_minus = tait_density(gp_minus_[s], rho0, c0, gamma);
            gp_over_rho2_plus_[s] = gp_plus_[s] / (rho_plus * rho_plus);
            gp_over_rho2_minus_[s] = gp_minus_[s] / (rho_minus * rho_minus);
        }
        gp_[s] = p;
        grho_[s] = tait_density(p, rho0, c0, gamma);
        gm_[s] = grho_[s] * gvol_[s];
        p_over_rho2_[i] = p / (grho_[s] * grho_[s]);
        if (artificial_stress_on_) {
            const double r = artificial_stress(p, params_.artificial_stress);
            artificial_stress_[i] = sph_pressure_ ? r / (grho_[s] * grho_[s]) : r;
        }
        const Vec v_tilde = sum_w > 0.0 ? Vec(sum_vw / sum_w) : gv_[s];
        gvisc_[s] = gno_slip_[s] ? no_slip_velocity(gv_[s], v_tilde) : v_tilde;
        visc_v_[i] = gvisc_[s];
        cont_v_[i] = gv_[s];
        vol_[i] = gvol_[s];
        mass_all_[i] = gm_[s];
        sigma_minv_[i] = (-p_in_stress * p) * minv_[i];
    }

    // One pass over the neighbours of each fluid particle: shape tensor (2-15), and the sums
    // D = sum_J w V_J (v_J - v_I) x_IJ^T of the velocity gradient (2-25) and of the divergence
    // in the continuity equation (2-16), so that grad v = D M^-1 (M^-1 is symmetric) and
    // div v = sum_ab (M^-1)_ab D_ab, once M^-1 is known.
    const bool need_velocity_gradient = !laplacian_viscosity_ && mu > 0.0;
    const bool images = params_.periodic_x;
    Index fallbacks = 0;
    if (images) {
        fallbacks = need_velocity_gradient ? shape_pass<true, true>(p_in_stress)
                                           : shape_pass<true, false>(p_in_stress);
    } else {
        fallbacks = need_velocity_gradient ? shape_pass<false, true>(p_in_stress)
                                           : shape_pass<false, false>(p_in_stress);
    }
    fallbacks_ = fallbacks;

    // No-slip ghosts carry the wall shear stress: Shepard average of the fluid viscous
    // stress (without it the stress would jump to zero at the wall and the divergence in
    // (2-28) would see no wall friction). Free-slip ghosts keep sigma_s = -p_s I.
    if (mu > 0.0 && !laplacian_viscosity_) {
#pragma omp parallel for if (parallel_) schedule(static)
        for (Index s = 0; s < ng_; ++s) {
            if (!gno_slip_[s]) {
                continue;
            }
            const Index i = nf_ + s;
            double sum_w = 0.0;
            Mat sum_tau = Mat::Zero();
            for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
                const Index k = neighbours_.indices[q];
                const Index o = origin_[k];
                if (o >= nf_) {
                    continue;
                }
                const double w = pair_w_[q];
                sum_w += w;
                sum_tau += w * tau_[o];
            }
            if (sum_w > 0.0) {
                const Mat shear = sum_tau / sum_w;
                sigma_minv_[i] = (shear - (p_in_stress * gp_[s]) * Mat::Identity()) * minv_[i];
                gsigma_plus_[s] =
                    (shear - (p_in_stress * gp_plus_[s]) * Mat::Identity()) * minv_[i];
                gsigma_minus_[s] =
                    (shear - (p_in_stress * gp_minus_[s]) * Mat::Identity()) * minv_[i];
            }
        }
    }

    // Momentum (2-28) as a sum of antisymmetric pair forces.
    if (!params_.periodic_x && !params_.one_sided_external && !sph_pressure_ &&
        !artificial_stress_on_) {
        const bool av = artificial_viscosity_scale_ > 0.0;
        if (av && laplacian_viscosity_) {
            plain_force_passes<true, true>(g);
        } else if (av) {
            plain_force_passes<true, false>(g);
        } else if (laplacian_viscosity_) {
            plain_force_passes<false, true>(g);
        } else {
            plain_force_passes<false, false>(g);
        }
        return;
    }
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        Vec force = Vec::Zero();
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            force += pair_force(i, origin_[k], all_x_[k] - all_x_[i], pair_w_[q]);
        }
        dvdt_[i] = force / m_[i] + g;
    }

    // Reaction on every ghost: sum over its fluid neighbours of f_sI = -f_Is.
#pragma omp parallel for if (parallel_) schedule(dynamic, 64)
    for (Index s = 0; s < ng_; ++s) {
        const Index i = nf_ + s;
        Vec force = Vec::Zero();
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            if (o < nf_) {
                force += pair_force(i, o, all_x_[k] - all_x_[i], pair_w_[q]);
            }
        }
        greaction_[s] = force;
    }
}

void FluidSolver::wrap_periodic() {
    if (!params_.periodic_x) {
        return;
    }
    const double lower = params_.periodic_lower;
    const double length = params_.periodic_length;
    for (Index i = 0; i < nf_; ++i) {
        if (x_[i](0) < lower) {
            x_[i](0) += length;
        } else if (x_[i](0) >= lower + length) {
            x_[i](0) -= length;
        }
    }
}

void FluidSolver::guard_walls(double t) {
    if (!params_.guard_walls) {
        return;
    }
    const Vec offset = motion_.displacement(t);
    const Vec wall_velocity = motion_.velocity(t);
    const Vec lower = params_.guard_box.lower + offset;
    const Vec upper = params_.guard_box.upper + offset;
    for (Index i = 0; i < nf_; ++i) {
        for (int d = 0; d < core::kDim; ++d) {
            if (d == 0 && params_.periodic_x) {
                continue;
            }
            if (x_[i](d) < lower(d)) {
                guard_depth_ = std::max(guard_depth_, lower(d) - x_[i](d));
                x_[i](d) = 2.0 * lower(d) - x_[i](d);
                v_[i](d) = wall_velocity(d);
                ++guard_events_;
            } else if ((d != core::kVertical || params_.guard_top) && x_[i](d) > upper(d)) {
                guard_depth_ = std::max(guard_depth_, x_[i](d) - upper(d));
                x_[i](d) = 2.0 * upper(d) - x_[i](d);
                v_[i](d) = wall_velocity(d);
                ++guard_events_;
            }
        }
    }
}

// Solid guard (FluidParameters::guard_solid): fluid particles whose centre ended the step inside
// the solid (c > 1/2, solid_guard_correction) are put back out. Their candidate ghosts are the
// external ghosts of their row in the corrector's neighbour list (support 3 h = 3.6 dx_f, far
// more than the guard kernel's 3.6 dx_s plus the motion of half a step), at the ghosts'
// positions at time t. The momentum a particle loses, m (v' - v), is given to those ghosts
// as the impulse -m (v' - v) split by their weights V_s W_s / c; it enters external_impulses()
// when the step succeeds.
void FluidSolver::guard_solid(double t) {
    if (!params_.guard_solid || ng_ == n_wall_) {
        return;
    }
    update_ghost_kinematics(t);
    Index hits = 0;
#pragma omp parallel for if (parallel_) schedule(dynamic, 64) reduction(+ : hits)
    for (Index i = 0; i < nf_; ++i) {
        guard_hit_[i] = 0;
        const auto fraction_at = [&](const Vec& x) {
            SolidFraction sum;
            for_each_external_neighbour(i, [&](Index s, const Vec& position) {
                add_solid_particle(sum, solid_kernel_, x, position, gvol_[s], gv_[s]);
            });
            return sum;
        };
        const SolidFraction c = fraction_at(x_[i]);
        if (!(c.fraction > 0.5)) {
            continue;
        }
        SolidGuardCorrection correction = solid_guard_correction(x_[i], v_[i], c, solid_spacing_);
        // The first-order mirror can fall short at a corner: at most three more steps out.
        for (int iteration = 0; iteration < 3; ++iteration) {
            const SolidFraction again = fraction_at(correction.position);
            if (!(again.fraction > 0.5)) {
                break;
            }
            const SolidGuardCorrection further = solid_guard_correction(
                correction.position, correction.velocity, again, solid_spacing_);
            correction.position = further.position;
            correction.velocity = further.velocity;
        }
        guard_correction_[i] = correction;
        guard_hit_[i] = 1;
        ++hits;
    }
    if (hits == 0) {
        return;
    }
    // Serial, in particle order (deterministic sums into the ghosts' impulses).
    for (Index i = 0; i < nf_; ++i) {
        if (!guard_hit_[i]) {
            continue;
        }
        const Vec loss = m_[i] * (guard_correction_[i].velocity - v_[i]);
        double weight_sum = 0.0;
        for (int pass = 0; pass < 2; ++pass) {
            for_each_external_neighbour(i, [&](Index s, const Vec& position) {
                const double w = gvol_[s] * solid_kernel_.value((x_[i] - position).norm());
                if (pass == 0) {
                    weight_sum += w;
                } else if (weight_sum > 0.0) {
                    guard_impulse_[s] -= (w / weight_sum) * loss;
                }
            });
        }
        const double moved = (guard_correction_[i].position - x_[i]).norm();
        solid_guard_max_depth_ = std::max(solid_guard_max_depth_, 0.5 * moved);
        x_[i] = guard_correction_[i].position;
        v_[i] = guard_correction_[i].velocity;
        ++solid_guard_events_;
    }
}

void FluidSolver::update_pressure() {
    const double rho0 = params_.rest_density;
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        if (params_.clamp_negative_pressure) {
            // No tension: a density below rest has no meaning (and no restoring force), so it
            // is reset to rho0; otherwise stretched surface particles drift to collapse.
            rho_[i] = std::max(rho_[i], rho0);
        }
        p_[i] = tait_pressure(rho_[i], rho0, params_.sound_speed, params_.gamma);
    }
}

void FluidSolver::step(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt)) {
        throw core::SimulationError("fluid: t = " + std::to_string(time_) +
                                    " s: invalid time step " + std::to_string(dt));
    }
    if (params_.sort_interval > 0 && step_ > 0 && step_ % params_.sort_interval == 0) {
        sort_particles();
    }
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        x_start_[i] = x_[i];
        v_start_[i] = v_[i];
        rho_start_[i] = rho_[i];
    }
    try {
        // Predictor (2-47).
        evaluate_at(time_);
#pragma omp parallel for if (parallel_) schedule(static)
        for (Index i = 0; i < nf_; ++i) {
            rho_[i] = rho_start_[i] + 0.5 * dt * drhodt_[i];
            v_[i] = v_start_[i] + 0.5 * dt * dvdt_[i];
            x_[i] = x_start_[i] + 0.5 * dt * v_[i];
        }
        wrap_periodic();
        update_pressure();
        const Index predictor_failure = find_failure();
        if (predictor_failure >= 0) {
            throw core::SimulationError(describe_failure(predictor_failure, time_ + 0.5 * dt));
        }
        // Corrector (2-47) with the rates at n + 1/2.
        evaluate_at(time_ + 0.5 * dt);
#pragma omp parallel for if (parallel_) schedule(static)
        for (Index i = 0; i < nf_; ++i) {
            rho_[i] = rho_start_[i] + dt * drhodt_[i];
            v_[i] = v_start_[i] + dt * dvdt_[i];
            x_[i] = x_start_[i] + dt * v_[i];
        }
        wrap_periodic();
        guard_solid(time_ + dt);
        guard_walls(time_ + dt);
        update_pressure();
        const Index first_failure = find_failure();
        if (first_failure >= 0) {
            throw core::SimulationError(describe_failure(first_failure, time_ + dt));
        }
    } catch (const core::SimulationError& error) {
        std::fill(guard_impulse_.begin(), guard_impulse_.end(), Vec::Zero());
        x_ = x_start_;
        v_ = v_start_;
        rho_ = rho_start_;
        update_pressure();
        const std::string what = error.what();
        if (what.rfind("fluid:", 0) == 0) {
            throw;
        }
        throw core::SimulationError("fluid: t = " + std::to_string(time_) + " s, step " +
                                    std::to_string(step_ + 1) + ": " + what);
    }
    for (Index s = 0; s < ng_; ++s) {
        gimpulse_[s] += dt * greaction_[s] + guard_impulse_[s];
        guard_impulse_[s].setZero();
    }
    total_fallbacks_ += fallbacks_;
    time_ += dt;
    ++step_;
    if (params_.density_filter_interval > 0 && step_ % params_.density_filter_interval == 0) {
        apply_density_filter();
    }
}

Index FluidSolver::find_failure() const {
    const double low = params_.min_density_ratio * params_.rest_density;
    const double high = params_.max_density_ratio * params_.rest_density;
    // The lowest failing index (a min reduction: the same for any number of threads); run
    // twice per step, so serial it would be a few per cent of a two-thread step.
    Index first = nf_;
#pragma omp parallel for if (parallel_) schedule(static) reduction(min : first)
    for (Index i = 0; i < nf_; ++i) {
        if (!finite(x_[i]) || !finite(v_[i]) || !std::isfinite(rho_[i]) ||
            !params_.domain.contains(x_[i]) || rho_[i] < low || rho_[i] > high) {
            first = std::min(first, i);
        }
    }
    return first < nf_ ? first : -1;
}

std::string FluidSolver::describe_failure(Index i, double t) const {
    std::ostringstream s;
    s.precision(6);
    s << "fluid: t = " << t << " s, step " << step_ + 1 << ": fluid particle " << id_[i] << " at "
      << format_vec(x_[i]) << ": ";
    if (!finite(x_[i]) || !finite(v_[i]) || !std::isfinite(rho_[i])) {
        s << "non-finite state (NaN/Inf): velocity " << format_vec(v_[i]) << ", density "
          << rho_[i];
    } else if (!params_.domain.contains(x_[i])) {
        s << "left the domain " << format_vec(params_.domain.lower) << " - "
          << format_vec(params_.domain.upper) << " (velocity " << format_vec(v_[i])
          << "; above an open tank the domain is set by fluid.tank.headroom)";
    } else {
        s << "density collapse: rho = " << rho_[i] << " kg/m^3 outside ["
          << params_.min_density_ratio << ", " << params_.max_density_ratio
          << "] x rho0 = " << params_.rest_density
          << " (time step too large or sound speed too low?)";
    }
    return s.str();
}

void FluidSolver::apply_density_filter() {
    update_ghost_kinematics(time_);
    find_neighbours();
    const double w0 = kernel_.value(0.0);
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        vol_[i] = m_[i] / rho_[i];
        mass_all_[i] = m_[i];
    }
    // Ghost masses and volumes keep the values of the last evaluation.
    // Below this reciprocal condition number of the scaled MLS moment matrix (a full lattice
    // gives 0.50, a half support under the free surface 0.17, a corner 0.14) the particle is a
    // splash or a filament: Shepard instead.
    constexpr double kMlsRcondMin = 0.02;
    const bool mls = params_.density_filter == DensityFilter::mls;
#pragma omp parallel for if (parallel_) schedule(static)
    for (Index i = 0; i < nf_; ++i) {
        DensityFilterSums sums(h_);
        sums.add(mass_all_[i], vol_[i], w0, Vec::Zero());
        const Vec xi = all_x_[i];
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            sums.add(mass_all_[o], vol_[o], pair_w_[q], all_x_[k] - xi);
        }
        if (params_.density_filter == DensityFilter::hydrostatic) {
            // Hydrostatic density gradient rho g / c^2, c^2 = dp/drho of (2-6) at rho_I.
            const double ratio = rho_[i] / params_.rest_density;
            const double c2 =
                params_.sound_speed * params_.sound_speed * std::pow(ratio, params_.gamma - 1.0);
            rho_start_[i] = sums.shepard_hydrostatic((rho_[i] / c2) * params_.gravity);
        } else {
            rho_start_[i] = mls ? sums.mls(kMlsRcondMin) : sums.shepard();
        }
    }
    for (Index i = 0; i < nf_; ++i) {
        rho_[i] = rho_start_[i];
    }
    update_pressure();
}

TimeStepLimits FluidSolver::stable_time_step() const {
    double v_max = 0.0;
    double a_max = params_.gravity.norm();
    for (Index i = 0; i < nf_; ++i) {
        v_max = std::max(v_max, v_[i].norm());
        a_max = std::max(a_max, dvdt_[i].norm());
    }
    return fluid::stable_time_step(h_, params_.sound_speed, v_max, params_.rest_density,
                                   params_.viscosity, a_max, params_.cfl, params_.viscous_number,
                                   params_.force_number);
}

void FluidSolver::set_fluid_state(std::span<const Vec> positions, std::span<const Vec> velocities,
                                  std::span<const double> densities) {
    if (static_cast<Index>(positions.size()) != nf_ ||
        static_cast<Index>(velocities.size()) != nf_ ||
        static_cast<Index>(densities.size()) != nf_) {
        throw core::Error("fluid: set_fluid_state with a wrong particle count");
    }
    for (Index i = 0; i < nf_; ++i) {
        x_[i] = positions[i];
        v_[i] = velocities[i];
        rho_[i] = densities[i];
    }
    update_pressure();
}

std::vector<Vec> FluidSolver::gradient(std::span<const double> f_fluid,
                                       std::span<const double> f_ghost) const {
    std::vector<Vec> out(nf_, Vec::Zero());
    auto value = [&](Index o) { return o < nf_ ? f_fluid[o] : f_ghost[o - nf_]; };
    for (Index i = 0; i < nf_; ++i) {
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            const Vec xij = all_x_[k] - all_x_[i];
            out[i] += (pair_w_[q] * vol_[o] * (value(o) - f_fluid[i])) * (minv_[i] * xij);
        }
    }
    return out;
}

std::vector<double> FluidSolver::divergence(std::span<const Vec> f_fluid,
                                            std::span<const Vec> f_ghost) const {
    std::vector<double> out(nf_, 0.0);
    auto value = [&](Index o) { return o < nf_ ? f_fluid[o] : f_ghost[o - nf_]; };
    for (Index i = 0; i < nf_; ++i) {
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            const Vec xij = all_x_[k] - all_x_[i];
            out[i] += pair_w_[q] * vol_[o] * (value(o) - f_fluid[i]).dot(minv_[i] * xij);
        }
    }
    return out;
}

} // namespace fsi::fluid
