// Particle shifting (particle_shifting.hpp): the concentration gradient is the gradient of the
// kernel fill, it vanishes on a regular lattice, a crowded particle is moved away from the
// crowd and a surface particle not at all, and the shift carries mass, momentum and density
// with the particle unchanged.
#include "fsi/fluid/particle_shifting.hpp"

#include "fluid_test_scene.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/free_surface.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/point_fields.hpp"
#include "fsi/fluid/ulph_scheme.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fsi::fluid;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::Vec;

namespace {

constexpr double kDx = fsi::testing::kFluidDx;
constexpr double kVolume = kDim == 2 ? kDx * kDx : kDx * kDx * kDx;

struct Scene {
    FluidParameters p = fsi::testing::fluid_test_parameters();
    fsi::core::GaussianKernel kernel{p.smoothing_length(), p.support_over_h};
    FluidParticles particles;
    GhostSet ghosts;
    NeighbourCache points{p.support_radius(), p.neighbour_skin* p.support_radius()};

    explicit Scene(const FluidInit& init)
        : particles(make_particles(init, p.rest_density, kVolume)) {
        points.update(particles, ghosts, p, kernel, false, false);
    }
    std::vector<double> fill() {
        std::vector<double> out;
        kernel_fill(points, particles, ghosts, kernel.value(0.0), p.rest_density, out, false);
        return out;
    }
    std::vector<Vec> gradient() {
        std::vector<Vec> out;
        concentration_gradient(points, particles, ghosts, kernel, p.rest_density, out, false);
        return out;
    }
};

FluidInit block(int n, double jitter, unsigned seed) {
    FluidInit init;
    init.position = fsi::testing::fluid_lattice(n, n, jitter, seed);
    init.density.assign(init.position.size(), 1000.0);
    init.velocity.assign(init.position.size(), Vec::Zero());
    return init;
}

// The fill of particle i with i moved to x (the other particles where they are), brute force.
double fill_at(const FluidInit& init, Index i, const Vec& x, const Scene& scene) {
    double sum = scene.kernel.value(0.0) * kVolume;
    for (Index j = 0; j < static_cast<Index>(init.position.size()); ++j) {
        if (j != i) {
            sum += scene.kernel.value((init.position[j] - x).norm()) * kVolume;
        }
    }
    return sum;
}

} // namespace

// The shape pass sums the kernel fill and its gradient (FillOutputs) with the bits of
// kernel_fill and concentration_gradient, on a disordered block with walls, whose lists hold
// entries beyond the support (weight 0): the same terms in the same order.
TEST(FluidShifting, ShapePassGivesTheBitsOfKernelFillAndConcentrationGradient) {
    const FluidInit init = block(12, 0.3, 3);
    Scene scene(init);
    WallInit walls;
    for (int j = 0; j < 14; ++j) {
        Vec x = Vec::Zero();
        x(0) = (j - 1 + 0.5) * kDx;
        x(fsi::core::kVertical) = -0.5 * kDx;
        walls.position.push_back(x);
    }
    scene.ghosts.set_walls(walls, kVolume);
    scene.ghosts.add_external({}, {}, false, scene.p.rest_density);
    scene.points.update(scene.particles, scene.ghosts, scene.p, scene.kernel, false, false);
    Index beyond = 0;
    for (std::size_t q = 0; q < scene.points.weight.size(); ++q) {
        beyond += scene.points.weight[q] == 0.0 ? 1 : 0;
    }
    ASSERT_GT(beyond, 0) << "the lists should hold entries beyond the support";
    const std::vector<double> fill = scene.fill();
    const std::vector<Vec> gradient = scene.gradient();
    const double m0 = lattice_shape_value(scene.kernel, kDx);
    PointFields fields;
    fields.size(scene.particles.count(), scene.ghosts, kVolume, m0);
    UlphScheme scheme(scene.p, scene.kernel, m0);
    for (const bool parallel : {false, true}) {
        std::vector<double> fused_fill(fill.size(), -1.0);
        std::vector<Vec> fused_gradient(gradient.size(), Vec::Constant(-1.0));
        scheme.evaluate(scene.particles, scene.ghosts, scene.points, fields, parallel,
                        FillOutputs{fused_fill.data(), fused_gradient.data()});
        for (std::size_t i = 0; i < fill.size(); ++i) {
            ASSERT_EQ(fused_fill[i], fill[i]) << "particle " << i;
            ASSERT_EQ(fused_gradient[i], gradient[i]) << "particle " << i;
        }
    }
}

// grad C_I equals the central difference of the kernel fill as particle I moves, on a
// disordered block, for interior and surface particles alike.
TEST(FluidShifting, ConcentrationGradientIsTheGradientOfTheKernelFill) {
    const FluidInit init = block(10, 0.25, 7);
    Scene scene(init);
    const std::vector<Vec> gradient = scene.gradient();
    const double step = 1e-6;
    double largest = 0.0;
    int compared = 0;
    const double support = scene.p.support_radius();
    for (Index i = 0; i < scene.particles.count(); ++i) {
        // The truncated kernel's slope jumps at the support's edge: a difference across it
        // is not a derivative, so particles with a neighbour that close to it are left out.
        bool kink = false;
        for (const Vec& xj : init.position) {
            kink = kink || std::abs((xj - init.position[i]).norm() - support) < 10.0 * step;
        }
        if (kink) {
            continue;
        }
        ++compared;
        Vec numeric = Vec::Zero();
        for (int d = 0; d < kDim; ++d) {
            Vec e = Vec::Zero();
            e(d) = step;
            numeric(d) = (fill_at(init, i, init.position[i] + e, scene) -
                          fill_at(init, i, init.position[i] - e, scene)) /
                         (2.0 * step);
        }
        largest = std::max(largest, numeric.norm());
        EXPECT_LT((gradient[i] - numeric).norm(), 1e-6 * (1.0 + numeric.norm()) / kDx)
            << "particle " << i;
    }
    EXPECT_GT(compared, 0.8 * scene.particles.count());
    EXPECT_GT(largest, 0.2 / kDx); // the jitter and the edges give gradients of ~0.5 / dx
}

// On a regular lattice the concentration is uniform inside: no shift away from the edges.
TEST(FluidShifting, RegularLatticeInsideIsNotShifted) {
    const int n = 14;
    const FluidInit init = block(n, 0.0, 1);
    Scene scene(init);
    const std::vector<Vec> gradient = scene.gradient();
    const double margin = scene.p.support_radius() + 0.5 * kDx;
    int inside = 0;
    for (Index i = 0; i < scene.particles.count(); ++i) {
        const Vec x = init.position[i];
        if ((x.array() > margin).all() && (x.array() < n * kDx - margin).all()) {
            EXPECT_LT(gradient[i].norm(), 1e-10 / kDx);
            ++inside;
        }
    }
    EXPECT_GT(inside, 0);
}

// A particle pushed towards its neighbour (a contact) is crowded and shifted away from it by
// -A h |v| dt grad C; a particle of the block's surface, where the concentration falls
// outwards, is not crowded and stays where it is.
TEST(FluidShifting, CrowdedParticleMovesAwayAndSurfaceParticleStays) {
    const int n = 12;
    FluidInit init = block(n, 0.0, 1);
    // inside: x fastest, then up, then (3D) across
    const Index a = (kDim == 3 ? (n / 2) * n * n : 0) + (n / 2) * n + n / 2;
    const Index b = a + 1; // its neighbour along x
    ASSERT_NEAR((init.position[b] - init.position[a]).norm(), kDx, 1e-12);
    init.position[a](0) += 0.5 * kDx; // 0.5 dx from b
    Scene scene(init);
    const std::vector<Vec> gradient = scene.gradient();
    const std::vector<double> fill = scene.fill();
    // Any fill above the regular lattice's (0.9998) is crowding; the default threshold 1.02
    // was set on the 2D scenes (in 3D this one contact gives 1.017, docs/fluid.md).
    const double min_fill = 1.0;
    EXPECT_GT(fill[a], min_fill); // crowded
    const Vec v = Vec::Constant(0.5);
    const double h = scene.p.smoothing_length();
    const double dt = 1e-4;
    const Vec shift = particle_shift(gradient[a], v, fill[a], min_fill, 2.0, h, dt);
    EXPECT_LT(shift(0), 0.0); // away from b
    EXPECT_NEAR(shift.norm(), 2.0 * h * v.norm() * dt * gradient[a].norm(), 1e-15);
    EXPECT_LT(shift.norm(), v.norm() * dt); // a fraction of the particle's own displacement
    // The lattice's own particles: the surface rows and a corner are below the threshold,
    // though the concentration falls steeply outwards there.
    const Index corner = 0;
    EXPECT_LT(fill[corner], 0.85);
    EXPECT_GT(gradient[corner].norm(), 0.2 / kDx);
    EXPECT_EQ(particle_shift(gradient[corner], v, fill[corner], min_fill, 2.0, h, dt), Vec::Zero());
    int crowded = 0; // only a and the particles whose support a moved in
    for (Index i = 0; i < scene.particles.count(); ++i) {
        if (fill[i] >= min_fill) {
            EXPECT_LT((init.position[i] - init.position[a]).norm(), scene.p.support_radius()) << i;
            ++crowded;
        }
    }
    EXPECT_GE(crowded, 2);
}

// In a step of the model the shift moves positions only: the total mass and momentum and
// every density are those of the same step without shifting; the positions differ.
TEST(FluidShifting, StepWithShiftingConservesMassAndMomentum) {
    const FluidInit init = fsi::testing::disordered_fluid(10, 10, 3);
    FluidParameters plain = fsi::testing::fluid_test_parameters();
    FluidParameters shifted = plain;
    shifted.shifting = Shifting::fickian;
    FluidModel a(plain, init, WallInit{}, WallMotion{});
    FluidModel b(shifted, init, WallInit{}, WallMotion{});
    a.step(1e-4);
    b.step(1e-4);
    double moved = 0.0;
    Vec pa = Vec::Zero();
    Vec pb = Vec::Zero();
    for (Index i = 0; i < a.fluid_count(); ++i) {
        EXPECT_EQ(a.densities()[i], b.densities()[i]);
        EXPECT_EQ(a.velocities()[i], b.velocities()[i]);
        pa += a.masses()[i] * a.velocities()[i];
        pb += b.masses()[i] * b.velocities()[i];
        moved = std::max(moved, (a.positions()[i] - b.positions()[i]).norm());
    }
    EXPECT_EQ(pa, pb);
    EXPECT_GT(moved, 0.0);
    EXPECT_NEAR(b.largest_shift(), moved, 1e-12 * moved); // x + shift - x: round-off
}

// Velocity Verlet shifts after the spatial sort at the start of a step, before that step's
// evaluation, with the gradient of the evaluation that ended the step before: the gradient
// follows its particles through the sort. A run sorting every 3 steps and one never sorting
// reach the same positions to round-off (the sort reorders the sums), far below the shifts.
TEST(FluidShifting, VerletShiftsSortedParticlesWithTheirOwnGradients) {
    const FluidInit init = fsi::testing::disordered_fluid(10, 10, 3);
    FluidParameters p = fsi::testing::fluid_test_parameters();
    p.shifting = Shifting::fickian;
    p.integrator = TimeIntegrator::velocity_verlet;
    FluidParameters sorting = p;
    sorting.sort_interval = 3;
    FluidParameters unsorted = p;
    unsorted.sort_interval = 0;
    FluidModel a(sorting, init, WallInit{}, WallMotion{});
    FluidModel b(unsorted, init, WallInit{}, WallMotion{});
    for (int k = 0; k < 10; ++k) {
        a.step(1e-4);
        b.step(1e-4);
    }
    ASSERT_GT(a.sort_count(), 0);
    ASSERT_EQ(b.sort_count(), 0);
    ASSERT_GT(b.largest_shift(), 0.0);
    std::vector<Index> row_of_id(static_cast<std::size_t>(b.fluid_count()), -1);
    for (Index j = 0; j < b.fluid_count(); ++j) {
        row_of_id[static_cast<std::size_t>(b.fluid_ids()[j])] = j;
    }
    double largest = 0.0;
    for (Index i = 0; i < a.fluid_count(); ++i) {
        const Index j = row_of_id[static_cast<std::size_t>(a.fluid_ids()[i])];
        largest = std::max(largest, (a.positions()[i] - b.positions()[j]).norm());
    }
    EXPECT_LT(largest, 1e-6 * b.largest_shift()) << "largest shift " << b.largest_shift();
}
