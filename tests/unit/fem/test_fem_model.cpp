// Physics identities of the finite-element solid: constitutive laws, patch tests, rigid
// motions, the consistent tangent, and the energy balance of the time integrators.
#include "fem_test_case.hpp"

#include "fsi/fem/elastic_model.hpp"
#include "fsi/fem/material.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fsi::fem {
namespace {

using testing::box_case;
using testing::settings_from;

// Four displacement boundaries on the edges of [0, 1] x [0, 0.5], all prescribing the linear
// field u = A X + b: ux = a00 x + a01 y + b0, uy = a10 x + a11 y + b1.
std::string linear_field_boundaries(const double a[2][2], const double b[2]) {
    const char* boxes[] = {
        "lower = [-1.0, -1.0]\nupper = [0.0, 2.0]\n", "lower = [1.0, -1.0]\nupper = [2.0, 2.0]\n",
        "lower = [-1.0, -1.0]\nupper = [2.0, 0.0]\n", "lower = [-1.0, 0.5]\nupper = [2.0, 2.0]\n"};
    std::string text;
    for (const char* box : boxes) {
        text += "[[solid.boundary]]\ntype = \"displacement\"\n" + std::string(box);
        for (int c = 0; c < 2; ++c) {
            text += std::string(c == 0 ? "ux" : "uy") + " = [" + std::to_string(a[c][0]) +
                    ", 1, 0, " + std::to_string(a[c][1]) + ", 0, 1, " + std::to_string(b[c]) +
                    ", 0, 0]\n";
        }
    }
    return text;
}

TEST(FemMaterial, PlaneStressUsesTheReducedLameConstant) {
    MaterialSettings s{MaterialModel::linear_elastic, 1000.0, 1e6, 0.3};
    const Material strain = make_material(s, PlaneModel::plane_strain);
    const Material stress = make_material(s, PlaneModel::plane_stress);
    EXPECT_DOUBLE_EQ(strain.mu, 1e6 / 2.6);
    EXPECT_DOUBLE_EQ(strain.lambda, 1e6 * 0.3 / (1.3 * 0.4));
    // lambda* = 2 lambda mu / (lambda + 2 mu) = E nu / (1 - nu^2).
    EXPECT_NEAR(stress.lambda, 1e6 * 0.3 / (1.0 - 0.09), 1e-9 * 1e6);
}

TEST(FemMaterial, SaintVenantKirchhoffTangentIsTheDerivativeOfP) {
    const Material m = make_material({MaterialModel::saint_venant_kirchhoff, 1.0, 1e6, 0.3},
                                     PlaneModel::plane_strain);
    dealii::Tensor<2, dim> H, dH;
    H[0][0] = 0.1, H[0][1] = -0.3, H[1][0] = 0.25, H[1][1] = -0.05;
    dH[0][0] = 0.3, dH[0][1] = 0.7, dH[1][0] = -0.2, dH[1][1] = 0.4;
    const double eps = 1e-6;
    const dealii::Tensor<2, dim> fd =
        (stress_state(m, H + eps * dH).P - stress_state(m, H - eps * dH).P) / (2.0 * eps);
    const dealii::Tensor<2, dim> exact = stress_increment(m, stress_state(m, H), dH);
    // Central difference: error O(eps^2 |P'''|) ~ 1e-12 relative, far below 1e-7.
    EXPECT_LT((fd - exact).norm(), 1e-7 * exact.norm());
}

// Patch test: the linear field imposed on the boundary is reproduced exactly inside, with the
// constant stress of that field (strain energy = psi(A) x area). A homogeneous deformation is
// the exact solution for any hyperelastic law, so St.VK is tested at 5 % strain, not only in
// the small-strain limit.
class FemPatchTest : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(FemPatchTest, LinearBoundaryFieldIsExactInsideWithConstantStress) {
    const auto [model_name, degree] = GetParam();
    const double a[2][2] = {{0.03, -0.02}, {0.05, -0.04}};
    const double b[2] = {0.01, -0.02};
    const FemSettings settings = settings_from(
        box_case(model_name, degree, linear_field_boundaries(a, b), "load_steps = 2\n"));
    ElasticModel model(settings);
    model.solve_static(0.5, 0.5);
    model.solve_static(1.0, 1.0);
    double max_error = 0.0;
    std::size_t free = 0;
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        const dealii::Point<dim>& X = model.support_point(i);
        const unsigned int c = model.dof_component(i);
        const double exact = a[c][0] * X[0] + a[c][1] * X[1] + b[c];
        max_error = std::max(max_error, std::abs(model.displacement()(i) - exact));
        free += model.is_prescribed(i) ? 0 : 1;
    }
    EXPECT_GT(free, 20u); // the test has an inside
    // Round-off of a direct solve of ~1e3 unknowns: 1e-12 of the 0.05 m field.
    EXPECT_LT(max_error, 1e-12);
    dealii::Tensor<2, dim> H;
    for (int i = 0; i < dim; ++i) {
        for (int j = 0; j < dim; ++j) {
            H[i][j] = a[i][j];
        }
    }
    const double psi = stress_state(model.material(), H).energy_density;
    EXPECT_NEAR(model.energies().strain, psi * 0.5, 1e-10 * psi * 0.5);
}

INSTANTIATE_TEST_SUITE_P(BothDegreesBothMaterials, FemPatchTest,
                         ::testing::Combine(::testing::Values("linear_elastic",
                                                              "saint_venant_kirchhoff"),
                                            ::testing::Values(1, 2)));

dealii::Vector<double> field_of(const ElasticModel& model, auto&& u_of_X) {
    dealii::Vector<double> u(model.dof_count());
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        u(i) = u_of_X(model.support_point(i))[model.dof_component(i)];
    }
    return u;
}

TEST(FemModel, RigidTranslationGivesZeroInternalForce) {
    for (const char* name : {"linear_elastic", "saint_venant_kirchhoff"}) {
        const ElasticModel model(settings_from(box_case(name, 2)));
        const auto u = field_of(model, [](const dealii::Point<dim>&) {
            return dealii::Tensor<1, dim>({0.3, -0.7});
        });
        dealii::Vector<double> f;
        const double energy = model.assemble(u, &f, nullptr);
        // Scale: E x h = 1e6 x 0.125; round-off of sums of shape gradients ~1e-16 of it.
        EXPECT_LT(f.linfty_norm(), 1e-9) << name;
        EXPECT_LT(std::abs(energy), 1e-20) << name;
    }
}

TEST(FemModel, SaintVenantKirchhoffRigidRotationOf90DegreesIsStressFree) {
    // u = (R - I) X with R the rotation by 90 degrees: F = R, E = 0.
    auto rotation = [](const dealii::Point<dim>& X) {
        return dealii::Tensor<1, dim>({-X[1] - X[0], X[0] - X[1]});
    };
    const ElasticModel stvk(settings_from(box_case("saint_venant_kirchhoff", 2)));
    dealii::Vector<double> f;
    EXPECT_LT(std::abs(stvk.assemble(field_of(stvk, rotation), &f, nullptr)), 1e-18);
    EXPECT_LT(f.linfty_norm(), 1e-9);
    // The small-strain law is not objective: the same motion strains it (contrast).
    const ElasticModel linear(settings_from(box_case("linear_elastic", 2)));
    EXPECT_GT(linear.assemble(field_of(linear, rotation), &f, nullptr), 1e3);
}

TEST(FemModel, TangentMatchesFiniteDifferenceOfTheResidual) {
    for (int degree : {1, 2}) {
        const ElasticModel model(settings_from(box_case("saint_venant_kirchhoff", degree)));
        // A smooth, strongly non-linear deformation (bending + stretch, |H| ~ 0.3).
        const auto u = field_of(model, [](const dealii::Point<dim>& X) {
            return dealii::Tensor<1, dim>(
                {0.2 * X[0] * X[1] + 0.1 * X[1], -0.3 * X[0] * X[0] + 0.05 * X[1] * X[1]});
        });
        const auto du = field_of(model, [](const dealii::Point<dim>& X) {
            return dealii::Tensor<1, dim>({std::sin(3.0 * X[1]), std::cos(2.0 * X[0]) * X[1]});
        });
        dealii::SparseMatrix<double> K(model.sparsity());
        model.assemble(u, nullptr, &K);
        dealii::Vector<double> K_du(model.dof_count());
        K.vmult(K_du, du);
        const double eps = 1e-6;
        dealii::Vector<double> up(u), um(u), fp, fm;
        up.add(eps, du);
        um.add(-eps, du);
        model.assemble(up, &fp, nullptr);
        model.assemble(um, &fm, nullptr);
        fp -= fm;
        fp /= 2.0 * eps;
        fp -= K_du;
        // Central difference O(eps^2) plus round-off |f| 1e-16 / eps ~ 1e-10 relative.
        EXPECT_LT(fp.l2_norm(), 1e-7 * K_du.l2_norm()) << "degree " << degree;
    }
}

std::string clamped_beam(const std::string& fem_extra) {
    return box_case("linear_elastic", 2,
                    "[[solid.boundary]]\ntype = \"clamp\"\nlower = [-1.0, -1.0]\nupper = "
                    "[0.0, 1.0]\n"
                    "[[solid.load]]\ntype = \"edge\"\nlower = [0.9, 0.0]\nupper = [1.0, 0.5]\n"
                    "outer_face = \"+x\"\nforce = [0.0, -1000.0]\n",
                    fem_extra);
}

TEST(FemDynamics, NewmarkConservesEnergyOfALinearBeamUnderSuddenLoad) {
    FemSettings settings =
        settings_from(clamped_beam("analysis = \"dynamic\"\ntime_step = 1e-3\n"));
    ElasticModel model(settings);
    model.initialize_dynamics();
    double max_kinetic = 0.0, max_drift = 0.0;
    for (int n = 0; n < 200; ++n) {
        model.step(2e-3);
        const Energies e = model.energies();
        max_kinetic = std::max(max_kinetic, e.kinetic);
        max_drift = std::max(max_drift, std::abs(e.strain + e.kinetic - e.external_work));
    }
    EXPECT_GT(max_kinetic, 1e-3); // it moves
    // Average acceleration conserves the quadratic energy exactly for a linear system; what
    // is left is the Newton tolerance (1e-8 of the force) and round-off.
    EXPECT_LT(max_drift, 1e-7 * max_kinetic);
}

TEST(FemDynamics, GeneralizedAlphaDissipatesAndNewmarkDoesNot) {
    auto final_energy = [](const std::string& integrator) {
        FemSettings settings =
            settings_from(clamped_beam("analysis = \"dynamic\"\ntime_step = 1e-3\n" + integrator));
        ElasticModel model(settings);
        model.initialize_dynamics();
        for (int n = 0; n < 200; ++n) {
            model.step(2e-3);
        }
        const Energies e = model.energies();
        return e.strain + e.kinetic - e.external_work; // 0: conserved, < 0: dissipated
    };
    const double newmark = final_energy("");
    const double alpha =
        final_energy("time_integrator = \"generalized_alpha\"\nrho_infinity = 0.5\n");
    EXPECT_LT(alpha, -1e3 * std::abs(newmark));
}

TEST(FemDynamics, NonConvergenceIsAClearError) {
    FemSettings settings = settings_from(
        box_case("saint_venant_kirchhoff", 1,
                 "[[solid.boundary]]\ntype = \"clamp\"\nlower = [-1.0, -1.0]\nupper = [0.0, 1.0]\n"
                 "[[solid.load]]\ntype = \"edge\"\nlower = [0.9, 0.0]\nupper = [1.0, 0.5]\n"
                 "outer_face = \"+x\"\nforce = [0.0, -1e6]\n",
                 "max_iterations = 2\n"));
    ElasticModel model(settings);
    try {
        model.solve_static(1.0, 1.0);
        FAIL() << "expected a SimulationError";
    } catch (const core::SimulationError& error) {
        EXPECT_NE(std::string(error.what()).find("Newton did not converge"), std::string::npos)
            << error.what();
    }
}

} // namespace
} // namespace fsi::fem
