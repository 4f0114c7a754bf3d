// FluidModel checkpoint and restart (fluid_state.cpp): a solver restored from a file equals
// the one that wrote it bit for bit, and both continue identically (the Verlet candidates,
// the step counter of the density filter and the spatial sort, the wall shape tensors).
#include "fsi/core/checkpoint_file.hpp"
#include "fsi/core/error.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "test_lattice.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <span>
#include <string>
#include <unistd.h>

using namespace fsi::fluid;
using fsi::core::Box;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::kVertical;
using fsi::core::Vec;
using fsi::testing::vec;

namespace {

constexpr double kDx = 0.01;
constexpr int kLayers = kDim == 2 ? 1 : 3; // points across (along y) in 3D

FluidParameters parameters(TimeIntegrator integrator = TimeIntegrator::predictor_corrector) {
    FluidParameters p;
    p.integrator = integrator;
    p.dx = kDx;
    p.sound_speed = 20.0;
    p.viscosity = 1e-2;
    p.artificial_viscosity = 0.1;
    p.gravity = fsi::testing::vertical(-9.81);
    p.density_filter_interval = 7; // filter and sort cadences cross the checkpoint
    p.sort_interval = 5;
    p.ghost_shape = GhostShape::own_kind; // wall shape tensors computed once, at the start
    p.domain = Box{Vec::Constant(-1.0), Vec::Constant(2.0)};
    // The shipped free-surface treatment: its kernel fill outlives a step (the next EOS reads
    // it) and crosses the sort, the filter and the checkpoint with the particles.
    p.tension = Tension::free_surface;
    p.pressure_floor = 0.0;
    return p;
}

// nx points along x by ny up (by kLayers across in 3D), jittered.
std::vector<Vec> lattice(int nx, int ny, Vec origin, double jitter, unsigned seed) {
    return fsi::testing::jittered_lattice(nx, ny, kLayers, kDx, jitter, seed, origin);
}

// A disordered block above a floor of wall ghosts, with one band of external ghosts.
struct Scene {
    FluidInit fluid;
    WallInit walls;
    std::vector<Vec> band;
    std::vector<double> band_volumes;
};

Scene setup() {
    Scene s;
    s.fluid.position = lattice(20, 14, Vec::Zero(), 0.2, 3);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (std::size_t k = 0; k < s.fluid.position.size(); ++k) {
        s.fluid.velocity.push_back(fsi::testing::vec_from([&](int) { return u(rng); }));
    }
    s.walls.position = lattice(28, 4, Vec::Constant(-4 * kDx), 0.0, 1);
    s.band = lattice(2, 6, vec(0.25, 0.0), 0.0, 1);
    s.band_volumes.assign(s.band.size(), kDim == 2 ? kDx * kDx : kDx * kDx * kDx);
    return s;
}

FluidModel make_solver(const Scene& s, const FluidParameters& p = parameters()) {
    FluidModel solver(p, s.fluid, s.walls, WallMotion{});
    solver.add_external_ghosts(s.band, s.band_volumes, true);
    const std::vector<Vec> velocity(s.band.size(), vec(0.05, 0.0));
    const std::vector<Vec> acceleration(s.band.size(), Vec::Zero());
    solver.set_external_state(0.0, s.band, velocity, acceleration);
    return solver;
}

template <class T>
void expect_bitwise(std::span<const T> a, std::span<const T> b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(T)), 0) << what;
}

void expect_same_state(const FluidModel& a, const FluidModel& b) {
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.step_count(), b.step_count());
    EXPECT_EQ(a.neighbour_search_count(), b.neighbour_search_count());
    EXPECT_EQ(a.evaluation_count(), b.evaluation_count());
    EXPECT_EQ(a.sort_count(), b.sort_count());
    expect_bitwise(a.fluid_ids(), b.fluid_ids(), "ids");
    expect_bitwise(a.positions(), b.positions(), "positions");
    expect_bitwise(a.velocities(), b.velocities(), "velocities");
    expect_bitwise(a.densities(), b.densities(), "densities");
    expect_bitwise(a.pressures(), b.pressures(), "pressures");
    expect_bitwise(a.accelerations(), b.accelerations(), "accelerations");
    expect_bitwise(a.ghost_pressures(), b.ghost_pressures(), "ghost pressures");
    expect_bitwise(a.external_impulses(), b.external_impulses(), "impulses");
    expect_bitwise(a.pair_weights(), b.pair_weights(), "pair weights");
    expect_bitwise(std::span<const Index>(a.neighbour_list().indices),
                   std::span<const Index>(b.neighbour_list().indices), "neighbour list");
}

std::filesystem::path scratch(const std::string& name) {
    // One directory per process: a 2D and a 3D build may run their tests at the same time.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("fsi_test_solver_state_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

class FluidSolverStateOf : public ::testing::TestWithParam<TimeIntegrator> {};
// `original` written to a checkpoint `name` and read into `restored`: the two are the same,
// and stay the same over 17 more steps of dt (across the filter, every 7, and sort, every 5).
void expect_restart_continues_identically(FluidModel& original, FluidModel& restored,
                                          const std::string& name, double dt) {
    const auto file = scratch(name);
    {
        fsi::core::CheckpointWriter writer(file);
        original.write_state(writer);
        writer.commit();
    }
    {
        fsi::core::CheckpointReader reader(file);
        restored.read_state(reader);
    }
    expect_same_state(original, restored);
    for (int k = 0; k < 17; ++k) {
        original.step(dt);
        restored.step(dt);
    }
    expect_same_state(original, restored);
}

} // namespace

// With either integrator (velocity Verlet also carries the rates of the last evaluation into
// the next step, and whether they are still those of the state).
TEST_P(FluidSolverStateOf, RoundTripIsBitIdenticalAndContinuesIdentically) {
    const Scene s = setup();
    FluidModel original = make_solver(s, parameters(GetParam()));
    const double dt = 2e-4;
    for (int k = 0; k < 23; ++k) {
        original.step(dt);
    }
    FluidModel restored = make_solver(s, parameters(GetParam()));
    restored.step(dt); // a different state and history, all of it overwritten
    expect_restart_continues_identically(original, restored, "fluid.h5", dt);
}

TEST(FluidSolverState, CheckpointAfterAnOpenTopRemovalRestoresAndContinuesIdentically) {
    // One particle of the set-up far above the block, rising through the open top: removed at
    // the first step. A checkpoint after it holds one particle fewer than the set-up starts
    // with; a solver built from the set-up restores it and both go on bit for bit.
    Scene s = setup();
    Vec high = Vec::Constant(0.05);
    high[kVertical] = 2.0 - 0.0015;
    s.fluid.position.insert(s.fluid.position.begin() + 7, high);
    s.fluid.velocity.insert(s.fluid.velocity.begin() + 7, fsi::testing::vertical(20.0));
    FluidParameters p = parameters();
    p.open_top = true;
    FluidModel original = make_solver(s, p);
    const Index n0 = original.fluid_count();
    const double dt = 2e-4;
    original.step(dt);
    ASSERT_EQ(original.removed_count(), 1);
    ASSERT_EQ(original.fluid_count(), n0 - 1);
    for (int k = 0; k < 11; ++k) {
        original.step(dt);
    }
    FluidModel restored = make_solver(s, p);
    expect_restart_continues_identically(original, restored, "removed.h5", dt);
    EXPECT_EQ(restored.removed_count(), 1);
    EXPECT_EQ(restored.removed_mass(), original.removed_mass());
}

INSTANTIATE_TEST_SUITE_P(FluidSolverState, FluidSolverStateOf,
                         ::testing::Values(TimeIntegrator::predictor_corrector,
                                           TimeIntegrator::velocity_verlet),
                         [](const auto& info) {
                             return info.param == TimeIntegrator::velocity_verlet
                                        ? "verlet"
                                        : "predictor_corrector";
                         });

TEST(FluidSolverState, CheckpointOfAnotherSetUpIsRefusedNamingTheFile) {
    Scene s = setup();
    FluidModel original = make_solver(s);
    const auto file = scratch("other.h5");
    {
        fsi::core::CheckpointWriter writer(file);
        original.write_state(writer);
        writer.commit();
    }
    s.fluid.position.pop_back();
    s.fluid.velocity.pop_back();
    FluidModel other = make_solver(s);
    fsi::core::CheckpointReader reader(file);
    try {
        other.read_state(reader);
        FAIL() << "accepted a checkpoint of another particle count";
    } catch (const fsi::core::ConfigError& error) {
        EXPECT_NE(std::string(error.what()).find(file.string()), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find("another case"), std::string::npos);
    }
}
