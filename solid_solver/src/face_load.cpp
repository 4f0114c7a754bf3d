#include "fsi/solid/face_load.hpp"

#include <Eigen/Dense>

namespace fsi::solid {

bool add_face_couple(std::span<const Vec> X, std::span<const Index> selected, int axis, double r,
                     std::span<Vec> forces) {
    if constexpr (core::kDim == 2) {
        const int tangent = 1 - axis;
        double moment = 0.0; // z component of sum r e_axis x f_k
        double mean = 0.0;
        for (std::size_t k = 0; k < selected.size(); ++k) {
            moment += axis == 0 ? r * forces[k][1] : -r * forces[k][0];
            mean += X[selected[k]][tangent];
        }
        mean /= static_cast<double>(selected.size());
        double second = 0.0;
        for (Index i : selected) {
            second += (X[i][tangent] - mean) * (X[i][tangent] - mean);
        }
        if (!(second > 0.0)) {
            return false;
        }
        // Moment of normal forces alpha (t - mean): -alpha sum (t - mean)^2 for a face normal
        // to x (forces along x at height y), +alpha sum for a face normal to y.
        const double alpha = (axis == 0 ? -moment : moment) / second;
        for (std::size_t k = 0; k < selected.size(); ++k) {
            forces[k][axis] += alpha * (X[selected[k]][tangent] - mean);
        }
        return true;
    } else {
        // Tangential coordinates t = (x_b, x_c), b, c the two other axes. The lost moment is
        // r e_a x F_t (F_t the tangential part of the total force); normal forces g_k e_a at
        // t_k - t_mean = d_k have the moment (sum g_k d_k) x e_a, so sum g_k d_k = -r F_t,
        // which g_k = alpha . d_k with S alpha = -r F_t, S = sum d_k d_k^T, satisfies (and
        // sum g_k = 0 since sum d_k = 0).
        const int b = (axis + 1) % 3;
        const int c = (axis + 2) % 3;
        const auto tangential = [b, c](const Vec& v) { return Eigen::Vector2d(v[b], v[c]); };
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        Eigen::Vector2d force = Eigen::Vector2d::Zero();
        for (std::size_t k = 0; k < selected.size(); ++k) {
            mean += tangential(X[selected[k]]);
            force += tangential(forces[k]);
        }
        mean /= static_cast<double>(selected.size());
        Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
        for (Index i : selected) {
            const Eigen::Vector2d d = tangential(X[i]) - mean;
            second += d * d.transpose();
        }
        // Both principal second moments positive: not a single particle or a single row
        // (relative to the larger, so that round-off of a row's mean does not count).
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(second, Eigen::EigenvaluesOnly);
        if (!(eigen.eigenvalues()(0) > 1e-12 * eigen.eigenvalues()(1))) {
            return false;
        }
        const Eigen::Vector2d alpha = second.ldlt().solve(-r * force);
        for (std::size_t k = 0; k < selected.size(); ++k) {
            forces[k][axis] += alpha.dot(tangential(X[selected[k]]) - mean);
        }
        return true;
    }
}

} // namespace fsi::solid
