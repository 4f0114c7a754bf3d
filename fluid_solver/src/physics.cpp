#include "fsi/fluid/physics.hpp"

#include <Eigen/Eigenvalues>

namespace fsi::fluid {

ShapeInverse invert_shape_tensor(const Mat& shape_tensor, int neighbours, int min_neighbours,
                                 double rcond_min, double isotropic_value) {
    ShapeInverse result;
    bool ill = neighbours < min_neighbours;
    if (!ill) {
        // Symmetric eigenvalues (closed form in 2D, Eigen's solver in 3D).
        double lambda_min = 0.0;
        double lambda_max = 0.0;
        if constexpr (core::kDim == 2) {
            const double a = shape_tensor(0, 0);
            const double b = 0.5 * (shape_tensor(0, 1) + shape_tensor(1, 0));
            const double c = shape_tensor(1, 1);
            const double mean = 0.5 * (a + c);
            const double radius = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
            lambda_min = mean - radius;
            lambda_max = mean + radius;
        } else {
            Eigen::SelfAdjointEigenSolver<Mat> solver(shape_tensor, Eigen::EigenvaluesOnly);
            lambda_min = solver.eigenvalues()(0);
            lambda_max = solver.eigenvalues()(core::kDim - 1);
        }
        ill = !(lambda_max > 0.0) || !(lambda_min >= rcond_min * lambda_max);
    }
    if (ill) {
        result.inverse = Mat::Identity() / isotropic_value;
        result.fallback = true;
    } else {
        result.inverse = shape_tensor.inverse();
    }
    return result;
}

} // namespace fsi::fluid
