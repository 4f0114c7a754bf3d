// Patch and conservation tests of the ULPH operators and pair forces (fluid_solver/solver.hpp).
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/fluid_probes.hpp"

#include "fluid_test_scene.hpp"
#include "fsi/core/error.hpp"
#include "fsi/fluid/free_surface.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/neighbour_cache.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace fsi::fluid;
using fsi::core::Box;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::kVertical;
using fsi::core::Mat;
using fsi::core::Vec;
using fsi::testing::vec;
using fsi::testing::vertical;

namespace {

constexpr double kDx = 0.01;
constexpr double kVolume = kDim == 2 ? kDx * kDx : kDx * kDx * kDx;

FluidParameters parameters() {
    return fsi::testing::fluid_test_parameters();
}

std::vector<Vec> lattice(int nx, int ny, double jitter, unsigned seed, Vec origin = Vec::Zero()) {
    return fsi::testing::fluid_lattice(nx, ny, jitter, seed, origin);
}

// Every horizontal coordinate of x inside (lo + margin, hi - margin).
bool horizontally_inside(const Vec& x, double lo, double hi, double margin) {
    for (int d = 0; d < kVertical; ++d) {
        if (!(x(d) > lo + margin && x(d) < hi - margin)) {
            return false;
        }
    }
    return true;
}

using fsi::testing::disordered_fluid;

bool interior(const Vec& x, double lo, double hi, double margin) {
    return (x.array() > lo + margin).all() && (x.array() < hi - margin).all();
}

} // namespace

TEST(FluidOperators, GradientOfLinearFieldIsExactOnJitteredLattice) {
    FluidModel solver(parameters(), disordered_fluid(24, 24, 7), WallInit{}, WallMotion{});
    solver.evaluate_rates();
    const Vec a = vec(3.0, -2.0, 1.5);
    std::vector<double> f;
    for (const Vec& x : solver.positions()) {
        f.push_back(a.dot(x) + 5.0);
    }
    const std::vector<Vec> grad = solver.gradient(f, {});
    int checked = 0;
    const double margin = solver.parameters().support_radius() + kDx;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        if (interior(solver.positions()[i], 0.0, 24 * kDx, margin)) {
            // M^-1 M a = a up to the round-off of summing ~40 (~180) terms and a 2x2 (3x3)
            // inverse
            EXPECT_LT((grad[i] - a).norm(), 1e-11 * a.norm());
            ++checked;
        }
    }
    EXPECT_GT(checked, 20);
    EXPECT_EQ(solver.fallback_count(), 0);
}

TEST(FluidOperators, DivergenceOfLinearFieldIsExactOnJitteredLattice) {
    FluidModel solver(parameters(), disordered_fluid(24, 24, 11), WallInit{}, WallMotion{});
    solver.evaluate_rates();
    Mat A = fsi::testing::mat(1.5, -0.5, 2.0, 0.25, -0.75);
    if constexpr (kDim == 3) {
        A(0, 2) = 0.5;
        A(2, 1) = -1.0;
    }
    std::vector<Vec> f;
    for (const Vec& x : solver.positions()) {
        f.push_back(A * x + vec(1.0, 2.0, 3.0));
    }
    const std::vector<double> div = solver.divergence(f, {});
    const double margin = solver.parameters().support_radius() + kDx;
    int checked = 0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        if (interior(solver.positions()[i], 0.0, 24 * kDx, margin)) {
            // same round-off argument as the gradient
            EXPECT_NEAR(div[i], A.trace(), 1e-11 * A.norm());
            ++checked;
        }
    }
    EXPECT_GT(checked, 20);
}

TEST(FluidOperators, UniformFlowHasNoDensityRateInTheInterior) {
    FluidInit init;
    init.position = lattice(20, 20, 0.25, 3);
    init.velocity.assign(init.position.size(), vec(0.7, -0.3, 0.2));
    FluidModel solver(parameters(), init, WallInit{}, WallMotion{});
    solver.evaluate_rates();
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        // v_J - v_I is exactly zero: every term vanishes
        EXPECT_EQ(solver.density_rates()[i], 0.0);
    }
}

// The tension treatments of apply_equation_of_state (FluidParameters::tension) on particles
// below, at and above rho0: reset_density changes the density, pressure_floor only the
// pressure.
TEST(FluidTension, PressureFloorBoundsThePressureAndLeavesTheDensity) {
    FluidInit init;
    init.position = lattice(3, 1, 0.0, 1);
    const std::vector<double> rho = {980.0, 1000.0, 1010.0};
    init.position.resize(rho.size());
    init.density = rho;
    FluidParameters p = parameters();
    const auto tait = [&](double r) { return tait_pressure(r, 1000.0, p.sound_speed, p.gamma); };
    const auto eos = [&](Tension tension, double floor) {
        p.tension = tension;
        p.pressure_floor = floor;
        FluidParticles particles = make_particles(init, p.rest_density, kVolume);
        apply_equation_of_state(particles, p, false);
        return particles;
    };
    const FluidParticles none = eos(Tension::none, 0.0);
    const FluidParticles reset = eos(Tension::reset_density, 0.0);
    const FluidParticles floor0 = eos(Tension::pressure_floor, 0.0);
    const FluidParticles floor1 = eos(Tension::pressure_floor, -1000.0);
    for (std::size_t i = 0; i < rho.size(); ++i) {
        EXPECT_EQ(none.rho[i], rho[i]);
        EXPECT_EQ(none.p[i], tait(rho[i]));
        EXPECT_EQ(floor0.rho[i], rho[i]); // the density is the continuity equation's
        EXPECT_EQ(floor1.rho[i], rho[i]);
        EXPECT_EQ(floor0.p[i], std::max(tait(rho[i]), 0.0));
        EXPECT_EQ(floor1.p[i], std::max(tait(rho[i]), -1000.0));
        EXPECT_EQ(reset.rho[i], std::max(rho[i], 1000.0));
        EXPECT_GE(reset.p[i], 0.0);
    }
    ASSERT_LT(tait(980.0), -1000.0); // the floors act on the first particle
    EXPECT_EQ(reset.rho[0], 1000.0);
    EXPECT_EQ(floor1.p[0], -1000.0);
    EXPECT_EQ(floor0.p[2], tait(1010.0)); // compression untouched
}

// A free block in uniform expansion v = k x: the continuity equation gives the interior
// drho/dt = -rho d k. With the pressure floor the densities follow it below rho0 (and the
// pressures stay at the floor); the density reset throws the expansion away.
TEST(FluidTension, PressureFloorKeepsTheContinuityStateOfAnExpandingBlock) {
    constexpr int n = 16;
    constexpr double k = 2.0; // [1/s]
    FluidInit init;
    init.position = lattice(n, n, 0.0, 1);
    const Vec centre = Vec::Constant(0.5 * n * kDx);
    for (const Vec& x : init.position) {
        init.velocity.push_back(k * (x - centre));
    }
    FluidParameters p = parameters();
    p.gravity = Vec::Zero();
    p.viscosity = 0.0;
    p.artificial_viscosity = 0.0;
    p.pressure_floor = 0.0;
    struct State {
        std::vector<Vec> positions;
        std::vector<double> densities, pressures;
        Index fluid_count() const { return static_cast<Index>(positions.size()); }
    };
    const auto run = [&](Tension tension) {
        p.tension = tension;
        FluidModel solver(p, init, WallInit{}, WallMotion{});
        const double dt = 1e-4;
        for (int s = 0; s < 10; ++s) {
            solver.step(dt);
        }
        return State{{solver.positions().begin(), solver.positions().end()},
                     {solver.densities().begin(), solver.densities().end()},
                     {solver.pressures().begin(), solver.pressures().end()}};
    };
    const State floor = run(Tension::pressure_floor);
    const State reset = run(Tension::reset_density);
    // No pressure acts (p = 0 at rho0, floored below), so x = x0 + v0 t, div v = d k / (1 + k t)
    // and rho = rho0 (1 + k t)^-d: 0.996 rho0 in 2D at t = 1 ms.
    const double expected = 1000.0 * std::pow(1.0 + k * 1e-3, -kDim);
    const double lo = centre(0) - 0.25 * n * kDx;
    const double hi = centre(0) + 0.25 * n * kDx;
    int checked = 0;
    for (Index i = 0; i < floor.fluid_count(); ++i) {
        EXPECT_EQ(floor.pressures[i], 0.0);
        EXPECT_GE(reset.densities[i], 1000.0);
        if (interior(floor.positions[i], lo, hi, 0.0)) {
            // within 1 % of the drop (the scheme's time error; the operator is exact here)
            EXPECT_NEAR(floor.densities[i], expected, 0.01 * (1000.0 - expected));
            ++checked;
        }
        if (interior(reset.positions[i], lo, hi, 0.0)) {
            EXPECT_EQ(reset.densities[i], 1000.0); // the expansion is lost
        }
    }
    EXPECT_GT(checked, 0);
}

// The kernel fill (free_surface.hpp) of a block of water: the brute-force sum of w V0 over the
// block, ~1 inside, below the threshold 0.85 on the top face and at corners, above it one row
// below the top face.
TEST(FluidTension, KernelFillFindsTheFreeSurface) {
    constexpr int n = 14;
    FluidInit init;
    init.position = lattice(n, n, 0.0, 1);
    init.density.assign(init.position.size(), 990.0); // the fill uses V0 = m / rho0 = dx^d
    const FluidParameters p = parameters();
    const fsi::core::GaussianKernel kernel(p.smoothing_length(), p.support_over_h);
    FluidParticles particles = make_particles(init, p.rest_density, kVolume);
    GhostSet ghosts;
    NeighbourCache points(p.support_radius(), p.neighbour_skin * p.support_radius());
    points.update(particles, ghosts, p, kernel, false, false);
    std::vector<double> fill;
    kernel_fill(points, particles, ghosts, kernel.value(0.0), p.rest_density, fill, false);
    ASSERT_EQ(fill.size(), init.position.size());
    const double v0 = 990.0 * kVolume / p.rest_density;
    Vec top = Vec::Constant((n / 2 + 0.5) * kDx); // the middle of the top face
    top(kVertical) = (n - 0.5) * kDx;
    Index interior_i = -1, top_i = -1, below_i = -1, corner_i = 0;
    for (Index i = 0; i < particles.count(); ++i) {
        double brute = 0.0;
        for (const Vec& xj : init.position) {
            brute += kernel.value((xj - init.position[i]).norm()) * v0;
        }
        EXPECT_NEAR(fill[i], brute, 1e-12 * brute);
        const Vec d = init.position[i] - top;
        if (d.norm() < 0.6 * kDx) {
            top_i = i;
        } else if ((d + vertical(kDx)).norm() < 0.6 * kDx) {
            below_i = i;
        } else if ((d + vertical(0.5 * n * kDx)).norm() < 0.6 * kDx) {
            interior_i = i;
        }
    }
    ASSERT_GE(top_i, 0);
    ASSERT_GE(below_i, 0);
    ASSERT_GE(interior_i, 0);
    EXPECT_GT(fill[interior_i], 0.99 * 0.99);
    EXPECT_LT(fill[top_i], 0.85);
    EXPECT_GT(fill[below_i], 0.85);
    EXPECT_LT(fill[corner_i], fill[top_i]);
}

// Tension::free_surface on a still block stretched to 0.99 rho0 (no gravity): after a step the
// particles at the surface (fill < 0.85) are at rho0 or above, p >= 0; the inside keeps its
// tension (rho < rho0, p < 0) -- the density is changed at the surface only.
TEST(FluidTension, FreeSurfaceConditionActsOnTheSurfaceOnly) {
    constexpr int n = 14;
    FluidInit init;
    init.position = lattice(n, n, 0.0, 1);
    init.density.assign(init.position.size(), 990.0);
    FluidParameters p = parameters();
    p.gravity = Vec::Zero();
    p.tension = Tension::free_surface;
    FluidModel solver(p, init, WallInit{}, WallMotion{});
    solver.step(1e-5);
    int surface = 0;
    int inside = 0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec x = solver.positions()[i];
        const bool deep = interior(x, 4.0 * kDx, (n - 4.0) * kDx, 0.0);
        const bool edge = !interior(x, 1.0 * kDx, (n - 1.0) * kDx, 0.0);
        if (edge) {
            EXPECT_GE(solver.densities()[i], 1000.0);
            EXPECT_GE(solver.pressures()[i], 0.0);
            ++surface;
        }
        if (deep) {
            EXPECT_LT(solver.densities()[i], 1000.0);
            EXPECT_LT(solver.pressures()[i], 0.0);
            ++inside;
        }
    }
    EXPECT_GT(surface, 0);
    EXPECT_GT(inside, 0);
}

TEST(FluidPairForces, ConserveLinearMomentumToRoundOff) {
    FluidModel solver(parameters(), disordered_fluid(20, 20, 5), WallInit{}, WallMotion{});
    solver.evaluate_rates();
    Vec total = Vec::Zero();
    double scale = 0.0;
    const Vec g = solver.parameters().gravity;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec f = solver.masses()[i] * (solver.accelerations()[i] - g);
        total += f;
        scale += f.norm();
    }
    ASSERT_GT(scale, 0.0);
    // pairwise antisymmetric forces cancel; only summation round-off (~N eps) remains
    EXPECT_LT(total.norm(), 1e-13 * scale);
}

TEST(FluidPairForces, ConserveAngularMomentumForPressureOnlyFlow) {
    // With sigma = -p I and alpha = 0 the pair force is f_IJ = -V_I V_J W_IJ (p_I M_I^-1 +
    // p_J M_J^-1) x_IJ, not parallel to x_IJ, so one pair's torque x_IJ x f_IJ need not vanish.
    // Their sum does: the p_I part summed over J is p_I V_I eps : (M_I^-1 sum_J V_J W_IJ x_IJ
    // x_IJ^T) = p_I V_I eps : (M_I^-1 M_I) = p_I V_I eps : I = 0, as M_I is that sum (the same
    // neighbours, weights and volumes), and likewise the p_J part. So the total torque is zero
    // up to summation round-off (~N eps of the scale), as the linear momentum above (in 3D
    // the torque is a vector: its norm).
    FluidParameters p = parameters();
    p.viscosity = 0.0;
    p.artificial_viscosity = 0.0;
    FluidModel solver(p, disordered_fluid(16, 16, 9), WallInit{}, WallMotion{});
    solver.evaluate_rates();
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    double scale = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec x = solver.positions()[i];
        const Vec f = solver.masses()[i] * (solver.accelerations()[i] - p.gravity);
        torque += fsi::testing::cross3(x, f);
        scale += x.norm() * f.norm();
    }
    ASSERT_GT(scale, 0.0);
    EXPECT_LT(torque.norm(), 1e-13 * scale);
}

TEST(FluidExternalGhosts, ReactionsBalanceFluidMomentumChangeToRoundOff) {
    FluidParameters p = parameters();
    FluidModel solver(p, disordered_fluid(16, 12, 21), WallInit{}, WallMotion{});
    // A patch of moving external ghosts below the fluid (the solid's interface band).
    const std::vector<Vec> ghosts = lattice(16, 4, 0.1, 4, vertical(-4 * kDx));
    const std::vector<double> volumes(ghosts.size(), kVolume);
    solver.add_external_ghosts(ghosts, volumes, true);
    std::vector<Vec> velocity(ghosts.size(), vec(0.2, 0.5, -0.1));
    std::vector<Vec> acceleration(ghosts.size(), vertical(3.0));
    solver.set_external_state(0.0, ghosts, velocity, acceleration);

    solver.evaluate_rates();
    Vec fluid = Vec::Zero();
    double scale = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec f = solver.masses()[i] * (solver.accelerations()[i] - p.gravity);
        fluid += f;
        scale += f.norm();
    }
    Vec reactions = Vec::Zero();
    for (const Vec& r : solver.external_reactions()) {
        reactions += r;
    }
    ASSERT_GT(reactions.norm(), 0.0);
    // fluid-fluid terms cancel, fluid-ghost terms are exact negatives: round-off only
    EXPECT_LT((fluid + reactions).norm(), 1e-13 * scale);

    // Over a whole predictor-corrector step: momentum change of the fluid + impulse on the
    // ghosts = dt * total weight.
    std::vector<Vec> v_before(solver.velocities().begin(), solver.velocities().end());
    solver.reset_external_impulses();
    const double dt = 0.2 * solver.stable_time_step().value();
    solver.step(dt);
    Vec balance = Vec::Zero();
    double mass = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        balance += solver.masses()[i] * (solver.velocities()[i] - v_before[i]);
        mass += solver.masses()[i];
    }
    for (const Vec& impulse : solver.external_impulses()) {
        balance += impulse;
    }
    balance -= dt * mass * p.gravity;
    EXPECT_LT(balance.norm(), 1e-13 * dt * scale);
}

// The plain momentum pass computes each pair force once and gives its negative to the other
// end; the general pass (here chosen by an artificial stress that is zero everywhere: no
// pressure is negative, and R = eps max(-p, 0)) computes it from both ends. Their accelerations and
// ghost reactions are the same bits, with and without the artificial viscosity, for both viscous
// operators.
TEST(FluidPairForces, PairsComputedOnceGiveTheBitsOfTheGatherFromBothEnds) {
    FluidInit init = disordered_fluid(16, 12, 31);
    for (double& rho : init.density) {
        rho = 1000.0 + std::abs(rho - 1000.0) + 1.0; // compressed: p > 0 everywhere
    }
    const std::vector<Vec> ghosts = lattice(16, 4, 0.1, 6, vertical(-4 * kDx));
    const std::vector<double> volumes(ghosts.size(), kVolume);
    const std::vector<Vec> velocity(ghosts.size(), vec(0.2, 0.5, -0.1));
    const std::vector<Vec> acceleration(ghosts.size(), Vec::Zero());
    for (const auto viscous : {ViscousOperator::laplacian, ViscousOperator::stress_divergence}) {
        for (const double alpha : {0.0, 0.1}) {
            FluidParameters p = parameters();
            p.gravity = Vec::Zero();
            p.viscous_operator = viscous;
            p.artificial_viscosity = alpha;
            FluidParameters general = p;
            general.artificial_stress = 0.3;
            FluidModel once(p, init, WallInit{}, WallMotion{});
            FluidModel both_ends(general, init, WallInit{}, WallMotion{});
            for (FluidModel* solver : {&once, &both_ends}) {
                solver->add_external_ghosts(ghosts, volumes, true);
                solver->set_external_state(0.0, ghosts, velocity, acceleration);
                solver->evaluate_rates();
            }
            for (const double pressure : both_ends.pressures()) {
                ASSERT_GT(pressure, 0.0);
            }
            for (const double pressure : both_ends.external_pressures()) {
                ASSERT_GE(pressure, 0.0); // 0 beyond the fluid's reach
            }
            for (Index i = 0; i < once.fluid_count(); ++i) {
                ASSERT_EQ(once.accelerations()[i], both_ends.accelerations()[i])
                    << "particle " << i;
            }
            double reaction_scale = 0.0;
            for (std::size_t s = 0; s < ghosts.size(); ++s) {
                ASSERT_EQ(once.external_reactions()[s], both_ends.external_reactions()[s])
                    << "ghost " << s;
                reaction_scale += once.external_reactions()[s].norm();
            }
            EXPECT_GT(reaction_scale, 0.0);
        }
    }
}

TEST(FluidWalls, GhostPressureReproducesHydrostatics) {
    FluidParameters p = parameters();
    p.viscosity = 0.0;
    const int nx = 30;
    const int ny = 20;
    const double depth = ny * kDx;
    FluidInit init;
    init.position = lattice(nx, ny, 0.0, 1);
    for (const Vec& x : init.position) {
        const double pressure = p.rest_density * 9.81 * (depth - x(kVertical));
        init.density.push_back(tait_density(pressure, p.rest_density, p.sound_speed, p.gamma));
    }
    WallInit walls;
    walls.position = lattice(nx + 8, 4, 0.0, 1, Vec::Constant(-4 * kDx));
    FluidModel solver(p, init, walls, WallMotion{});
    solver.evaluate_rates();
    int checked = 0;
    const double margin = p.support_radius() + kDx;
    for (Index s = 0; s < solver.ghost_count(); ++s) {
        const Vec x = solver.ghost_positions()[s];
        bool beyond = false;
        for (int d = 0; d < kVertical; ++d) {
            beyond = beyond || x(d) < margin || x(d) > nx * kDx - margin;
        }
        if (beyond) {
            continue; // the fluid block ends there
        }
        if (x(kVertical) < 0.5 * kDx - p.support_radius()) {
            EXPECT_EQ(solver.ghost_pressures()[s], 0.0); // no fluid neighbour: p = 0
            continue;
        }
        const double expected = p.rest_density * 9.81 * (depth - x(kVertical));
        // density varies by p/c0^2 ~ 0.5 %; its effect on the extrapolation is ~1e-4
        EXPECT_NEAR(solver.ghost_pressures()[s], expected, 1e-3 * expected);
        ++checked;
    }
    EXPECT_GT(checked, 40);
}

TEST(FluidWalls, HydrostaticColumnIsNearlyInEquilibriumAtStart) {
    // Interior particles of a hydrostatic column above a wall: acceleration << g.
    FluidParameters p = parameters();
    p.viscosity = 0.0;
    p.artificial_viscosity = 0.0;
    const int nx = 30;
    const int ny = 20;
    const double depth = ny * kDx;
    FluidInit init;
    init.position = lattice(nx, ny, 0.0, 1);
    for (const Vec& x : init.position) {
        const double pressure = p.rest_density * 9.81 * (depth - x(kVertical));
        init.density.push_back(tait_density(pressure, p.rest_density, p.sound_speed, p.gamma));
    }
    WallInit walls;
    walls.position = lattice(nx + 8, 4, 0.0, 1, Vec::Constant(-4 * kDx));
    FluidModel solver(p, init, walls, WallMotion{});
    solver.evaluate_rates();
    const double margin = p.support_radius() + kDx;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec x = solver.positions()[i];
        if (horizontally_inside(x, 0.0, nx * kDx, margin) && x(kVertical) < depth - margin) {
            // lattice value of M, uniform spacing: the balance is exact up to the EOS
            // nonlinearity; 5 % of g
            EXPECT_LT(solver.accelerations()[i].norm(), 0.05 * 9.81) << "particle " << i;
        }
    }
}

TEST(FluidDensityFilter, KeepsAUniformDensityUnchanged) {
    FluidParameters p = parameters();
    FluidInit init;
    init.position = lattice(20, 20, 0.25, 13);
    init.density.assign(init.position.size(), 1003.0);
    FluidModel solver(p, init, WallInit{}, WallMotion{});
    solver.evaluate_rates();
    solver.apply_density_filter();
    for (const double rho : solver.densities()) {
        // sum w m / sum w V with m = rho V: a Shepard average of a constant; round-off only
        EXPECT_NEAR(rho, 1003.0, 1e-10);
    }
}

TEST(FluidRobustness, UnstableStepNamesTheParticleAndRestoresTheState) {
    FluidParameters p = parameters();
    FluidInit init = disordered_fluid(10, 10, 17);
    // Particle 0 (checked first) is shot out of the domain within half a step.
    init.velocity[0] = vec(-1e6, 0.0);
    FluidModel solver(p, init, WallInit{}, WallMotion{});
    const std::vector<Vec> before(solver.positions().begin(), solver.positions().end());
    try {
        solver.step(1e-5);
        FAIL() << "expected a SimulationError";
    } catch (const fsi::core::SimulationError& error) {
        const std::string what = error.what();
        EXPECT_NE(what.find("fluid particle 0 at"), std::string::npos) << what;
        EXPECT_NE(what.find("left the domain"), std::string::npos) << what;
        EXPECT_NE(what.find("t = 5e-06 s"), std::string::npos) << what;
    }
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        EXPECT_EQ(solver.positions()[i], before[i]);
    }
    EXPECT_EQ(solver.step_count(), 0);
}

namespace {

// Open-top spray (FluidParameters::open_top): a disordered block on a floor of wall ghosts
// (own-kind shape tensors, kept in the point fields' ghost rows), and one lone particle far
// from it (beyond the support) just below the domain's top face, moving at `velocity`.
struct SprayScene {
    FluidParameters parameters;
    FluidInit fluid;
    WallInit walls;
    Index lone = 0; // its id
};

SprayScene spray_scene(const Vec& lone_position, const Vec& lone_velocity, bool open_top) {
    SprayScene s;
    s.parameters = parameters();
    s.parameters.ghost_shape = GhostShape::own_kind;
    s.parameters.open_top = open_top;
    s.parameters.density_filter_interval = 20;
    s.parameters.domain = Box{Vec::Constant(-0.2), Vec::Constant(0.5)};
    s.fluid = disordered_fluid(8, 8, 23);
    s.walls.position = lattice(14, 3, 0.0, 1, Vec::Constant(-3 * kDx));
    s.lone = static_cast<Index>(s.fluid.position.size() / 2); // mid-array: compaction shifts
    s.fluid.position.insert(s.fluid.position.begin() + s.lone, lone_position);
    s.fluid.velocity.insert(s.fluid.velocity.begin() + s.lone, lone_velocity);
    s.fluid.density.insert(s.fluid.density.begin() + s.lone, 1000.0);
    return s;
}

// A point `below` under the domain's top face, at x (and y in 3D) = `across`.
Vec under_the_top(double across, double below) {
    Vec x = Vec::Constant(across);
    x[kVertical] = 0.5 - below;
    return x;
}

double total_mass(const FluidModel& solver) {
    double m = 0.0;
    for (const double mi : solver.masses()) {
        m += mi;
    }
    return m;
}

} // namespace

TEST(FluidSpray, ParticleShotOutThroughTheOpenTopIsRemovedAndCounted) {
    // 20 m/s up, 1.5 mm below the top: still inside at the predictor's half step of 0.1 ms,
    // above it (by 0.5 mm) at the end of the step; far (0.4 m) from the block, so the others
    // never feel it.
    SprayScene s = spray_scene(under_the_top(0.05, 0.0015), vertical(20.0), true);
    const double m_lone = s.fluid.density[s.lone] * kVolume;
    FluidModel solver(s.parameters, s.fluid, s.walls, WallMotion{});
    const Index n0 = solver.fluid_count();
    const double m0 = total_mass(solver);
    // The same block without the lone particle: the reference for the others.
    SprayScene r = s;
    r.fluid.position.erase(r.fluid.position.begin() + s.lone);
    r.fluid.velocity.erase(r.fluid.velocity.begin() + s.lone);
    r.fluid.density.erase(r.fluid.density.begin() + s.lone);
    FluidModel reference(r.parameters, r.fluid, r.walls, WallMotion{});

    const double dt = 1e-4;
    solver.step(dt);
    reference.step(dt);
    ASSERT_EQ(solver.removed_count(), 1);
    ASSERT_EQ(solver.last_removed().size(), 1u);
    const RemovedParticle& gone = solver.last_removed()[0];
    EXPECT_EQ(gone.id, s.lone);
    EXPECT_GT(gone.position[kVertical], s.parameters.domain.upper[kVertical]);
    EXPECT_DOUBLE_EQ(gone.mass, m_lone);
    EXPECT_EQ(solver.fluid_count(), n0 - 1);
    EXPECT_DOUBLE_EQ(solver.removed_mass(), m_lone);
    // Mass: what remains plus what was removed is what there was (sums in another order).
    EXPECT_NEAR(total_mass(solver) + solver.removed_mass(), m0, 1e-12 * m0);
    for (const auto id : solver.fluid_ids()) {
        EXPECT_NE(id, s.lone);
    }
    // The points and lists were rebuilt for the compacted arrays (no periodic images here).
    EXPECT_EQ(static_cast<Index>(solver.point_origin().size()),
              solver.fluid_count() + solver.ghost_count());
    EXPECT_EQ(static_cast<Index>(solver.neighbour_list().offsets.size()),
              solver.fluid_count() + solver.ghost_count() + 1);
    const std::string line = describe_removal(gone, solver.time(), solver.step_count(), 1, m_lone);
    EXPECT_NE(line.find("fluid particle " + std::to_string(s.lone) + " at"), std::string::npos)
        << line;
    EXPECT_NE(line.find("open top"), std::string::npos) << line;

    // Every array indexed by fluid particle was compacted: the neighbour lists match the
    // compacted arrays, and the others go on exactly as without the lone particle, across a
    // spatial sort (every 100 steps) and density filters, with the walls' own-kind shape
    // tensors still in place.
    for (int k = 0; k < 120; ++k) {
        solver.step(dt);
        reference.step(dt);
    }
    EXPECT_EQ(solver.last_removed().size(), 0u);
    EXPECT_EQ(solver.removed_count(), 1);
    ASSERT_EQ(solver.fluid_count(), reference.fluid_count());
    EXPECT_EQ(static_cast<Index>(solver.neighbour_list().offsets.size()),
              static_cast<Index>(solver.point_origin().size()) + 1);
    std::vector<Index> row(static_cast<std::size_t>(n0), -1); // reference index by solver id
    for (Index j = 0; j < reference.fluid_count(); ++j) {
        const auto id = reference.fluid_ids()[j];
        row[static_cast<std::size_t>(id < s.lone ? id : id + 1)] = j;
    }
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Index j = row[static_cast<std::size_t>(solver.fluid_ids()[i])];
        ASSERT_GE(j, 0);
        EXPECT_LT((solver.positions()[i] - reference.positions()[j]).norm(), 1e-12)
            << "particle " << solver.fluid_ids()[i];
        EXPECT_NEAR(solver.densities()[i], reference.densities()[j], 1e-9);
    }
    for (Index g = 0; g < solver.ghost_count(); ++g) {
        EXPECT_NEAR(solver.ghost_pressures()[g], reference.ghost_pressures()[g], 1e-6);
    }

    // The probes' running count.
    FluidProbes probes({}, Box{Vec::Zero(), Vec::Constant(0.3)}, WallMotion{}, false);
    std::vector<double> values;
    probes.evaluate(solver, dt, values);
    ASSERT_EQ(probes.columns().back(), "diagnostics.removed_particles");
    EXPECT_EQ(values.back(), 1.0);
}

TEST(FluidSpray, ParticleLeavingThroughAClosedFaceStillStopsTheRunNamingIt) {
    const double dt = 1e-4;
    // Sideways out of an open tank, out of a closed one through the top, out through the top
    // and a side at once: each is the domain error naming the particle, the state restored,
    // nothing removed.
    Vec sideways = Vec::Zero();
    sideways[0] = 20.0;
    Vec corner = sideways;
    corner[kVertical] = 20.0;
    Vec beside = under_the_top(0.05, 0.1);
    beside[0] = 0.5 - 0.0015;
    Vec top_corner = under_the_top(0.05, 0.0015);
    top_corner[0] = 0.5 - 0.0015;
    struct Exit {
        const char* what;
        Vec position, velocity;
        bool open_top;
    };
    for (const Exit& exit :
         {Exit{"side of an open tank", beside, sideways, true},
          Exit{"top of a closed tank", under_the_top(0.05, 0.0015), vertical(20.0), false},
          Exit{"top corner of an open tank", top_corner, corner, true}}) {
        SCOPED_TRACE(exit.what);
        const SprayScene s = spray_scene(exit.position, exit.velocity, exit.open_top);
        FluidModel solver(s.parameters, s.fluid, s.walls, WallMotion{});
        const std::vector<Vec> before(solver.positions().begin(), solver.positions().end());
        try {
            solver.step(dt);
            FAIL() << "expected a SimulationError";
        } catch (const fsi::core::SimulationError& error) {
            const std::string what = error.what();
            EXPECT_NE(what.find("fluid particle " + std::to_string(s.lone) + " at"),
                      std::string::npos)
                << what;
            EXPECT_NE(what.find("left the domain"), std::string::npos) << what;
        }
        EXPECT_EQ(solver.removed_count(), 0);
        EXPECT_EQ(solver.fluid_count(), static_cast<Index>(before.size()));
        for (Index i = 0; i < solver.fluid_count(); ++i) {
            EXPECT_EQ(solver.positions()[i], before[i]);
        }
    }
}

namespace {

// Still fluid on a regular lattice with the linear pressure p = G . (x - x_c) (densities from
// the inverse EOS; a stiff c0 keeps the density variation ~1e-7, so volumes are uniform to that
// level). No gravity, viscosity or artificial viscosity: dv/dt is the pressure term alone.
struct LinearPressureLattice {
    static constexpr int kSide = kDim == 2 ? 36 : 24;
    Vec gradient = vec(3000.0, -2000.0, 1000.0); // [Pa/m]
    FluidParameters parameters;
    FluidInit init;
    explicit LinearPressureLattice(PressureGradient form) {
        parameters = ::parameters();
        parameters.sound_speed = 1000.0;
        parameters.viscosity = 0.0;
        parameters.artificial_viscosity = 0.0;
        parameters.gravity = Vec::Zero();
        parameters.pressure_gradient = form;
        init.position = lattice(kSide, kSide, 0.0, 1);
        const Vec centre = Vec::Constant(0.5 * kSide * kDx);
        for (const Vec& x : init.position) {
            init.density.push_back(tait_density(gradient.dot(x - centre), 1000.0,
                                                parameters.sound_speed, parameters.gamma));
        }
    }
    // The particle and all its neighbours have full lattice neighbourhoods (M_J = M_I).
    bool is_interior(const Vec& x) const {
        return interior(x, 0.0, kSide * kDx, 2.0 * parameters.support_radius() + kDx);
    }
};

} // namespace

TEST(FluidPressureGradient, UlphFormIsExactForLinearPressureOnLattice) {
    const LinearPressureLattice scene(PressureGradient::ulph);
    FluidModel solver(scene.parameters, scene.init, WallInit{}, WallMotion{});
    solver.evaluate_rates();
    int checked = 0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        if (scene.is_interior(solver.positions()[i])) {
            const Vec expected = -scene.gradient / solver.densities()[i];
            // exact on a full lattice with uniform volumes; the volumes differ by ~1e-7
            EXPECT_LT((solver.accelerations()[i] - expected).norm(), 1e-5 * expected.norm());
            ++checked;
        }
    }
    EXPECT_GT(checked, 200);
}

TEST(FluidPressureGradient, SphFormGivesTheLatticeSumTimesTheGradient) {
    const LinearPressureLattice scene(PressureGradient::sph);
    FluidModel solver(scene.parameters, scene.init, WallInit{}, WallMotion{});
    solver.evaluate_rates();
    // Known lattice error of the SPH gradient: for uniform rho and V, the symmetric form gives
    // -(1/rho) S G with S = sum_J V (-dW/dr / r) x_IJ x_IJ^T over the lattice (I in the
    // continuum; the lattice sum and the kernel's truncation at 3h make it differ).
    const auto& kernel = solver.kernel();
    const double radius = scene.parameters.support_radius();
    Mat lattice_sum = Mat::Zero();
    const int reach_z = kDim == 3 ? 5 : 0;
    for (int c = -reach_z; c <= reach_z; ++c) {
        for (int a = -5; a <= 5; ++a) {
            for (int b = -5; b <= 5; ++b) {
                const Vec x = vec(a * kDx, b * kDx, c * kDx);
                const double r = x.norm();
                if (r > 0.0 && r < radius) {
                    lattice_sum += (kVolume * -kernel.derivative(r) / r) * (x * x.transpose());
                }
            }
        }
    }
    Vec mean_error = Vec::Zero();
    int checked = 0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        if (scene.is_interior(solver.positions()[i])) {
            const Vec expected = -(lattice_sum * scene.gradient) / solver.densities()[i];
            // the same sum in another order, volumes uniform to ~1e-7
            EXPECT_LT((solver.accelerations()[i] - expected).norm(), 1e-5 * expected.norm());
            mean_error += solver.accelerations()[i] + scene.gradient / solver.densities()[i];
            ++checked;
        }
    }
    ASSERT_GT(checked, 200);
    mean_error /= checked;
    // The mean gradient is right to the lattice error of S (1 - S_xx = 0.11 % for h = 1.2 dx),
    // which is not zero: the SPH form is not exact even for a linear field on a lattice.
    const double relative = mean_error.norm() * 1000.0 / scene.gradient.norm();
    EXPECT_LT(relative, 0.005);
    EXPECT_GT(relative, 1e-4);
}

TEST(FluidPressureGradient, SphFormConservesLinearMomentumWithGhosts) {
    FluidParameters p = parameters();
    p.pressure_gradient = PressureGradient::sph;
    FluidModel solver(p, disordered_fluid(16, 12, 23), WallInit{}, WallMotion{});
    const std::vector<Vec> ghosts = lattice(16, 4, 0.1, 4, vertical(-4 * kDx));
    solver.add_external_ghosts(ghosts, std::vector<double>(ghosts.size(), kVolume), false);
    solver.set_external_state(0.0, ghosts, std::vector<Vec>(ghosts.size(), Vec::Zero()),
                              std::vector<Vec>(ghosts.size(), Vec::Zero()));
    solver.evaluate_rates();
    Vec total = Vec::Zero();
    double scale = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec f = solver.masses()[i] * (solver.accelerations()[i] - p.gravity);
        total += f;
        scale += f.norm();
    }
    for (const Vec& r : solver.external_reactions()) {
        total += r;
    }
    ASSERT_GT(scale, 0.0);
    // antisymmetric pair terms, ghost reactions their exact negatives: round-off only
    EXPECT_LT(total.norm(), 1e-13 * scale);
}

TEST(FluidWallGuard, MirrorsAParticleBeyondAFaceAndRecordsItsDepth) {
    FluidParameters p = parameters();
    p.guard_walls = true;
    p.guard_box = Box{Vec::Zero(), Vec::Constant(1.0)};
    FluidInit init;
    init.position = lattice(10, 10, 0.0, 1);
    init.position[0] = vec(2e-4, 0.5 * kDx, 0.5 * kDx);
    init.velocity.assign(init.position.size(), Vec::Zero());
    init.velocity[0] = vec(-5.0, 0.0); // crosses the face x = 0 within the step
    init.density.assign(init.position.size(), p.rest_density);
    FluidModel solver(p, init, WallInit{}, WallMotion{});
    solver.step(1e-4);
    EXPECT_EQ(solver.guard_events(), 1);
    const Vec x = solver.positions()[0];
    // mirrored about the face: x = 0 - x_beyond, the recorded depth (about 3e-4 m)
    EXPECT_DOUBLE_EQ(x(0), solver.guard_depth());
    EXPECT_GT(solver.guard_depth(), 2e-4);
    EXPECT_LT(solver.guard_depth(), 4e-4);
    EXPECT_EQ(solver.velocities()[0](0), 0.0); // the wall's normal velocity
}
