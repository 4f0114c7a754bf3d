// Verification: the cantilever of cases/cantilever_fem.toml against the 2D elasticity solution
// (Timoshenko & Goodier, ../shared/refdata/cantilever.md, plane stress) at three element sizes
// per degree: tip deflection and the L2 error of the whole displacement field, and their
// observed orders of convergence.
#include "fsi/core/config.hpp"
#include "fsi/fem/elastic_model.hpp"
#include "fsi/fem/point_sampler.hpp"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace fsi::fem {
namespace {

constexpr double L = 1.0, D = 0.2, E = 22e9, nu = 0.3, P = 1e5, I = D * D * D / 12.0;

// Closed form with the load P downwards (x from the root, y from the neutral axis).
dealii::Tensor<1, dim> exact_displacement(const dealii::Point<dim>& X) {
    const double x = X[0], y = X[1], k = P / (6.0 * E * I);
    return dealii::Tensor<1, dim>(
        {k * y * ((6.0 * L - 3.0 * x) * x + (2.0 + nu) * (y * y - D * D / 4.0)),
         -k * (3.0 * nu * y * y * (L - x) + (4.0 + 5.0 * nu) * D * D * x / 4.0 +
               (3.0 * L - x) * x * x)});
}

struct Errors {
    double tip = 0.0; // |u_y(L, 0) - exact|
    double l2 = 0.0;  // ||u_h - u||_L2(Omega)
};

Errors solve(int degree, double element_size) {
    const std::string overrides[] = {"solid.fem.degree=" + std::to_string(degree),
                                     "solid.fem.element_size=" + std::to_string(element_size)};
    const core::CaseConfig config =
        core::CaseConfig::load(FSI_SOURCE_DIR "/cases/cantilever_fem.toml", overrides);
    ElasticModel model(read_fem_settings(config.root().table("solid")));
    model.solve_static(1.0, 1.0);

    Errors errors;
    const PointSampler tip(model, {Vec(L, 0.0)});
    errors.tip = std::abs(tip.evaluate(model.displacement(), 0)[1] -
                          exact_displacement(dealii::Point<dim>(L, 0.0))[1]);
    const dealii::QGauss<dim> quadrature(degree + 3);
    dealii::FEValues<dim> values(model.mapping(), model.fe(), quadrature,
                                 dealii::update_values | dealii::update_quadrature_points |
                                     dealii::update_JxW_values);
    std::vector<DofIndex> local(model.fe().n_dofs_per_cell());
    double sum = 0.0;
    for (const auto& cell : model.dof_handler().active_cell_iterators()) {
        values.reinit(cell);
        cell->get_dof_indices(local);
        for (unsigned int q = 0; q < quadrature.size(); ++q) {
            dealii::Tensor<1, dim> u = -exact_displacement(values.quadrature_point(q));
            for (unsigned int i = 0; i < local.size(); ++i) {
                u[model.fe().system_to_component_index(i).first] +=
                    model.displacement()(local[i]) * values.shape_value(i, q);
            }
            sum += u.norm_square() * values.JxW(q);
        }
    }
    errors.l2 = std::sqrt(sum);
    return errors;
}

TEST(FemCantileverVerification, ConvergesAtTheTheoreticalOrders) {
    const double sizes[] = {0.05, 0.025, 0.0125};
    const double tip =
        P * L * L * L / (3.0 * E * I) * (1.0 + (4.0 + 5.0 * nu) * D * D / (8.0 * L * L));
    const double norm = std::sqrt(1.0 * D) * tip; // scale of ||u||_L2
    for (int degree : {1, 2}) {
        Errors e[3];
        for (int k = 0; k < 3; ++k) {
            e[k] = solve(degree, sizes[k]);
            std::cout << "Q" << degree << " h = " << sizes[k] << ": tip error " << e[k].tip
                      << " m (" << e[k].tip / tip << " relative), L2 error " << e[k].l2 << " m^2 ("
                      << e[k].l2 / norm << " relative)\n";
        }
        const double tip_order = std::log2(e[1].tip / e[2].tip);
        const double l2_order = std::log2(e[1].l2 / e[2].l2);
        std::cout << "Q" << degree << " observed order (finest pair): tip " << tip_order << ", L2 "
                  << l2_order << "\n";
        if (degree == 1) {
            // Q1: O(h^2) in displacement (tip and L2).
            EXPECT_NEAR(tip_order, 2.0, 0.15);
            EXPECT_NEAR(l2_order, 2.0, 0.15);
            EXPECT_LT(e[2].tip, 3e-3 * tip);
        } else {
            // Q2: O(h^3) in L2 (the cubic field is not in Q2), the tip converges at least as
            // fast; the error at the finest size is far below Q1's.
            EXPECT_GT(tip_order, 2.8);
            EXPECT_NEAR(l2_order, 3.0, 0.2);
            EXPECT_LT(e[2].tip, 1e-5 * tip);
        }
    }
}

} // namespace
} // namespace fsi::fem
