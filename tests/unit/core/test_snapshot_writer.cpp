// SnapshotWriter: HDF5 content, XDMF sidecar consistency, zero-particle snapshots, errors.

#include "fsi/core/output.hpp"

#include <gtest/gtest.h>

#if __has_include(<hdf5.h>)
#include <hdf5.h>
#else
#include <hdf5/serial/hdf5.h> // Debian keeps the serial headers in a subdirectory
#endif

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fsi::core::Error;
using fsi::core::FieldView;
using fsi::core::kDim;
using fsi::core::ParticleId;
using fsi::core::Vec;

class ScratchDirectory {
  public:
    ScratchDirectory() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() / ("fsi_test_snapshot_" + std::to_string(::getpid()) +
                                             "_" + info->test_suite_name() + "_" + info->name());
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

// Read-only view of an HDF5 file with the few queries the tests need.
class H5Reader {
  public:
    explicit H5Reader(const fs::path& file) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
        // Same locking setting as the writer: HDF5 refuses to reopen a file with another one.
        H5Pset_file_locking(access, false, true);
#endif
        file_ = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, access);
        H5Pclose(access);
    }
    ~H5Reader() {
        if (file_ >= 0) {
            H5Fclose(file_);
        }
    }
    H5Reader(const H5Reader&) = delete;
    H5Reader& operator=(const H5Reader&) = delete;
    bool is_open() const {
        return file_ >= 0;
    }

    // Dimensions of a dataset, empty if it does not exist.
    std::vector<hsize_t> shape(const std::string& path) const {
        std::vector<hsize_t> dims;
        if (H5Lexists(file_, path.c_str(), H5P_DEFAULT) <= 0) {
            return dims;
        }
        const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
        if (dataset < 0) {
            return dims;
        }
        const hid_t space = H5Dget_space(dataset);
        const int rank = H5Sget_simple_extent_ndims(space);
        dims.resize(rank > 0 ? rank : 0);
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        H5Sclose(space);
        H5Dclose(dataset);
        return dims;
    }

    template <class T> std::vector<T> read(const std::string& path, hid_t memory_type) const {
        const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
        EXPECT_GE(dataset, 0) << path;
        const hid_t space = H5Dget_space(dataset);
        std::vector<T> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
        if (!values.empty()) {
            EXPECT_GE(H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                      0);
        }
        H5Sclose(space);
        H5Dclose(dataset);
        return values;
    }

    template <class T>
    T attribute(const std::string& object, const std::string& name, hid_t memory_type) const {
        T value{};
        const hid_t attribute =
            H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
        EXPECT_GE(attribute, 0) << object << " @" << name;
        EXPECT_GE(H5Aread(attribute, memory_type, &value), 0);
        H5Aclose(attribute);
        return value;
    }

    std::string string_attribute(const std::string& object, const std::string& name) const {
        const hid_t attribute =
            H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
        EXPECT_GE(attribute, 0) << object << " @" << name;
        const hid_t type = H5Aget_type(attribute);
        std::string value(H5Tget_size(type), '\0');
        EXPECT_GE(H5Aread(attribute, type, value.data()), 0);
        H5Tclose(type);
        H5Aclose(attribute);
        return value.substr(0, value.find('\0'));
    }

  private:
    hid_t file_ = -1;
};

std::string read_file(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// A small particle set with known values: particle i sits at (i, -i), pressure 100 i,
// velocity (i, 2 i), ids 1000 + i.
struct Sample {
    explicit Sample(std::size_t n, double scale = 1.0) {
        for (std::size_t i = 0; i < n; ++i) {
            const double x = static_cast<double>(i) * scale;
            ids.push_back(1000 + static_cast<ParticleId>(i));
            Vec position = Vec::Zero();
            position[0] = x;
            position[1] = -x;
            positions.push_back(position);
            pressure.push_back(100.0 * x);
            for (int c = 0; c < kDim; ++c) {
                velocity.push_back(x * (c + 1));
            }
            for (int c = 0; c < 4; ++c) {
                stress.push_back(x + 0.25 * c);
            }
        }
    }
    std::vector<FieldView> fields() const {
        return {FieldView{"pressure", pressure, 1, "Pa"},
                FieldView{"velocity", velocity, kDim, "m/s"}, FieldView{"stress", stress, 4, "Pa"}};
    }
    std::vector<ParticleId> ids;
    std::vector<Vec> positions;
    std::vector<double> pressure, velocity, stress;
};

// One DataItem of the XDMF file: declared dimensions and the HDF5 dataset it points to.
struct XdmfItem {
    std::vector<hsize_t> dims;
    std::string file;
    std::string dataset;
};

std::vector<XdmfItem> parse_xdmf_data_items(const std::string& xml) {
    std::vector<XdmfItem> items;
    const std::regex item_pattern(
        R"re(<DataItem Dimensions="([0-9 ]+)"[^>]*Format="HDF">([^:<]+):([^<]+)</DataItem>)re");
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item_pattern);
         it != std::sregex_iterator(); ++it) {
        XdmfItem item;
        std::istringstream dims((*it)[1].str());
        hsize_t d = 0;
        while (dims >> d) {
            item.dims.push_back(d);
        }
        item.file = (*it)[2].str();
        item.dataset = (*it)[3].str();
        items.push_back(item);
    }
    return items;
}

std::size_t count_occurrences(const std::string& text, const std::string& word) {
    std::size_t count = 0;
    for (auto pos = text.find(word); pos != std::string::npos; pos = text.find(word, pos + 1)) {
        ++count;
    }
    return count;
}

TEST(CoreSnapshotWriter, XdmfNamesOnlyDatasetsThatExistWithDeclaredShape) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "fluid");
    const std::vector<std::size_t> sizes = {5, 0, 3};
    for (std::size_t k = 0; k < sizes.size(); ++k) {
        const Sample sample(sizes[k]);
        const auto fields = sample.fields();
        writer.write(0.1 * static_cast<double>(k), static_cast<std::int64_t>(10 * k), sample.ids,
                     sample.positions, fields);
    }
    const std::string xml = read_file(writer.xdmf_path());
    EXPECT_NE(xml.find("<Xdmf Version=\"3.0\""), std::string::npos);
    EXPECT_NE(xml.find("CollectionType=\"Temporal\""), std::string::npos);
    EXPECT_EQ(count_occurrences(xml, "TopologyType=\"Polyvertex\""), sizes.size());
    EXPECT_EQ(count_occurrences(xml, "<Time Value="), sizes.size());

    const auto items = parse_xdmf_data_items(xml);
    // Per snapshot: vertex list, position, id and three fields.
    ASSERT_EQ(items.size(), 6 * sizes.size()) << xml;
    H5Reader reader(writer.h5_path());
    ASSERT_TRUE(reader.is_open());
    for (const auto& item : items) {
        EXPECT_EQ(item.file, "fluid.h5");
        EXPECT_EQ(reader.shape(item.dataset), item.dims) << item.dataset;
    }
    // The Polyvertex connectivity of a 5-particle grid is 0..4.
    EXPECT_EQ(reader.read<std::int64_t>("/topology/polyvertex_5", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
}

TEST(CoreSnapshotWriter, XdmfDeclaresVectorsWithThreeComponentsAndTimes) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "solid");
    const Sample sample(4);
    const auto fields = sample.fields();
    writer.write(0.25, 7, sample.ids, sample.positions, fields);
    const std::string xml = read_file(writer.xdmf_path());
    EXPECT_NE(xml.find("<Time Value=\"0.25\"/>"), std::string::npos) << xml;
    EXPECT_NE(xml.find(kDim == 2 ? "GeometryType=\"XY\"" : "GeometryType=\"XYZ\""),
              std::string::npos);
    EXPECT_NE(xml.find("Name=\"velocity\" AttributeType=\"Vector\""), std::string::npos);
    EXPECT_NE(xml.find("Name=\"pressure\" AttributeType=\"Scalar\""), std::string::npos);
    EXPECT_NE(xml.find("Name=\"stress\" AttributeType=\"Matrix\""), std::string::npos);
    EXPECT_NE(xml.find("<DataItem Dimensions=\"4 3\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">solid.h5:/snapshots/000000/velocity</DataItem>"),
              std::string::npos)
        << xml;
}

TEST(CoreSnapshotWriter, SymmetricTensorIsWrittenAsFullTensorParaViewShowsAsOne) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "solid");
    const Sample sample(2);
    // A symmetric stress in Voigt order (2D xx, yy, xy; 3D xx, yy, zz, xy, yz, xz), every
    // value distinct so that a component in the wrong place shows.
    const int voigt_components = kDim == 2 ? 3 : 6;
    std::vector<double> voigt;
    for (int i = 0; i < 2; ++i) {
        for (int c = 0; c < voigt_components; ++c) {
            voigt.push_back(10.0 * (i + 1) + c + 1);
        }
    }
    const std::vector<FieldView> fields = {FieldView{"stress", voigt, voigt_components, "Pa"}};
    writer.write(0.0, 0, sample.ids, sample.positions, fields);
    const std::string xml = read_file(writer.xdmf_path());
    EXPECT_NE(xml.find("Name=\"stress\" AttributeType=\"Tensor\""), std::string::npos) << xml;
    EXPECT_NE(xml.find("<DataItem Dimensions=\"2 9\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">solid.h5:/snapshots/000000/stress</DataItem>"),
              std::string::npos)
        << xml;
    H5Reader reader(writer.h5_path());
    const std::string dataset = "/snapshots/000000/stress";
    EXPECT_EQ(reader.shape(dataset), (std::vector<hsize_t>{2, 9}));
    EXPECT_EQ(reader.attribute<int>(dataset, "components", H5T_NATIVE_INT), voigt_components);
    // Row by row: xx, xy, xz, yx, yy, yz, zx, zy, zz (2D: no zz, yz, xz, written as 0).
    std::vector<double> expected;
    for (int i = 0; i < 2; ++i) {
        const double* v = &voigt[static_cast<std::size_t>(i * voigt_components)];
        if (kDim == 2) {
            expected.insert(expected.end(), {v[0], v[2], 0.0, v[2], v[1], 0.0, 0.0, 0.0, 0.0});
        } else {
            expected.insert(expected.end(), {v[0], v[3], v[5], v[3], v[1], v[4], v[5], v[4], v[2]});
        }
    }
    EXPECT_EQ(reader.read<double>(dataset, H5T_NATIVE_DOUBLE), expected);
}

TEST(CoreSnapshotWriter, HdfContentRoundTrips) {
    ScratchDirectory scratch;
    const Sample first(6, 0.5);
    const Sample second(2, 3.0);
    fs::path h5;
    {
        fsi::core::SnapshotWriter writer(scratch.path(), "fluid");
        const auto fields1 = first.fields();
        writer.write(0.0, 0, first.ids, first.positions, fields1);
        const auto fields2 = second.fields();
        writer.write(1.5e-3, 42, second.ids, second.positions, fields2);
        EXPECT_EQ(writer.snapshot_count(), 2u);
        h5 = writer.h5_path();
    }
    H5Reader reader(h5);
    ASSERT_TRUE(reader.is_open());
    EXPECT_EQ(reader.attribute<int>("/", "dimension", H5T_NATIVE_INT), kDim);
    EXPECT_EQ(reader.attribute<double>("/snapshots/000001", "time", H5T_NATIVE_DOUBLE), 1.5e-3);
    EXPECT_EQ(reader.attribute<std::int64_t>("/snapshots/000001", "step", H5T_NATIVE_INT64), 42);

    const std::string g = "/snapshots/000000/";
    EXPECT_EQ(reader.read<std::int64_t>(g + "id", H5T_NATIVE_INT64), first.ids);
    EXPECT_EQ(reader.read<double>(g + "pressure", H5T_NATIVE_DOUBLE), first.pressure);
    EXPECT_EQ(reader.read<double>(g + "stress", H5T_NATIVE_DOUBLE), first.stress);
    EXPECT_EQ(reader.shape(g + "position"), (std::vector<hsize_t>{6, hsize_t(kDim)}));
    const auto positions = reader.read<double>(g + "position", H5T_NATIVE_DOUBLE);
    for (std::size_t i = 0; i < first.positions.size(); ++i) {
        for (int c = 0; c < kDim; ++c) {
            EXPECT_EQ(positions[i * kDim + c], first.positions[i][c]);
        }
    }
    // Vectors come back as 3 columns; the given components are exact, the padding is zero.
    const auto velocity = reader.read<double>(g + "velocity", H5T_NATIVE_DOUBLE);
    ASSERT_EQ(velocity.size(), 6u * 3u);
    for (std::size_t i = 0; i < 6; ++i) {
        for (int c = 0; c < 3; ++c) {
            const double expected = c < kDim ? first.velocity[i * kDim + c] : 0.0;
            EXPECT_EQ(velocity[i * 3 + c], expected);
        }
    }
    EXPECT_EQ(reader.attribute<int>(g + "velocity", "components", H5T_NATIVE_INT), kDim);
    EXPECT_EQ(reader.string_attribute(g + "velocity", "unit"), "m/s");
    EXPECT_EQ(reader.string_attribute(g + "pressure", "unit"), "Pa");
}

TEST(CoreSnapshotWriter, ZeroParticleSnapshotIsWritten) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "empty");
    const Sample sample(0);
    const auto fields = sample.fields();
    writer.write(0.0, 0, sample.ids, sample.positions, fields);
    EXPECT_EQ(writer.snapshot_count(), 1u);
    H5Reader reader(writer.h5_path());
    ASSERT_TRUE(reader.is_open());
    EXPECT_EQ(reader.shape("/snapshots/000000/id"), (std::vector<hsize_t>{0}));
    EXPECT_EQ(reader.shape("/snapshots/000000/position"), (std::vector<hsize_t>{0, hsize_t(kDim)}));
    EXPECT_EQ(reader.shape("/snapshots/000000/pressure"), (std::vector<hsize_t>{0}));
}

TEST(CoreSnapshotWriter, EarlierSnapshotsReadableWhileWriterIsOpen) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "fluid");
    const Sample sample(3);
    const auto fields = sample.fields();
    writer.write(0.0, 0, sample.ids, sample.positions, fields);
    writer.write(0.1, 1, sample.ids, sample.positions, fields);
    // Copy the file as it is on disk now: this is what a crash right here would leave.
    const fs::path copy = scratch.path() / "copy.h5";
    fs::copy_file(writer.h5_path(), copy);
    H5Reader reader(copy);
    ASSERT_TRUE(reader.is_open()) << "flushed file is not readable";
    EXPECT_EQ(reader.read<double>("/snapshots/000001/pressure", H5T_NATIVE_DOUBLE),
              sample.pressure);
}

TEST(CoreSnapshotWriter, FileReadableAfterWriterDestroyedMidRun) {
    ScratchDirectory scratch;
    fs::path h5;
    fs::path xmf;
    {
        auto writer = std::make_unique<fsi::core::SnapshotWriter>(scratch.path(), "solid");
        const Sample sample(4);
        const auto fields = sample.fields();
        writer->write(0.0, 0, sample.ids, sample.positions, fields);
        h5 = writer->h5_path();
        xmf = writer->xdmf_path();
        writer.reset(); // run aborted: no special finishing call
    }
    H5Reader reader(h5);
    ASSERT_TRUE(reader.is_open());
    EXPECT_EQ(reader.shape("/snapshots/000000/id"), (std::vector<hsize_t>{4}));
    EXPECT_EQ(parse_xdmf_data_items(read_file(xmf)).size(), 6u);
    EXPECT_FALSE(fs::exists(xmf.string() + ".tmp"));
}

TEST(CoreSnapshotWriter, MovedWriterContinuesTheSameFiles) {
    ScratchDirectory scratch;
    const Sample sample(2);
    const auto fields = sample.fields();
    fsi::core::SnapshotWriter first(scratch.path(), "fluid");
    first.write(0.0, 0, sample.ids, sample.positions, fields);
    fsi::core::SnapshotWriter second = std::move(first);
    second.write(0.1, 1, sample.ids, sample.positions, fields);
    EXPECT_EQ(second.snapshot_count(), 2u);
    EXPECT_EQ(parse_xdmf_data_items(read_file(second.xdmf_path())).size(), 12u);
    H5Reader reader(second.h5_path());
    EXPECT_EQ(reader.shape("/snapshots/000001/id"), (std::vector<hsize_t>{2}));
}

TEST(CoreSnapshotWriter, MismatchedFieldSizeThrowsNamingField) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "fluid");
    const Sample sample(3);
    const std::vector<double> short_field = {1.0, 2.0};
    const std::vector<FieldView> fields = {FieldView{"density", short_field}};
    try {
        writer.write(0.0, 0, sample.ids, sample.positions, fields);
        FAIL() << "a field with too few values was written";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("density"), std::string::npos) << error.what();
    }
    EXPECT_EQ(writer.snapshot_count(), 0u);
}

TEST(CoreSnapshotWriter, InvalidOrDuplicateFieldNamesThrow) {
    ScratchDirectory scratch;
    fsi::core::SnapshotWriter writer(scratch.path(), "fluid");
    const Sample sample(2);
    const std::vector<FieldView> slash = {FieldView{"a/b", sample.pressure}};
    EXPECT_THROW(writer.write(0.0, 0, sample.ids, sample.positions, slash), Error);
    const std::vector<FieldView> twice = {FieldView{"p", sample.pressure},
                                          FieldView{"p", sample.pressure}};
    EXPECT_THROW(writer.write(0.0, 0, sample.ids, sample.positions, twice), Error);
    const std::vector<FieldView> reserved = {FieldView{"id", sample.pressure}};
    EXPECT_THROW(writer.write(0.0, 0, sample.ids, sample.positions, reserved), Error);
}

TEST(CoreSnapshotWriter, UnwritableDirectoryErrorNamesFile) {
    ScratchDirectory scratch;
    const fs::path missing = scratch.path() / "missing";
    try {
        fsi::core::SnapshotWriter writer(missing, "fluid");
        FAIL() << "writer created a file in a missing directory";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find((missing / "fluid.h5").string()),
                  std::string::npos)
            << error.what();
    }
}

} // namespace

namespace {

// A synthetic FSI run in `dir`: a collapsing water column (pressure) beside a bending plate
// (displacement), five snapshots each, and probes.csv. `while_open` runs before the writers
// are closed, as a reader of a run still in progress would.
template <class WhileOpen> void write_synthetic_fsi_run(const fs::path& dir, WhileOpen while_open) {
    constexpr double rho_g = 1000.0 * 9.81; // [Pa/m] hydrostatic gradient of water
    const double column_width = 0.146;
    const double column_height = 0.292;
    const double fluid_dx = 0.004;
    const double plate_left = 0.292;
    const double plate_height = 0.08;
    const double solid_dx = 0.002;
    fsi::core::SnapshotWriter fluid(dir, "fluid");
    fsi::core::SnapshotWriter solid(dir, "solid");
    fsi::core::ProbeWriter probes(dir / "probes.csv",
                                  {"tip.ux", "tip.uy", "gauge1.h", "energy.energy", "cfl"});
    for (int k = 0; k <= 4; ++k) {
        const double t = 0.05 * k;
        const double stretch = 1.0 + 4.0 * t; // column spreads, height falls
        std::vector<ParticleId> ids;
        std::vector<Vec> positions;
        std::vector<double> pressure, velocity;
        for (int i = 0; i * fluid_dx < column_width; ++i) {
            for (int j = 0; j * fluid_dx < column_height; ++j) {
                Vec x = Vec::Zero();
                x[0] = (i + 0.5) * fluid_dx * stretch;
                x[1] = (j + 0.5) * fluid_dx / stretch;
                ids.push_back(static_cast<ParticleId>(positions.size()));
                positions.push_back(x);
                pressure.push_back(rho_g * (column_height / stretch - x[1]));
                for (int c = 0; c < kDim; ++c) {
                    velocity.push_back(c == 0 ? 4.0 * x[0] / stretch : -4.0 * x[1] / stretch);
                }
            }
        }
        const std::vector<FieldView> fluid_fields = {FieldView{"pressure", pressure, 1, "Pa"},
                                                     FieldView{"velocity", velocity, kDim, "m/s"}};
        fluid.write(t, 100 * k, ids, positions, fluid_fields);

        const double tip = 0.045 * std::sin(3.0 * t); // [m] tip deflection
        std::vector<ParticleId> solid_ids;
        std::vector<Vec> solid_positions;
        std::vector<double> displacement;
        for (int i = 0; i * solid_dx < 0.012; ++i) {
            for (int j = 0; j * solid_dx < plate_height; ++j) {
                const double y = (j + 0.5) * solid_dx;
                const double ux = tip * (y / plate_height) * (y / plate_height);
                Vec x = Vec::Zero();
                x[0] = plate_left + (i + 0.5) * solid_dx + ux;
                x[1] = y;
                solid_ids.push_back(static_cast<ParticleId>(solid_positions.size()));
                solid_positions.push_back(x);
                for (int c = 0; c < kDim; ++c) {
                    displacement.push_back(c == 0 ? ux : 0.0);
                }
            }
        }
        const std::vector<FieldView> solid_fields = {
            FieldView{"displacement", displacement, kDim, "m"}};
        solid.write(t, 100 * k, solid_ids, solid_positions, solid_fields);
    }
    for (int n = 0; n <= 200; ++n) {
        const double t = 0.001 * n;
        const std::vector<double> row = {0.045 * std::sin(3.0 * t), -1e-4 * t,
                                         column_height / (1.0 + 4.0 * t), 0.5 * t * t, 0.3};
        probes.write(t, row);
    }
    while_open();
}

// The plotting script must read what the writer writes. Set FSI_PLOT_DEMO_DIR to keep the
// synthetic run and its figures for inspection.
TEST(CorePlotRun, DrawsSnapshotAndProbeFiguresFromWriterOutput) {
    const fs::path python = "/usr/bin/python3";
    if (!fs::exists(python)) {
        GTEST_SKIP() << "no /usr/bin/python3";
    }
    ScratchDirectory scratch;
    const char* keep = std::getenv("FSI_PLOT_DEMO_DIR");
    const fs::path run = keep != nullptr ? fs::path(keep) : scratch.path() / "run";
    fsi::core::prepare_output_directory(run, true);
    const fs::path script = fs::path(FSI_SOURCE_DIR) / "scripts" / "plot_run.py";
    const std::string command = python.string() + " '" + script.string() + "' '" + run.string() +
                                "' --count 3 > '" + (run / "plot_run.log").string() + "' 2>&1";
    // The script runs while this process still has the .h5 files open for writing.
    int status = -1;
    write_synthetic_fsi_run(run, [&] { status = std::system(command.c_str()); });
    ASSERT_EQ(status, 0) << read_file(run / "plot_run.log");
    std::size_t snapshots = 0;
    std::size_t probe_figures = 0;
    for (const auto& entry : fs::directory_iterator(run / "plots")) {
        const std::string name = entry.path().filename().string();
        EXPECT_GT(entry.file_size(), 1000u) << name;
        snapshots += name.rfind("snapshot_", 0) == 0 ? 1 : 0;
        probe_figures += name.rfind("probe_", 0) == 0 ? 1 : 0;
    }
    EXPECT_EQ(snapshots, 3u);
    EXPECT_EQ(probe_figures, 4u); // probes "tip", "gauge1", "energy" and the bare "cfl"
}

} // namespace
