// Output directory, text files, probe CSV, progress line and log prefixes.

#include "fsi/core/output.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fsi::core::Error;

// A fresh, empty directory per test, removed afterwards.
class ScratchDirectory {
  public:
    ScratchDirectory() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() / ("fsi_test_output_" + std::to_string(::getpid()) + "_" +
                                             info->test_suite_name() + "_" + info->name());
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

std::string read_file(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream stream(text);
    while (std::getline(stream, part, separator)) {
        parts.push_back(part);
    }
    return parts;
}

// Runs `action` and returns what it wrote to stderr.
template <class Action> std::string captured_stderr(Action action) {
    ::testing::internal::CaptureStderr();
    action();
    return ::testing::internal::GetCapturedStderr();
}

TEST(CoreOutputDirectory, CreatesMissingDirectoryWithParents) {
    ScratchDirectory scratch;
    const fs::path dir = scratch.path() / "a" / "b";
    fsi::core::prepare_output_directory(dir, false);
    EXPECT_TRUE(fs::is_directory(dir));
}

TEST(CoreOutputDirectory, AcceptsExistingEmptyDirectory) {
    ScratchDirectory scratch;
    EXPECT_NO_THROW(fsi::core::prepare_output_directory(scratch.path(), false));
}

TEST(CoreOutputDirectory, RefusesNonEmptyDirectoryNamingItAndForce) {
    ScratchDirectory scratch;
    fsi::core::write_text_file(scratch.path() / "old.txt", "previous run\n");
    try {
        fsi::core::prepare_output_directory(scratch.path(), false);
        FAIL() << "a non-empty output directory was accepted without force";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find(scratch.path().string()), std::string::npos) << message;
        EXPECT_NE(message.find("--force"), std::string::npos) << message;
        EXPECT_NE(message.find("--output"), std::string::npos) << message;
    }
    EXPECT_TRUE(fs::exists(scratch.path() / "old.txt")) << "refusal must not delete anything";
}

TEST(CoreOutputDirectory, ForceAcceptsNonEmptyDirectory) {
    ScratchDirectory scratch;
    fsi::core::write_text_file(scratch.path() / "old.txt", "previous run\n");
    EXPECT_NO_THROW(fsi::core::prepare_output_directory(scratch.path(), true));
}

TEST(CoreOutputDirectory, RefusesPathThatIsAFile) {
    ScratchDirectory scratch;
    const fs::path file = scratch.path() / "not_a_dir";
    fsi::core::write_text_file(file, "x");
    EXPECT_THROW(fsi::core::prepare_output_directory(file, true), Error);
}

TEST(CoreOutputTextFile, WritesExactContent) {
    ScratchDirectory scratch;
    const std::string content = "[case]\nname = \"x\"\n";
    fsi::core::write_text_file(scratch.path() / "config.resolved.toml", content);
    EXPECT_EQ(read_file(scratch.path() / "config.resolved.toml"), content);
}

TEST(CoreOutputTextFile, UnwritablePathErrorNamesFile) {
    ScratchDirectory scratch;
    const fs::path file = scratch.path() / "missing_dir" / "f.txt";
    try {
        fsi::core::write_text_file(file, "x");
        FAIL() << "writing into a missing directory succeeded";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find(file.string()), std::string::npos);
    }
}

TEST(CoreProbeWriter, WritesHeaderAndRowsThatReadBackExactly) {
    ScratchDirectory scratch;
    const fs::path file = scratch.path() / "probes.csv";
    const std::vector<double> row1 = {0.1, -2.5e-7};
    const std::vector<double> row2 = {1.0 / 3.0, std::numeric_limits<double>::max()};
    {
        fsi::core::ProbeWriter writer(file, {"tip.ux", "tip.uy"});
        writer.write(0.0, row1);
        writer.write(1.0e-3 / 7.0, row2);
    }
    const auto lines = split(read_file(file), '\n');
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0], "t,tip.ux,tip.uy");
    const auto cells = split(lines[2], ',');
    ASSERT_EQ(cells.size(), 3u);
    // Full precision: every value reads back to the identical double.
    EXPECT_EQ(std::strtod(cells[0].c_str(), nullptr), 1.0e-3 / 7.0);
    EXPECT_EQ(std::strtod(cells[1].c_str(), nullptr), row2[0]);
    EXPECT_EQ(std::strtod(cells[2].c_str(), nullptr), row2[1]);
    EXPECT_EQ(std::strtod(split(lines[1], ',')[2].c_str(), nullptr), row1[1]);
}

TEST(CoreProbeWriter, RowsAreOnDiskBeforeWriterIsDestroyed) {
    ScratchDirectory scratch;
    const fs::path file = scratch.path() / "probes.csv";
    fsi::core::ProbeWriter writer(file, {"gauge.h"});
    const std::vector<double> values = {0.25};
    writer.write(0.5, values);
    EXPECT_EQ(read_file(file), "t,gauge.h\n0.5,0.25\n");
}

TEST(CoreProbeWriter, WrongNumberOfValuesThrows) {
    ScratchDirectory scratch;
    fsi::core::ProbeWriter writer(scratch.path() / "probes.csv", {"a.x", "a.y"});
    const std::vector<double> values = {1.0};
    EXPECT_THROW(writer.write(0.0, values), Error);
}

TEST(CoreProbeWriter, UnopenableFileErrorNamesFile) {
    ScratchDirectory scratch;
    const fs::path file = scratch.path() / "no_such_dir" / "probes.csv";
    try {
        fsi::core::ProbeWriter writer(file, {"a.x"});
        FAIL() << "opening a probe file in a missing directory succeeded";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find(file.string()), std::string::npos);
    }
}

TEST(CoreProbeWriter, DuplicateOrCommaColumnsAreRejected) {
    ScratchDirectory scratch;
    EXPECT_THROW(fsi::core::ProbeWriter(scratch.path() / "p1.csv", {"a.x", "a.x"}), Error);
    EXPECT_THROW(fsi::core::ProbeWriter(scratch.path() / "p2.csv", {"a,x"}), Error);
    EXPECT_THROW(fsi::core::ProbeWriter(scratch.path() / "p3.csv", {"t"}), Error);
}

TEST(CoreProgress, QuietModePrintsOnlyOneFinishLine) {
    const std::string text = captured_stderr([] {
        fsi::core::Progress progress("fluid", 1.0, true, 0.0);
        for (int step = 0; step <= 100; ++step) {
            progress.update(0.01 * step, step);
        }
        progress.finish(1.0, 100);
    });
    const auto lines = split(text, '\n');
    ASSERT_EQ(lines.size(), 1u) << text;
    EXPECT_EQ(lines[0].rfind("[fluid] ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find("100 steps"), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find(" s wall"), std::string::npos) << lines[0];
}

TEST(CoreProgress, LineShowsTimePercentRateAndEta) {
    const std::string text = captured_stderr([] {
        // interval 0: every update after the first prints.
        fsi::core::Progress progress("solid", 2.0, false, 0.0);
        progress.update(0.0, 0);
        progress.update(0.5, 10);
    });
    const auto lines = split(text, '\n');
    ASSERT_EQ(lines.size(), 1u) << text;
    EXPECT_EQ(lines[0].rfind("[solid] t = 0.5 s / 2 s (25.0 %), ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(" steps/s, ETA "), std::string::npos) << lines[0];
}

TEST(CoreProgress, LongIntervalSuppressesLines) {
    const std::string text = captured_stderr([] {
        fsi::core::Progress progress("fluid", 1.0, false, 3600.0);
        for (int step = 0; step <= 1000; ++step) {
            progress.update(0.001 * step, step);
        }
    });
    EXPECT_TRUE(text.empty()) << text;
}

TEST(CoreLog, LinesCarryComponentPrefixAndLevel) {
    const std::string text = captured_stderr([] {
        fsi::core::log_info("coupler", "window 3 converged");
        fsi::core::log_warning("fluid", "dt reduced");
        fsi::core::log_error("solid", "bond broke");
    });
    EXPECT_EQ(text, "[coupler] window 3 converged\n[fluid] warning: dt reduced\n"
                    "[solid] error: bond broke\n");
}

} // namespace
