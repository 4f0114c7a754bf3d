#pragma once
// Constitutive laws of the NOSB-PD solid (paper §2.2), as small stateless functions.
//
// All laws take the nonlocal deformation gradient F (2-36) and return the first
// Piola-Kirchhoff stress P that enters the force state (2-33), the Cauchy stress sigma for
// output and the strain energy density W [J/m^3]. Units: stresses and moduli in Pa.
//
// Two-dimensional builds (kDim = 2) model either plane strain or plane stress. Plane strain
// uses the 3D Lame constants unchanged; plane stress replaces lambda by
//   lambda* = 2 lambda mu / (lambda + 2 mu)
// so that sigma_zz = 0. Both enter the laws below through ElasticConstants.

#include "fsi/core/types.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

namespace fsi::solid {

using core::kDim;
using core::Mat;
using core::Vec;
using Mat3 = Eigen::Matrix3d;

enum class PlaneModel { plane_strain, plane_stress };

// Effective Lame constants of the in-plane problem [Pa].
struct ElasticConstants {
    double lambda = 0.0;
    double mu = 0.0;
    // P-wave modulus lambda + 2 mu [Pa] (sets the time step).
    double p_wave_modulus() const { return lambda + 2.0 * mu; }
    // Bulk modulus of the in-plane problem [Pa]: lambda + 2 mu / kDim.
    double bulk_modulus() const { return lambda + 2.0 * mu / kDim; }
};

// lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)); plane stress then
// lambda* = 2 lambda mu / (lambda + 2 mu). Throws core::ConfigError unless E > 0 and
// -1 < nu < 0.5. In a 3D build `plane` is ignored.
ElasticConstants elastic_constants(double youngs_modulus, double poisson_ratio, PlaneModel plane);

// ---- Linear elastic, small strain -------------------------------------------------------
// eps = sym(F) - I, sigma = lambda tr(eps) I + 2 mu eps, P = sigma (small-strain
// correspondence), W = 1/2 sigma : eps. Not objective: use only for small rotations.
Mat linear_elastic_stress(const Mat& deformation_gradient, const ElasticConstants& c);
double linear_elastic_energy(const Mat& deformation_gradient, const ElasticConstants& c);

// ---- Saint Venant-Kirchhoff (large deformation, hyperelastic) -----------------------------
// E = 1/2 (F^T F - I), S = lambda tr(E) I + 2 mu E, P = F S, W = lambda/2 tr(E)^2 + mu E:E,
// Cauchy sigma = P F^T / J (2-35 inverted). Frame-indifferent: a rigid rotation gives P = 0.
Mat saint_venant_kirchhoff_piola(const Mat& deformation_gradient, const ElasticConstants& c);
double saint_venant_kirchhoff_energy(const Mat& deformation_gradient, const ElasticConstants& c);
// sigma = J^-1 P F^T (2-35: P = J sigma F^-T).
Mat cauchy_from_piola(const Mat& piola, const Mat& deformation_gradient);

// ---- Drucker-Prager plasticity (small strain, associative or not) ------------------------
// Yield f = sqrt(J2) + alpha I1 - k <= 0, plastic potential g = sqrt(J2) + beta I1, with the
// plane-strain match of the Mohr-Coulomb parameters (cohesion c, friction phi, dilatancy psi):
//   alpha = tan(phi) / sqrt(9 + 12 tan^2 phi),  k = 3 c / sqrt(9 + 12 tan^2 phi),
//   beta  = tan(psi) / sqrt(9 + 12 tan^2 psi).
// Strain-driven return mapping on the 3x3 small strain (eps_zz = 0: plane strain only),
// eps = sym(F) - I, sigma = C : (eps - eps_p). Closed-form radial return to the cone:
//   dgamma = f_trial / (mu + 9 K alpha beta),
//   s = s_trial (1 - mu dgamma / sqrt(J2_trial)),  I1 = I1_trial - 9 K beta dgamma,
//   d eps_p = dgamma (s_trial / (2 sqrt(J2_trial)) + beta I),
// and a return to the apex (s = 0, I1 = k / alpha) when the cone return overshoots it.
// Reference: de Souza Neto, Peric & Owen, Computational Methods for Plasticity (2008), ch. 8.
struct DruckerPragerParameters {
    double alpha = 0.0; // friction coefficient on I1 [-]
    double k = 0.0;     // cohesion term [Pa]
    double beta = 0.0;  // dilatancy coefficient on I1 [-]
};
// Angles in radians; throws core::ConfigError for c < 0 or angles outside [0, pi/2),
// or dilatancy larger than friction.
DruckerPragerParameters drucker_prager_parameters(double cohesion, double friction_angle,
                                                  double dilatancy_angle);

struct PlasticUpdate {
    Mat stress;          // in-plane Cauchy = P (small strain) [Pa]
    Mat3 plastic_strain; // updated eps_p (3x3)
    double energy = 0.0; // elastic energy density 1/2 sigma : (eps - eps_p) [J/m^3]
    double equivalent_plastic_increment = 0.0; // dgamma [-]
    bool yielded = false;
};
// `c` are the 3D Lame constants (plane strain).
PlasticUpdate drucker_prager_update(const Mat& deformation_gradient, const Mat3& plastic_strain,
                                    const ElasticConstants& c, const DruckerPragerParameters& dp);

// Drucker-Prager yield function value of a 3x3 stress (for tests and output) [Pa].
double drucker_prager_yield(const Mat3& stress, const DruckerPragerParameters& dp);

} // namespace fsi::solid
