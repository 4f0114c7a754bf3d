#pragma once
// Density filters (re-initialisation) of the ULPH fluid: the paper's Shepard filter (2-24)
// and its first-order-consistent (moving-least-squares) form (Colagrossi & Landrini 2003,
// J. Comput. Phys. 191:448). Stateless accumulators over the neighbours J of a particle I,
// I itself included (x_JI = 0); SI units. docs/stability.md §1 says why the MLS form exists.

#include "fsi/core/types.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>

namespace fsi::fluid {

using core::Vec;

// How the density is re-initialised every density_filter_interval steps.
//   shepard: (2-24) rho_I = sum_J m_J w_IJ / sum_J V_J w_IJ. Exact for a uniform field only:
//            where the support is not symmetric (free surface, corners, a disordered
//            lattice) it shifts the density by grad rho . (first moment of V w), which in
//            a hydrostatic column is rho0 g / c0^2 times that offset.
//   mls:     rho_I = sum_J m_J w_IJ (beta_0 + beta . x_JI), beta from A (beta_0, beta) = e_0,
//            A = sum_J V_J w_IJ [1, x_JI^T; x_JI, x_JI x_JI^T]: exact for every linear field
//            (so it keeps the hydrostatic profile), falls back to Shepard where A is
//            ill-conditioned (a splash particle, too few neighbours).
//   hydrostatic: Shepard of the density less its hydrostatic increment,
//            rho_I = sum_J V_J w_IJ (rho_J - k . x_JI) / sum_J V_J w_IJ, k = rho_I g / c^2(rho_I)
//            (c^2 = dp/drho of the EOS): positive weights like (2-24), and exact for the
//            hydrostatic profile under a free surface or in a corner.
enum class DensityFilter : std::uint8_t { shepard = 0, mls = 1, hydrostatic = 2 };

// Sums of one particle's filter, fed neighbour by neighbour (I itself with x_JI = 0).
class DensityFilterSums {
  public:
    using Moment = Eigen::Matrix<double, core::kDim + 1, core::kDim + 1>;
    using Column = Eigen::Matrix<double, core::kDim + 1, 1>;

    // length: the kernel's h [m], to make A dimensionless before its condition is judged.
    explicit DensityFilterSums(double length) : inv_length_(1.0 / length) {}

    // Neighbour J: mass m [kg/m], volume V [m^2], kernel weight w, x_JI = x_J - x_I [m].
    void add(double mass, double volume, double w, const Vec& x_ji) {
        Column p;
        p(0) = 1.0;
        p.tail<core::kDim>() = x_ji * inv_length_;
        moment_.noalias() += (volume * w) * (p * p.transpose());
        mass_sum_.noalias() += (mass * w) * p;
    }

    // (2-24): sum m w / sum V w [kg/m^3].
    double shepard() const { return mass_sum_(0) / moment_(0, 0); }

    // Shepard of rho_J - k . x_JI [kg/m^3]: k [kg/m^4] = the density gradient of the hydrostatic
    // state, rho g / c^2.
    double shepard_hydrostatic(const Vec& k) const {
        const Vec first_moment = moment_.template block<core::kDim, 1>(1, 0) / inv_length_;
        return (mass_sum_(0) - k.dot(first_moment)) / moment_(0, 0);
    }

    // First-order-consistent density [kg/m^3]; Shepard when the reciprocal condition number of
    // the scaled A is below rcond_min (sets *fell_back, if given).
    double mls(double rcond_min, bool* fell_back = nullptr) const {
        const Eigen::SelfAdjointEigenSolver<Moment> eigen(moment_, Eigen::EigenvaluesOnly);
        const auto& values = eigen.eigenvalues();
        const bool ok =
            eigen.info() == Eigen::Success && values(0) > rcond_min * values(core::kDim);
        if (fell_back != nullptr) {
            *fell_back = !ok;
        }
        if (!ok) {
            return shepard();
        }
        const Column beta = moment_.ldlt().solve(Column::Unit(0));
        return mass_sum_.dot(beta);
    }

  private:
    double inv_length_;
    Moment moment_ = Moment::Zero();
    Column mass_sum_ = Column::Zero();
};

} // namespace fsi::fluid
