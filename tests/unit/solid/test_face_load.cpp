// The couple of an edge load acting on the face (fsi/solid/face_load.hpp): the loads at the
// particles with the couple have the net force and, about any point, the moment of the
// original loads placed on the face, dx/2 beyond the particles.
#include "fsi/solid/face_load.hpp"

#include "fsi/core/geometry.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

using namespace fsi::solid;
using fsi::core::kDim;
using fsi::testing::cross3;
using fsi::testing::vec;

namespace {

constexpr double kDx = 0.01;

struct Resultant {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    Eigen::Vector3d moment = Eigen::Vector3d::Zero(); // about `pivot`
};

Resultant resultant(const std::vector<Vec>& points, const std::vector<Vec>& forces,
                    const Vec& pivot) {
    Resultant r;
    for (std::size_t k = 0; k < points.size(); ++k) {
        Eigen::Vector3d f = Eigen::Vector3d::Zero();
        f.head<kDim>() = forces[k];
        r.force += f;
        r.moment += cross3(points[k] - pivot, forces[k]);
    }
    return r;
}

} // namespace

TEST(SolidFaceLoad, CoupleGivesTheMomentOfTheLoadOnTheFace) {
    // The outer layer of a block 0.2 x 0.1 (x 0.06) m, on every face, with uneven forces.
    const std::vector<Vec> body = fsi::core::fill_box(Vec::Zero(), vec(0.2, 0.1, 0.06), kDx);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int faces = 0;
    for (int axis = 0; axis < kDim; ++axis) {
        for (double sign : {1.0, -1.0}) {
            double extreme = -1e300;
            for (const Vec& x : body) {
                extreme = std::max(extreme, sign * x[axis]);
            }
            std::vector<Index> selected;
            std::vector<Vec> at_particles;
            for (Index i = 0; i < static_cast<Index>(body.size()); ++i) {
                if (sign * body[i][axis] > extreme - 0.5 * kDx) {
                    selected.push_back(i);
                    at_particles.push_back(body[i]);
                }
            }
            std::vector<Vec> forces(selected.size());
            for (Vec& f : forces) {
                f = fsi::testing::vec_from([&](int) { return 100.0 * (1.0 + u(rng)); });
            }
            const double r = sign * 0.5 * kDx;
            std::vector<Vec> on_face = at_particles;
            for (Vec& x : on_face) {
                x[axis] += r;
            }
            const Vec pivot = vec(0.03, -0.07, 0.11);
            const Resultant wanted = resultant(on_face, forces, pivot);
            const Resultant plain = resultant(at_particles, forces, pivot);
            std::vector<Vec> coupled = forces;
            ASSERT_TRUE(add_face_couple(body, selected, axis, r, coupled));
            const Resultant got = resultant(at_particles, coupled, pivot);
            const double scale = wanted.force.norm() * 0.1; // forces x the body's size
            // Sums of ~50 (~300) terms: round-off only.
            EXPECT_LT((got.force - wanted.force).norm(), 1e-12 * wanted.force.norm())
                << "axis " << axis << " sign " << sign;
            EXPECT_LT((got.moment - wanted.moment).norm(), 1e-12 * scale)
                << "axis " << axis << " sign " << sign;
            // Without the couple the moment is off by r e_axis x F: the check can fail.
            EXPECT_GT((plain.moment - wanted.moment).norm(), 1e-3 * scale);
            ++faces;
        }
    }
    EXPECT_EQ(faces, 2 * kDim);
}

TEST(SolidFaceLoad, FaceThatDoesNotSpanIsRefused) {
    // One particle (and in 3D one row) cannot carry a couple; the forces stay as they were.
    const std::vector<Vec> row = fsi::core::fill_box(Vec::Zero(), vec(0.01, 0.05, 0.01), kDx);
    const std::vector<Index> one{0};
    std::vector<Vec> force{vec(1.0, 2.0, 3.0)};
    EXPECT_FALSE(add_face_couple(row, one, 0, 0.5 * kDx, force));
    EXPECT_EQ(force[0], vec(1.0, 2.0, 3.0));
    if constexpr (kDim == 3) {
        std::vector<Index> all(row.size());
        for (Index i = 0; i < static_cast<Index>(row.size()); ++i) {
            all[i] = i;
        }
        std::vector<Vec> forces(row.size(), vec(1.0, 2.0, 3.0));
        EXPECT_FALSE(add_face_couple(row, all, 0, 0.5 * kDx, forces));
    }
}
