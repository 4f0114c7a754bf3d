#pragma once
// Constitutive laws of the finite-element solid, total Lagrangian, per unit thickness (2D).
//
// With the displacement gradient H = Grad u (reference configuration), F = I + H:
//
//  linear elastic (small strain):  eps = sym(H),  P = sigma = lambda tr(eps) I + 2 mu eps,
//                                  psi = 1/2 sigma : eps,  dP[dH] = lambda tr(sym dH) I
//                                  + 2 mu sym(dH)
//  Saint Venant-Kirchhoff:         E = 1/2 (F^T F - I),  S = lambda tr(E) I + 2 mu E,
//                                  P = F S,  psi = lambda/2 tr(E)^2 + mu E : E,
//                                  dP[dH] = dH S + F (lambda tr(dE) I + 2 mu dE),
//                                  dE = sym(F^T dH)   (consistent tangent)
//
// Lame constants from E and nu: lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)).
// Plane stress replaces lambda by lambda* = 2 lambda mu / (lambda + 2 mu) = E nu / (1 - nu^2)
// (the standard 2D reduction; for St.VK it is exact only for small strains, which is the
// usual convention).

#include "fsi/fem/fem_settings.hpp"

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

namespace fsi::fem {

inline constexpr int dim = 2;

struct Material {
    double density = 0.0;       // [kg/m^3]
    double lambda = 0.0;        // [Pa] first Lame constant (plane-stress reduced if plane stress)
    double mu = 0.0;            // [Pa] shear modulus
    bool finite_strain = false; // Saint Venant-Kirchhoff (true) or linear elastic
};

inline Material make_material(const MaterialSettings& settings, PlaneModel plane) {
    const double E = settings.youngs_modulus, nu = settings.poisson_ratio;
    Material m;
    m.density = settings.density;
    m.mu = E / (2.0 * (1.0 + nu));
    m.lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    if (plane == PlaneModel::plane_stress) {
        m.lambda = 2.0 * m.lambda * m.mu / (m.lambda + 2.0 * m.mu);
    }
    m.finite_strain = settings.model == MaterialModel::saint_venant_kirchhoff;
    return m;
}

// Stress state at a quadrature point.
struct StressState {
    dealii::Tensor<2, dim> F;          // deformation gradient
    dealii::SymmetricTensor<2, dim> S; // second Piola-Kirchhoff (linear: sigma)
    dealii::Tensor<2, dim> P;          // first Piola-Kirchhoff (linear: sigma)
    double energy_density = 0.0;       // psi [J/m^3]
};

// S = lambda tr(E) I + 2 mu E for a symmetric strain E (also sigma(eps) of the linear law).
inline dealii::SymmetricTensor<2, dim> hooke(const Material& m,
                                             const dealii::SymmetricTensor<2, dim>& strain) {
    return m.lambda * dealii::trace(strain) * dealii::unit_symmetric_tensor<dim>() +
           2.0 * m.mu * strain;
}

inline StressState stress_state(const Material& m, const dealii::Tensor<2, dim>& H) {
    StressState s;
    s.F = dealii::Tensor<2, dim>(dealii::unit_symmetric_tensor<dim>()) + H;
    const dealii::SymmetricTensor<2, dim> E =
        m.finite_strain ? 0.5 * (dealii::symmetrize(dealii::transpose(s.F) * s.F) -
                                 dealii::unit_symmetric_tensor<dim>())
                        : dealii::symmetrize(H);
    s.S = hooke(m, E);
    s.P = m.finite_strain ? s.F * dealii::Tensor<2, dim>(s.S) : dealii::Tensor<2, dim>(s.S);
    s.energy_density = 0.5 * (s.S * E);
    return s;
}

// Directional derivative dP[dH] of P at the state s (the consistent tangent).
inline dealii::Tensor<2, dim> stress_increment(const Material& m, const StressState& s,
                                               const dealii::Tensor<2, dim>& dH) {
    if (!m.finite_strain) {
        return dealii::Tensor<2, dim>(hooke(m, dealii::symmetrize(dH)));
    }
    const dealii::SymmetricTensor<2, dim> dE = dealii::symmetrize(dealii::transpose(s.F) * dH);
    return dH * dealii::Tensor<2, dim>(s.S) + s.F * dealii::Tensor<2, dim>(hooke(m, dE));
}

// Cauchy stress sigma = F S F^T / det F (linear: sigma itself).
inline dealii::SymmetricTensor<2, dim> cauchy_stress(const Material& m, const StressState& s) {
    if (!m.finite_strain) {
        return s.S;
    }
    return dealii::symmetrize(s.F * dealii::Tensor<2, dim>(s.S) * dealii::transpose(s.F)) /
           dealii::determinant(s.F);
}

} // namespace fsi::fem
