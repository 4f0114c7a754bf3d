#pragma once
// Vectors of the tests in either dimension (FSI_DIM): a test written for the plane gives
// z = 0 (or its own z) in a 3D build, and its 2D values are unchanged.

#include "fsi/core/types.hpp"

#include <Eigen/Geometry>

#include <string>

namespace fsi::testing {

// (x, y) in 2D, (x, y, z) in 3D.
inline core::Vec vec(double x, double y, double z = 0.0) {
    core::Vec v;
    v[0] = x;
    v[1] = y;
    if constexpr (core::kDim == 3) {
        v[2] = z;
    }
    return v;
}

// value along the vertical (core::kVertical), zero elsewhere: e.g. gravity = vertical(-9.81).
inline core::Vec vertical(double value) {
    core::Vec v = core::Vec::Zero();
    v[core::kVertical] = value;
    return v;
}

// The vector of components component(a), a = d - 1 down to 0: the last component computed
// first, which is the order in which GCC evaluated the arguments of the tests' former
// Vec(x(rng), y(rng)), so that their pseudo-random 2D data stay the same.
template <class Component> core::Vec vec_from(Component&& component) {
    core::Vec v;
    for (int a = core::kDim - 1; a >= 0; --a) {
        v[a] = component(a);
    }
    return v;
}

// visit(cell) for the n^d cells of a lattice, cell = (i, j[, k]) with i fastest.
template <class Visit> void for_each_cell(int n, Visit&& visit) {
    const int layers = core::kDim == 3 ? n : 1;
    Eigen::Matrix<int, core::kDim, 1> cell;
    for (int k = 0; k < layers; ++k) {
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                cell[0] = i;
                cell[1] = j;
                if constexpr (core::kDim == 3) {
                    cell[2] = k;
                }
                visit(static_cast<const Eigen::Matrix<int, core::kDim, 1>&>(cell));
            }
        }
    }
}

// a x b of the vectors embedded in 3D (in 2D: (0, 0, a_x b_y - a_y b_x)).
inline Eigen::Vector3d cross3(const core::Vec& a, const core::Vec& b) {
    Eigen::Vector3d a3 = Eigen::Vector3d::Zero();
    Eigen::Vector3d b3 = Eigen::Vector3d::Zero();
    a3.head<core::kDim>() = a;
    b3.head<core::kDim>() = b;
    return a3.cross(b3);
}

// [[xx, xy], [yx, yy]] in 2D; in 3D the same block with zz in the corner (zero elsewhere).
inline core::Mat mat(double xx, double xy, double yx, double yy, double zz = 0.0) {
    core::Mat m = core::Mat::Zero();
    m(0, 0) = xx;
    m(0, 1) = xy;
    m(1, 0) = yx;
    m(1, 1) = yy;
    if constexpr (core::kDim == 3) {
        m(2, 2) = zz;
    }
    return m;
}

// The TOML array of vec(x, y, z): "[x, y]" in 2D, "[x, y, z]" in 3D, each component as written.
inline std::string toml_vec(const std::string& x, const std::string& y,
                            const std::string& z = "0.0") {
    return "[" + x + ", " + y + (core::kDim == 3 ? ", " + z : std::string()) + "]";
}

} // namespace fsi::testing
