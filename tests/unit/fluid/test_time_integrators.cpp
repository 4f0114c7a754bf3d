// The fluid's two time integrators (FluidParameters::integrator): the predictor-corrector
// (2-47) and velocity Verlet. A uniform acceleration (each scheme's exact discrete fall), the
// number of rate evaluations per step, momentum balance with external ghosts, and the order in
// time.
#include "fsi/fluid/fluid_model.hpp"

#include "fluid_test_scene.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace fsi::fluid;
using fsi::core::Box;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::kVertical;
using fsi::core::Vec;
using fsi::testing::vec;
using fsi::testing::vertical;

namespace {

constexpr double kDx = 0.01;
constexpr double kVolume = kDim == 2 ? kDx * kDx : kDx * kDx * kDx;

FluidParameters parameters(TimeIntegrator integrator) {
    FluidParameters p = fsi::testing::fluid_test_parameters();
    p.integrator = integrator;
    return p;
}

std::string name(TimeIntegrator integrator) {
    return integrator == TimeIntegrator::velocity_verlet ? "verlet" : "predictor_corrector";
}

std::vector<Vec> lattice(int nx, int ny, double jitter, unsigned seed, Vec origin = Vec::Zero()) {
    return fsi::testing::fluid_lattice(nx, ny, jitter, seed, origin);
}

using fsi::testing::disordered_fluid;

class Integrators : public ::testing::TestWithParam<TimeIntegrator> {};

} // namespace

// A jittered block at rest density with one velocity everywhere: p = 0, every velocity
// difference is zero, so every pair force and density rate is exactly zero and the block falls
// with a = g. Velocity Verlet is exact for a constant acceleration: x = x0 + v0 t + g t^2 / 2.
// The paper's predictor-corrector (2-47) moves x with v^{n+1} (x^{n+1} = x^n + dt v^{n+1}), so
// after n steps x = x0 + v0 t + g t (t + dt) / 2: the exact fall plus g t dt / 2, first order in
// dt. Both give v = v0 + g t. Up to round-off in each case. Verlet evaluates the rates once
// per step (plus once at the start), the predictor-corrector twice.
TEST_P(Integrators, UniformFallIsExactAndCountsItsEvaluations) {
    const FluidParameters p = parameters(GetParam());
    FluidInit init;
    init.position = lattice(12, 10, 0.25, 3);
    const Vec v0 = vec(0.3, -0.2, 0.1);
    init.velocity.assign(init.position.size(), v0);
    init.density.assign(init.position.size(), p.rest_density);
    FluidModel solver(p, init, WallInit{}, WallMotion{});
    const double dt = 1e-4;
    const int steps = 40;
    for (int n = 0; n < steps; ++n) {
        solver.step(dt);
    }
    const double t = solver.time();
    double worst_x = 0.0;
    double worst_v = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        const Vec x0 = init.position[solver.fluid_ids()[i]];
        const double fall = GetParam() == TimeIntegrator::velocity_verlet ? t : t + dt;
        worst_x = std::max(
            worst_x, (solver.positions()[i] - (x0 + t * v0 + (0.5 * t * fall) * p.gravity)).norm());
        worst_v = std::max(worst_v, (solver.velocities()[i] - (v0 + t * p.gravity)).norm());
        EXPECT_EQ(solver.densities()[i], p.rest_density) << "particle " << i;
    }
    EXPECT_LT(worst_x, 1e-14) << name(GetParam());
    EXPECT_LT(worst_v, 1e-13) << name(GetParam());
    const std::int64_t expected =
        GetParam() == TimeIntegrator::velocity_verlet ? steps + 1 : 2 * steps;
    EXPECT_EQ(solver.evaluation_count(), expected) << name(GetParam());
}

// Over several steps with moving external ghosts below the fluid: momentum change of the fluid
// + impulse on the ghosts = the time integral of gravity, to round-off (the impulse is what the
// fluid's momentum update used: for Verlet the mean of the two ends' reactions).
TEST_P(Integrators, ExternalImpulsesBalanceFluidMomentumChange) {
    const FluidParameters p = parameters(GetParam());
    FluidModel solver(p, disordered_fluid(16, 12, 21, 1.0), WallInit{}, WallMotion{});
    const std::vector<Vec> ghosts = lattice(16, 4, 0.1, 4, vertical(-4 * kDx));
    const std::vector<double> volumes(ghosts.size(), kVolume);
    solver.add_external_ghosts(ghosts, volumes, true);
    std::vector<Vec> velocity(ghosts.size(), vec(0.2, 0.5, -0.1));
    std::vector<Vec> acceleration(ghosts.size(), vertical(3.0));
    solver.set_external_state(0.0, ghosts, velocity, acceleration);
    solver.evaluate_rates();
    double scale = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        scale += (solver.masses()[i] * (solver.accelerations()[i] - p.gravity)).norm();
    }
    Vec momentum_before = Vec::Zero();
    double mass = 0.0;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        momentum_before += solver.masses()[i] * solver.velocities()[i];
        mass += solver.masses()[i];
    }
    solver.reset_external_impulses();
    const double dt = 0.2 * solver.stable_time_step().value();
    const int steps = 5;
    for (int n = 0; n < steps; ++n) {
        solver.step(dt);
    }
    Vec balance = -momentum_before;
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        balance += solver.masses()[i] * solver.velocities()[i];
    }
    Vec impulses = Vec::Zero();
    for (const Vec& impulse : solver.external_impulses()) {
        impulses += impulse;
    }
    ASSERT_GT(impulses.norm(), 0.0);
    balance += impulses;
    balance -= (steps * dt) * mass * p.gravity;
    EXPECT_LT(balance.norm(), 1e-13 * steps * dt * scale) << name(GetParam());
}

// Order in time: a disordered block (velocities 0.05 m/s, densities within 1 %) run to T = 2 ms
// with dt = T/8, T/16, T/32 against a run with T/128; the RMS position error's ratio per
// halving is ~4 for a second-order scheme, ~2 for a first-order one. Velocity Verlet is second
// order (measured ratios 5.6 and 4.3). The paper's predictor-corrector (2-47) is first order in
// the positions (the uniform fall above; measured ratios 2.66 and 2.61, tending to 2): its
// velocity update is second order, its position update x^{n+1} = x^n + dt v^{n+1} is not. The
// bounds separate the two behaviours. Short enough that no pair crosses the support, where the
// truncated kernel's jump would break the order.
TEST_P(Integrators, PositionErrorHasTheSchemesOrderInTime) {
    const FluidParameters p = parameters(GetParam());
    const FluidInit init = disordered_fluid(10, 10, 11, 0.05);
    const double t_end = 2e-3;
    const auto run = [&](int steps) {
        FluidModel solver(p, init, WallInit{}, WallMotion{});
        for (int n = 0; n < steps; ++n) {
            solver.step(t_end / steps);
        }
        std::vector<Vec> x(init.position.size());
        for (Index i = 0; i < solver.fluid_count(); ++i) {
            x[solver.fluid_ids()[i]] = solver.positions()[i];
        }
        return x;
    };
    const std::vector<Vec> reference = run(128);
    const auto error = [&](int steps) {
        const std::vector<Vec> x = run(steps);
        double sum = 0.0;
        for (std::size_t k = 0; k < x.size(); ++k) {
            sum += (x[k] - reference[k]).squaredNorm();
        }
        return std::sqrt(sum / static_cast<double>(x.size()));
    };
    const double e8 = error(8);
    const double e16 = error(16);
    const double e32 = error(32);
    ASSERT_GT(e32, 0.0);
    const std::string errors = name(GetParam()) + ": errors " + std::to_string(e8) + ", " +
                               std::to_string(e16) + ", " + std::to_string(e32);
    if (GetParam() == TimeIntegrator::velocity_verlet) {
        EXPECT_GT(e8 / e16, 3.5) << errors;
        EXPECT_GT(e16 / e32, 3.5) << errors;
    } else {
        for (const double ratio : {e8 / e16, e16 / e32}) {
            EXPECT_GT(ratio, 1.8) << errors;
            EXPECT_LT(ratio, 3.2) << errors;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(FluidTimeIntegrators, Integrators,
                         ::testing::Values(TimeIntegrator::predictor_corrector,
                                           TimeIntegrator::velocity_verlet),
                         [](const auto& info) { return name(info.param); });
