#include "fsi/solid/constitutive.hpp"

#include "fsi/core/error.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace fsi::solid {

ElasticConstants elastic_constants(double youngs_modulus, double poisson_ratio, PlaneModel plane) {
    if (!(youngs_modulus > 0.0) || !(poisson_ratio > -1.0) || !(poisson_ratio < 0.5)) {
        std::ostringstream message;
        message << "elastic constants E = " << youngs_modulus << " Pa, nu = " << poisson_ratio
                << ": expected E > 0 and -1 < nu < 0.5";
        throw core::ConfigError(message.str());
    }
    const double E = youngs_modulus;
    const double nu = poisson_ratio;
    ElasticConstants c;
    c.mu = E / (2.0 * (1.0 + nu));
    c.lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    if (kDim == 2 && plane == PlaneModel::plane_stress) {
        c.lambda = 2.0 * c.lambda * c.mu / (c.lambda + 2.0 * c.mu);
    }
    return c;
}

namespace {
Mat small_strain(const Mat& F) {
    return 0.5 * (F + F.transpose()) - Mat::Identity();
}
} // namespace

Mat linear_elastic_stress(const Mat& F, const ElasticConstants& c) {
    const Mat eps = small_strain(F);
    return c.lambda * eps.trace() * Mat::Identity() + 2.0 * c.mu * eps;
}

double linear_elastic_energy(const Mat& F, const ElasticConstants& c) {
    const Mat eps = small_strain(F);
    const double tr = eps.trace();
    return 0.5 * c.lambda * tr * tr + c.mu * (eps.array() * eps.array()).sum();
}

Mat saint_venant_kirchhoff_piola(const Mat& F, const ElasticConstants& c) {
    const Mat E = 0.5 * (F.transpose() * F - Mat::Identity());
    const Mat S = c.lambda * E.trace() * Mat::Identity() + 2.0 * c.mu * E;
    return F * S;
}

double saint_venant_kirchhoff_energy(const Mat& F, const ElasticConstants& c) {
    const Mat E = 0.5 * (F.transpose() * F - Mat::Identity());
    const double tr = E.trace();
    return 0.5 * c.lambda * tr * tr + c.mu * (E.array() * E.array()).sum();
}

Mat cauchy_from_piola(const Mat& piola, const Mat& F) {
    const double J = F.determinant();
    return piola * F.transpose() / J;
}

DruckerPragerParameters drucker_prager_parameters(double cohesion, double friction_angle,
                                                  double dilatancy_angle) {
    const double half_pi = 0.5 * std::numbers::pi;
    if (!(cohesion >= 0.0) || !(friction_angle >= 0.0) || !(friction_angle < half_pi) ||
        !(dilatancy_angle >= 0.0) || !(dilatancy_angle <= friction_angle)) {
        std::ostringstream message;
        message << "Drucker-Prager parameters cohesion = " << cohesion
                << " Pa, friction angle = " << friction_angle * 180.0 / std::numbers::pi
                << " deg, dilatancy angle = " << dilatancy_angle * 180.0 / std::numbers::pi
                << " deg: expected cohesion >= 0, 0 <= friction < 90 deg, 0 <= dilatancy <= "
                   "friction";
        throw core::ConfigError(message.str());
    }
    const double tf = std::tan(friction_angle);
    const double td = std::tan(dilatancy_angle);
    DruckerPragerParameters dp;
    dp.alpha = tf / std::sqrt(9.0 + 12.0 * tf * tf);
    dp.k = 3.0 * cohesion / std::sqrt(9.0 + 12.0 * tf * tf);
    dp.beta = td / std::sqrt(9.0 + 12.0 * td * td);
    return dp;
}

namespace {
Mat3 embed(const Mat& m) {
    Mat3 out = Mat3::Zero();
    out.topLeftCorner<kDim, kDim>() = m;
    return out;
}
} // namespace

double drucker_prager_yield(const Mat3& stress, const DruckerPragerParameters& dp) {
    const double I1 = stress.trace();
    const Mat3 s = stress - I1 / 3.0 * Mat3::Identity();
    const double J2 = 0.5 * (s.array() * s.array()).sum();
    return std::sqrt(J2) + dp.alpha * I1 - dp.k;
}

PlasticUpdate drucker_prager_update(const Mat& F, const Mat3& plastic_strain,
                                    const ElasticConstants& c, const DruckerPragerParameters& dp) {
    const Mat3 eps = embed(small_strain(F));
    const Mat3 eps_e_trial = eps - plastic_strain;
    const Mat3 I = Mat3::Identity();
    const double bulk = c.lambda + 2.0 * c.mu / 3.0;
    const Mat3 sigma_trial = c.lambda * eps_e_trial.trace() * I + 2.0 * c.mu * eps_e_trial;
    const double I1_trial = sigma_trial.trace();
    const Mat3 s_trial = sigma_trial - I1_trial / 3.0 * I;
    const double sqrt_J2_trial = std::sqrt(0.5 * (s_trial.array() * s_trial.array()).sum());
    const double f_trial = sqrt_J2_trial + dp.alpha * I1_trial - dp.k;

    PlasticUpdate out;
    Mat3 sigma = sigma_trial;
    out.plastic_strain = plastic_strain;
    if (f_trial > 0.0) {
        out.yielded = true;
        const double dgamma = f_trial / (c.mu + 9.0 * bulk * dp.alpha * dp.beta);
        if (sqrt_J2_trial - c.mu * dgamma >= 0.0 || dp.alpha <= 0.0) {
            // Return to the smooth part of the cone.
            const double scale = sqrt_J2_trial > 0.0 ? 1.0 - c.mu * dgamma / sqrt_J2_trial : 0.0;
            const double I1 = I1_trial - 9.0 * bulk * dp.beta * dgamma;
            sigma = std::max(scale, 0.0) * s_trial + I1 / 3.0 * I;
            Mat3 flow = dp.beta * I;
            if (sqrt_J2_trial > 0.0) {
                flow += s_trial / (2.0 * sqrt_J2_trial);
            }
            out.plastic_strain += dgamma * flow;
            out.equivalent_plastic_increment = dgamma;
        } else {
            // Return to the apex: s = 0, I1 = k / alpha; the whole deviatoric trial strain and
            // the volumetric excess become plastic.
            const double I1 = dp.k / dp.alpha;
            sigma = I1 / 3.0 * I;
            const Mat3 eps_e = (I1 / (9.0 * bulk)) * I;
            out.plastic_strain = eps - eps_e;
            out.equivalent_plastic_increment =
                (out.plastic_strain - plastic_strain).norm() / std::sqrt(2.0);
        }
    }
    const Mat3 eps_e = eps - out.plastic_strain;
    out.energy = 0.5 * (sigma.array() * eps_e.array()).sum();
    out.stress = sigma.topLeftCorner<kDim, kDim>();
    return out;
}

} // namespace fsi::solid
