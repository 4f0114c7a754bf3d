// SolidSnapshot: the one snapshot of the solid (stand-alone and coupled runs): every dataset in
// both, the model's fields row by row, the fluid's forces and pressures on the band rows only.

#include "fsi/core/geometry.hpp"
#include "fsi/core/output.hpp"
#include "fsi/solid/solid_snapshot.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#if __has_include(<hdf5.h>)
#include <hdf5.h>
#else
#include <hdf5/serial/hdf5.h> // Debian keeps the serial headers in a subdirectory
#endif

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::Vec;
using fsi::solid::SolidModel;
using fsi::solid::SolidSnapshot;

class ScratchDirectory {
  public:
    ScratchDirectory() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() /
                ("fsi_test_solid_snapshot_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~ScratchDirectory() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }

  private:
    fs::path path_;
};

// The values of one dataset of the first snapshot (empty if it does not exist).
std::vector<double> read_field(const fs::path& file, const std::string& name) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
    H5Pset_file_locking(access, false, true); // the writer's setting
#endif
    const hid_t h5 = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, access);
    H5Pclose(access);
    std::vector<double> values;
    const std::string path = "/snapshots/000000/" + name;
    if (h5 >= 0 && H5Lexists(h5, path.c_str(), H5P_DEFAULT) > 0) {
        const hid_t dataset = H5Dopen2(h5, path.c_str(), H5P_DEFAULT);
        const hid_t space = H5Dget_space(dataset);
        values.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
        H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
        H5Sclose(space);
        H5Dclose(dataset);
    }
    if (h5 >= 0) {
        H5Fclose(h5);
    }
    return values;
}

// A 5 x 4 (x 3 in 3D) lattice block, displaced by a known field so that every row differs.
SolidModel displaced_block() {
    const double dx = 0.01;
    std::vector<Vec> points =
        fsi::core::fill_box(Vec::Zero(), fsi::testing::vec(0.05, 0.04, 0.03), dx);
    std::vector<double> volumes(points.size(), std::pow(dx, kDim));
    fsi::solid::SolidParameters parameters;
    parameters.density = 1000.0;
    parameters.youngs_modulus = 1e6;
    parameters.poisson_ratio = 0.25;
    parameters.horizon = 3.015 * dx;
    SolidModel model(points, volumes, dx, parameters);
    SolidModel::State state = model.checkpoint();
    for (std::size_t i = 0; i < state.displacement.size(); ++i) {
        state.displacement[i] = Vec::Constant(1e-4 * static_cast<double>(i + 1));
        state.velocity[i] = Vec::Constant(-2e-3 * static_cast<double>(i + 1));
    }
    model.restore(state);
    return model;
}

// Vectors are stored with 3 components, 2D ones padded with 0 (core/include/fsi/core/output.hpp).
constexpr std::size_t kStored = 3;

const char* const kFields[] = {"displacement", "velocity",           "stress",
                               "damage",       "reference_position", "released",
                               "interface",    "fluid_force",        "fluid_pressure"};

TEST(SolidSnapshot, StandAloneHasEveryFieldWithZeroCouplingFields) {
    ScratchDirectory dir;
    const SolidModel model = displaced_block();
    const std::size_t n = static_cast<std::size_t>(model.size());
    {
        fsi::core::SnapshotWriter writer(dir.path(), "solid");
        SolidSnapshot snapshot(model);
        snapshot.write(writer, model);
    }
    const fs::path file = dir.path() / "solid.h5";
    for (const char* name : kFields) {
        EXPECT_FALSE(read_field(file, name).empty()) << name;
    }
    const std::vector<double> u = read_field(file, "displacement");
    const std::vector<double> v = read_field(file, "velocity");
    const std::vector<double> X = read_field(file, "reference_position");
    ASSERT_EQ(u.size(), n * kStored);
    ASSERT_EQ(v.size(), n * kStored);
    ASSERT_EQ(X.size(), n * kStored);
    for (std::size_t k = 0; k < n; ++k) {
        for (int d = 0; d < kDim; ++d) {
            EXPECT_EQ(u[k * kStored + d], model.displacements()[k][d]);
            EXPECT_EQ(v[k * kStored + d], model.velocities()[k][d]);
            EXPECT_EQ(X[k * kStored + d], model.reference_positions()[k][d]);
        }
    }
    for (const char* name : {"interface", "fluid_force", "fluid_pressure", "released"}) {
        for (double value : read_field(file, name)) {
            EXPECT_EQ(value, 0.0) << name;
        }
    }
}

TEST(SolidSnapshot, CoupledPutsTheFluidLoadOnTheBandRows) {
    ScratchDirectory dir;
    const SolidModel model = displaced_block();
    const std::size_t n = static_cast<std::size_t>(model.size());
    const std::vector<Index> band{2, 7, 11};
    const std::vector<Vec> forces{Vec::Constant(1.5), Vec::Constant(-2.5), Vec::Constant(4.0)};
    const std::vector<double> pressures{100.0, 200.0, 300.0};
    {
        fsi::core::SnapshotWriter writer(dir.path(), "solid");
        SolidSnapshot snapshot(model, band);
        snapshot.write(writer, model, forces, pressures);
    }
    const fs::path file = dir.path() / "solid.h5";
    const std::vector<double> interface = read_field(file, "interface");
    const std::vector<double> force = read_field(file, "fluid_force");
    const std::vector<double> pressure = read_field(file, "fluid_pressure");
    ASSERT_EQ(interface.size(), n);
    ASSERT_EQ(force.size(), n * kStored);
    ASSERT_EQ(pressure.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
        const auto at = std::find(band.begin(), band.end(), static_cast<Index>(k));
        const bool in_band = at != band.end();
        const std::size_t b = static_cast<std::size_t>(at - band.begin());
        EXPECT_EQ(interface[k], in_band ? 1.0 : 0.0) << k;
        EXPECT_EQ(pressure[k], in_band ? pressures[b] : 0.0) << k;
        for (int d = 0; d < kDim; ++d) {
            EXPECT_EQ(force[k * kStored + d], in_band ? forces[b][d] : 0.0) << k;
        }
    }
    EXPECT_EQ(read_field(file, "reference_position").size(), n * kStored);
    EXPECT_EQ(read_field(file, "released").size(), n);
}

} // namespace
