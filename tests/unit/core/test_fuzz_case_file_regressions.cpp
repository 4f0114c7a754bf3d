// The case-file fuzzer's kept inputs (tests/fuzz/regressions/case_file/) and its seeds (the
// shipped case files), through the fuzzer's own harness in the normal build: each one is read
// or refused with a ConfigError, never a crash, a hang or another exception.

#include "../../fuzz/case_file_input.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fsi::fuzz::CaseFileOutcome;
using fsi::fuzz::read_case_file_input;

std::string read_bytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::vector<fs::path> files_in(const fs::path& dir, std::string_view extension = "") {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.is_regular_file() && entry.path().filename() != "README.md" &&
            (extension.empty() || entry.path().extension() == extension)) {
            files.push_back(entry.path());
        }
    }
    return files;
}

const fs::path kSource = FSI_SOURCE_DIR;

TEST(CoreFuzzCaseFileRegressions, EveryKeptInputIsReadOrRefusedCleanly) {
    for (const fs::path& file : files_in(kSource / "tests/fuzz/regressions/case_file")) {
        SCOPED_TRACE(file.filename().string());
        EXPECT_NO_THROW((void)read_case_file_input(read_bytes(file)));
    }
}

TEST(CoreFuzzCaseFileRegressions, ShippedCasesAreRead) {
    const std::vector<fs::path> cases = files_in(kSource / "cases", ".toml");
    ASSERT_FALSE(cases.empty());
    for (const fs::path& file : cases) {
        SCOPED_TRACE(file.filename().string());
        EXPECT_EQ(read_case_file_input(read_bytes(file)), CaseFileOutcome::read);
    }
}

TEST(CoreFuzzCaseFileRegressions, HarnessAppliesOverridesAndRefusesBadText) {
    const std::string header = "[case]\nname = \"x\"\nkind = \"fluid\"\nt_end = 1.0\n"
                               "output_interval = 0.1\nprobe_interval = 0.1\n";
    EXPECT_EQ(read_case_file_input(header), CaseFileOutcome::read);
    EXPECT_EQ(read_case_file_input("#--set case.t_end=2.0\n" + header), CaseFileOutcome::read);
    EXPECT_EQ(read_case_file_input("#--set case.t_end=[\n" + header), CaseFileOutcome::refused);
    EXPECT_EQ(read_case_file_input("[case\n"), CaseFileOutcome::refused);
    EXPECT_EQ(read_case_file_input(std::string("a = \"\0\"\n", 9)), CaseFileOutcome::refused);
}

} // namespace
