#pragma once
// Peridynamic bonds of the reference configuration (paper §2.2) and the nonlocal kinematics of
// the correspondence model.
//
// Bonds are found once, in the reference configuration, with the core cell list: particle J is
// in the family (horizon) of I when |X_J - X_I| < delta. They are stored in compressed rows:
// the bonds of I are b = offsets[I] .. offsets[I+1], each with its neighbour J, the reference
// bond xi = X_J - X_I, the weighted volume omega(|xi|) V_J, the intact flag mu (2-37) and the
// index of the mirror bond J -> I (so that breaking is symmetric).
//
// Influence function omega(r) (dimensionless, omega(0) = 1):
//   constant:  omega = 1
//   gaussian:  omega = exp(-(2 r / delta)^2)
// No partial-volume correction is applied at the horizon edge: every neighbour inside delta
// carries its full volume. F stays exact for linear fields because K uses the same bonds.

#include "fsi/core/types.hpp"

#include <Eigen/LU>

#include <cstdint>
#include <span>
#include <vector>

namespace fsi::solid {

using core::Index;
using core::kDim;
using core::Mat;
using core::Vec;

enum class Influence { constant, gaussian };

// Order of the nonlocal Taylor fit behind F:
//   first_order:  F from (2-34)/(2-36), exact for linear displacement fields;
//   second_order: weighted least-squares fit of Y<xi> = F xi + 1/2 H : (xi (x) xi) over the
//                 family (a higher-order correspondence formulation, as in Yaghoobi &
//                 Chorzepa 2017), exact for quadratic fields, which reduces the O(delta)
//                 softening of the first-order model near free surfaces under bending.
enum class Kinematics { first_order, second_order };

// Scaled Taylor basis p(xi) = [xi / delta, (xi_a xi_b, a <= b) / delta^2] (kBasis entries).
inline constexpr int kBasis = kDim + kDim * (kDim + 1) / 2;
using Basis = Eigen::Matrix<double, kBasis, 1>;
using BasisMatrix = Eigen::Matrix<double, kBasis, kBasis>;
using Coefficients = Eigen::Matrix<double, kDim, kBasis>;
inline Basis taylor_basis(const Vec& xi, double horizon) {
    Basis p;
    const Vec s = xi / horizon;
    p.head<kDim>() = s;
    int k = kDim;
    for (int a = 0; a < kDim; ++a) {
        for (int b = a; b < kDim; ++b) {
            p[k++] = s[a] * s[b];
        }
    }
    return p;
}

// omega(r) for a horizon delta [m] (see above).
double influence_weight(Influence influence, double distance, double horizon);

struct BondFamily {
    std::vector<Index> offsets;          // size n + 1
    std::vector<Index> neighbour;        // J of each bond
    std::vector<Vec> xi;                 // X_J - X_I [m]
    std::vector<double> weighted_volume; // omega(|xi|) V_J [m^kDim]
    std::vector<std::uint8_t> intact;    // 1 = bond carries force (2-37)
    std::vector<Index> mirror;           // bond index of J -> I

    Index size() const { return static_cast<Index>(offsets.size()) - 1; }
    Index begin(Index i) const { return offsets[i]; }
    Index end(Index i) const { return offsets[i + 1]; }
    std::size_t bond_count() const { return neighbour.size(); }
};

// Build the families of all particles (reference positions X, volumes V, horizon delta).
// Throws core::ConfigError when a particle has fewer than kDim neighbours (horizon too small).
BondFamily build_bond_family(std::span<const Vec> reference_positions,
                             std::span<const double> volumes, double horizon, Influence influence);

// Break (permanently) every bond whose reference segment crosses the segment [a, b]
// (2D pre-notch). Returns the number of bonds broken (each bond counted once per direction).
std::size_t break_bonds_crossing(BondFamily& bonds, std::span<const Vec> reference_positions,
                                 const Vec& a, const Vec& b);

// Shape tensor (2-34) over intact bonds: K_I = sum_J omega V_J xi (x) xi [m^(kDim+2)].
Mat shape_tensor(const BondFamily& bonds, Index i);

// Deformation gradient (2-36): F_I = (sum_J omega V_J Y (x) xi) K_I^-1, Y = y_J - y_I, over
// intact bonds; y are current positions.
Mat deformation_gradient(const BondFamily& bonds, Index i, std::span<const Vec> positions,
                         const Mat& shape_tensor_inverse);

// A shape tensor is usable when the point has >= kDim intact bonds and
// det(K) / (tr(K) / kDim)^kDim exceeds `min_conditioning` (1 for an isotropic family, 0 when
// the bonds are collinear).
bool shape_tensor_usable(const Mat& shape_tensor, Index intact_bonds, double min_conditioning);

} // namespace fsi::solid
