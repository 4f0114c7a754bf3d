// Checkpoint files (checkpoint_file.hpp) and the restart modes of the outputs (output.hpp):
// values come back bit for bit, a truncated or foreign file is refused naming it, probes.csv
// and the snapshot file continue after the checkpoint with later rows and snapshots dropped.

#include "fsi/core/checkpoint_file.hpp"
#include "fsi/core/output.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fsi::core::CheckpointReader;
using fsi::core::CheckpointWriter;
using fsi::core::ConfigError;
using fsi::core::Mat;
using fsi::core::Vec;

fs::path scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path path =
        fs::temp_directory_path() /
        ("fsi_test_checkpoint_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
    return path;
}

std::string read_file(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::string error_of(const std::function<void()>& action) {
    try {
        action();
    } catch (const ConfigError& error) {
        return error.what();
    }
    return "(no ConfigError)";
}

} // namespace

TEST(CoreCheckpointFile, EveryTypeRoundTripsBitForBit) {
    const fs::path file = scratch() / "state.h5";
    double scalar = -0.0;
    std::int64_t count = -(std::int64_t{1} << 50);
    std::int32_t index = -7;
    std::uint64_t bytes = std::numeric_limits<std::uint64_t>::max();
    bool flag = true;
    std::vector<double> values{1.0 / 3.0, std::numeric_limits<double>::quiet_NaN(), -0.0, 1e-310};
    std::vector<Vec> vectors{Vec::Constant(0.1), Vec::Constant(-2.0 / 7.0)};
    std::vector<Mat> matrices{Mat::Identity() / 3.0};
    std::vector<std::uint8_t> flags{0, 1, 255};
    std::vector<std::int32_t> empty;
    std::string text = "[case]\nname = \"x\"\n";
    {
        CheckpointWriter writer(file);
        EXPECT_TRUE(fs::exists(fs::path(file.string() + ".tmp")));
        writer("a.scalar", scalar);
        writer("a.count", count);
        writer("a.index", index);
        writer("a.bytes", bytes);
        writer("a.flag", flag);
        writer("a.values", values);
        writer("a.vectors", vectors);
        writer("a.matrices", matrices);
        writer("a.flags", flags);
        writer("a.empty", empty);
        writer("a.text", text);
        EXPECT_FALSE(fs::exists(file)); // only complete files carry the final name
        writer.commit();
    }
    EXPECT_FALSE(fs::exists(fs::path(file.string() + ".tmp")));
    CheckpointReader reader(file);
    double scalar_back = 1.0;
    std::int64_t count_back = 0;
    std::int32_t index_back = 0;
    std::uint64_t bytes_back = 0;
    bool flag_back = false;
    std::vector<double> values_back;
    std::vector<Vec> vectors_back;
    std::vector<Mat> matrices_back;
    std::vector<std::uint8_t> flags_back;
    std::vector<std::int32_t> empty_back{1, 2};
    std::string text_back;
    reader("a.scalar", scalar_back);
    reader("a.count", count_back);
    reader("a.index", index_back);
    reader("a.bytes", bytes_back);
    reader("a.flag", flag_back);
    reader("a.values", values_back);
    reader("a.vectors", vectors_back);
    reader("a.matrices", matrices_back);
    reader("a.flags", flags_back);
    reader("a.empty", empty_back);
    reader("a.text", text_back);
    EXPECT_TRUE(std::signbit(scalar_back));
    EXPECT_EQ(count_back, count);
    EXPECT_EQ(index_back, index);
    EXPECT_EQ(bytes_back, bytes);
    EXPECT_TRUE(flag_back);
    ASSERT_EQ(values_back.size(), values.size());
    EXPECT_EQ(std::memcmp(values_back.data(), values.data(), sizeof(double) * values.size()), 0);
    EXPECT_EQ(vectors_back, vectors);
    EXPECT_EQ(matrices_back, matrices);
    EXPECT_EQ(flags_back, flags);
    EXPECT_TRUE(empty_back.empty());
    EXPECT_EQ(text_back, text);
    EXPECT_TRUE(reader.has("a.text"));
    EXPECT_FALSE(reader.has("a.missing"));
    EXPECT_NE(error_of([&] { reader("a.missing", scalar_back); }).find("has no 'a.missing'"),
              std::string::npos);
    EXPECT_NE(error_of([&] { reader("a.values", vectors_back); }).find("'a.values'"),
              std::string::npos); // another shape
}

TEST(CoreCheckpointFile, UncommittedWriterLeavesNothing) {
    const fs::path file = scratch() / "state.h5";
    {
        CheckpointWriter writer(file);
        writer("x", 1.0);
    }
    EXPECT_FALSE(fs::exists(file));
    EXPECT_FALSE(fs::exists(fs::path(file.string() + ".tmp")));
}

TEST(CoreCheckpointFile, TruncatedOrMissingFileIsRefusedNamingIt) {
    const fs::path dir = scratch();
    const fs::path file = dir / "state.h5";
    {
        CheckpointWriter writer(file);
        writer("x", std::vector<double>(10000, 1.0));
        writer.commit();
    }
    fs::resize_file(file, fs::file_size(file) / 2);
    const std::string truncated = error_of([&] {
        CheckpointReader reader(file);
        std::vector<double> x;
        reader("x", x);
    });
    EXPECT_NE(truncated.find(file.string()), std::string::npos) << truncated;
    const std::string missing = error_of([&] { CheckpointReader reader(dir / "none.h5"); });
    EXPECT_NE(missing.find("none.h5' does not exist"), std::string::npos) << missing;
}

TEST(CoreCheckpointFile, ConfigurationDifferenceNamesTheKey) {
    const std::string a = "# of cases/a.toml\n[case]\nt_end = 0.02\n\n[fluid]\ndx = 0.004\n";
    const std::string b = "# of /abs/cases/a.toml\n[case]\nt_end = 0.02\n[fluid]\ndx = 0.002\n";
    const std::string c = "# of /abs/cases/a.toml\n[case]\nt_end = 0.02\n[fluid]\ndx = 0.004\n";
    EXPECT_EQ(fsi::core::first_config_difference(a, c), ""); // comments and blank lines
    EXPECT_EQ(fsi::core::first_config_difference(a, a), "");
    const std::string difference = fsi::core::first_config_difference(a, b);
    EXPECT_NE(difference.find("dx = 0.004"), std::string::npos) << difference;
    EXPECT_NE(difference.find("[fluid]"), std::string::npos) << difference;
    EXPECT_THROW(fsi::core::check_checkpoint_config("c.h5", a, b), ConfigError);
}

TEST(CoreOutputRestart, ProbeFileContinuesAfterTheCheckpointRow) {
    const fs::path file = scratch() / "probes.csv";
    std::uintmax_t at_checkpoint = 0;
    {
        fsi::core::ProbeWriter probes(file, {"a.x"});
        probes.write(0.0, std::vector<double>{1.0});
        probes.write(0.1, std::vector<double>{2.0});
        at_checkpoint = probes.size();
        probes.write(0.2, std::vector<double>{3.0}); // after the checkpoint: dropped
    }
    EXPECT_EQ(at_checkpoint, std::string("t,a.x\n0,1\n0.1,2\n").size());
    {
        fsi::core::ProbeWriter probes(file, {"a.x"}, at_checkpoint);
        probes.write(0.2, std::vector<double>{4.0});
    }
    EXPECT_EQ(read_file(file), "t,a.x\n0,1\n0.1,2\n0.2,4\n");
    EXPECT_THROW(fsi::core::ProbeWriter(file, {"b.y"}, at_checkpoint), ConfigError);
    EXPECT_THROW(fsi::core::ProbeWriter(file, {"a.x"}, 1u << 20), ConfigError);
}

TEST(CoreOutputRestart, SnapshotFileKeepsTheSnapshotsUpToTheCheckpoint) {
    const fs::path dir = scratch();
    const std::vector<fsi::core::ParticleId> ids{0, 1};
    const std::vector<Vec> x{Vec::Constant(1.0), Vec::Constant(2.0)};
    const std::vector<double> p{3.0, 4.0};
    const std::vector<double> v(2 * fsi::core::kDim, 0.5);
    const fsi::core::FieldView fields[] = {{"velocity", v, fsi::core::kDim, "m/s"},
                                           {"pressure", p, 1, "Pa"}};
    {
        fsi::core::SnapshotWriter writer(dir, "fluid");
        writer.write(0.0, 0, ids, x, fields);
        writer.write(0.1, 10, ids, x, fields);
        writer.write(0.2, 20, ids, x, fields); // after the checkpoint: dropped
    }
    std::string restarted_xdmf;
    {
        fsi::core::SnapshotWriter writer(dir, "fluid", 2);
        EXPECT_EQ(writer.snapshot_count(), 2u);
        const std::vector<double> p2{5.0, 6.0};
        const fsi::core::FieldView later[] = {{"velocity", v, fsi::core::kDim, "m/s"},
                                              {"pressure", p2, 1, "Pa"}};
        writer.write(0.25, 25, ids, x, later);
        EXPECT_EQ(writer.snapshot_count(), 3u);
        restarted_xdmf = read_file(writer.xdmf_path());
    }
    // Snapshots 0, 1 and the new 2; the fields in the writer's order again.
    EXPECT_NE(restarted_xdmf.find("fluid_000002"), std::string::npos);
    EXPECT_EQ(restarted_xdmf.find("fluid_000003"), std::string::npos);
    EXPECT_LT(restarted_xdmf.find("Name=\"velocity\""), restarted_xdmf.find("Name=\"pressure\""));
    EXPECT_THROW(fsi::core::SnapshotWriter(dir, "fluid", 4), ConfigError);
    EXPECT_THROW(fsi::core::SnapshotWriter(dir, "solid", 0), ConfigError);
}
