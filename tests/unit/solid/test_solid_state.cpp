// SolidModel checkpoint and restart (solid_state.cpp): restored from a file, a model equals the
// one that wrote it bit for bit and continues identically, external forces included.
#include "fsi/core/checkpoint_file.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/geometry.hpp"
#include "fsi/solid/solid_model.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <unistd.h>

using namespace fsi::solid;
using fsi::core::Index;

namespace {

constexpr double kDx = 0.01;

SolidModel plate(double length = 0.2) {
    SolidParameters p;
    p.density = 2500.0;
    p.youngs_modulus = 1e6;
    p.poisson_ratio = 0.0;
    p.model = MaterialModel::saint_venant_kirchhoff;
    p.horizon = 3.015 * kDx;
    p.influence = Influence::gaussian;
    p.kinematics = Kinematics::second_order;
    p.stabilisation = 1.0;
    p.damping = 5.0;
    p.critical_stretch = 0.02; // some bonds break before the checkpoint
    // A plate in the plane; in 3D as thick (0.05 m) as it is high.
    std::vector<Vec> x =
        fsi::core::fill_box(Vec::Zero(), fsi::testing::vec(length, 0.05, 0.05), kDx);
    std::vector<double> v(x.size(), kDim == 2 ? kDx * kDx : kDx * kDx * kDx);
    SolidModel model(std::move(x), std::move(v), kDx, p);
    std::vector<Index> clamped;
    for (Index i = 0; i < model.size(); ++i) {
        if (model.reference_positions()[i][0] < 2 * kDx) {
            clamped.push_back(i);
        }
    }
    model.add_velocity_region(clamped, Vec::Zero(), 0.0);
    return model;
}

// scale: the force per tip particle [N/m] (2D); in 3D the same load per layer, scale dx [N].
void push(SolidModel& model, double scale) {
    if constexpr (kDim == 3) {
        scale *= kDx;
    }
    std::vector<Index> tip;
    for (Index i = 0; i < model.size(); ++i) {
        if (model.reference_positions()[i][0] > 0.18) {
            tip.push_back(i);
        }
    }
    model.set_external_forces(tip, std::vector<Vec>(tip.size(), fsi::testing::vec(0.0, scale)));
}

template <class T>
void expect_bitwise(std::span<const T> a, std::span<const T> b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(T)), 0) << what;
}

void expect_same_state(const SolidModel& a, const SolidModel& b) {
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.step_count(), b.step_count());
    EXPECT_EQ(a.broken_bond_count(), b.broken_bond_count());
    expect_bitwise(a.displacements(), b.displacements(), "displacements");
    expect_bitwise(a.velocities(), b.velocities(), "velocities");
    expect_bitwise(a.accelerations(), b.accelerations(), "accelerations");
    expect_bitwise(a.internal_forces(), b.internal_forces(), "internal forces");
    expect_bitwise(a.cauchy_stresses(), b.cauchy_stresses(), "stresses");
    EXPECT_EQ(a.energies().external_work, b.energies().external_work);
    EXPECT_EQ(a.energies().dissipated, b.energies().dissipated);
}

} // namespace

TEST(SolidModelState, RoundTripIsBitIdenticalAndContinuesIdentically) {
    SolidModel original = plate();
    push(original, 40.0);
    // In 3D a tenth of the stable step: the damaged plate (second-order kinematics, bonds
    // failing) turns unstable near t = 0.027 - 0.029 s whatever the step (measured at 0.5 and 0.25
    // of it; first-order or without failure it does not), and 400 steps of 0.1 reach t = 0.016 s
    // with 212 bonds broken at the checkpoint.
    const double dt = (kDim == 2 ? 0.5 : 0.1) * original.stable_time_step();
    for (int s = 0; s < 300; ++s) {
        original.step(dt);
    }
    // One directory per process: a 2D and a 3D build may run their tests at the same time.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("fsi_test_solid_state_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto file = dir / "solid.h5";
    {
        fsi::core::CheckpointWriter writer(file);
        original.write_state(writer);
        writer.commit();
    }
    SolidModel restored = plate();
    {
        fsi::core::CheckpointReader reader(file);
        restored.read_state(reader); // the external forces come with the state
    }
    expect_same_state(original, restored);
    for (int s = 0; s < 100; ++s) {
        original.step(dt);
        restored.step(dt);
    }
    expect_same_state(original, restored);

    SolidModel shorter = plate(0.15);
    fsi::core::CheckpointReader reader(file);
    EXPECT_THROW(shorter.read_state(reader), fsi::core::ConfigError);
}
