// Case-file reader: every kind of bad input gives a message with file:line (or the --set
// override), the dotted key and what was expected; good input reads back typed values,
// defaults and overrides, and the resolved configuration re-parses to the same values.

#include "fsi/core/config.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace {

using fsi::core::CaseConfig;
using fsi::core::ConfigError;
using fsi::core::ConfigTable;
using fsi::core::kDim;
using fsi::core::Vec;
using fsi::testing::toml_vec;
using fsi::testing::vec;

// The message of the ConfigError thrown by `action` (a test failure if none is thrown).
std::string error_of(const std::function<void()>& action) {
    try {
        action();
    } catch (const ConfigError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError";
    return {};
}

// Asserts that `message` contains every one of `parts`.
void expect_contains(const std::string& message, std::initializer_list<std::string> parts) {
    for (const auto& part : parts) {
        EXPECT_NE(message.find(part), std::string::npos)
            << "message does not contain '" << part << "':\n"
            << message;
    }
}

const std::string kFluidCase = R"(# line 1
[case]
name = "dam"
t_end = 2
output_interval = 0.01

[fluid]
density = 1000.0
eos = "tait"
steps = 20
gravity = )" + toml_vec("0.0", "-9.81") +
                               R"(
filter = true
levels = [0.1, 0.2, 0.3]

[[fluid.probe]]
name = "gauge1"
x = 0.05

[[fluid.probe]]
name = "gauge2"
x = 0.25

[solid]
young = 1e6
)";

CaseConfig parse(std::string_view text, std::vector<std::string> overrides = {}) {
    return CaseConfig::parse(text, "case.toml", overrides);
}

// ---- good path ---------------------------------------------------------------------------

TEST(CoreConfig, ReadsTypedValues) {
    const CaseConfig config = parse(kFluidCase);
    const ConfigTable fluid = config.root().table("fluid");
    EXPECT_EQ(fluid.number("density", fsi::core::positive("kg/m^3")), 1000.0);
    EXPECT_EQ(fluid.choice("eos", {"tait", "linear"}), "tait");
    EXPECT_EQ(fluid.integer("steps", 1, 100), 20);
    EXPECT_TRUE(fluid.boolean("filter"));
    EXPECT_EQ(config.root().table("case").string("name"), "dam");
    const Vec gravity = fluid.vector("gravity");
    EXPECT_EQ(gravity[0], 0.0);
    EXPECT_EQ(gravity[1], -9.81);
    EXPECT_EQ(fluid.numbers("levels", fsi::core::positive()), (std::vector<double>{0.1, 0.2, 0.3}));
    EXPECT_EQ(fluid.path(), "fluid");
    EXPECT_EQ(config.root().path(), "");
}

TEST(CoreConfig, IntegerIsAcceptedWhereNumberIsExpected) {
    const CaseConfig config = parse(kFluidCase);
    EXPECT_EQ(config.root().table("case").number("t_end", fsi::core::positive("s")), 2.0);
}

TEST(CoreConfig, IntegralFloatIsAcceptedWhereIntegerIsExpected) {
    const CaseConfig config = parse("steps = 20.0\n");
    EXPECT_EQ(config.root().integer("steps", 1, 100), 20);
}

TEST(CoreConfig, ArraysOfTablesAreReadInOrderWithIndexedPaths) {
    const CaseConfig config = parse(kFluidCase);
    const auto probes = config.root().table("fluid").tables("probe");
    ASSERT_EQ(probes.size(), 2u);
    EXPECT_EQ(probes[0].string("name"), "gauge1");
    EXPECT_EQ(probes[1].number("x", fsi::core::any_number("m")), 0.25);
    EXPECT_EQ(probes[1].path(), "fluid.probe[1]");
}

TEST(CoreConfig, AbsentArrayOfTablesAndOptionalTableAreEmpty) {
    const CaseConfig config = parse(kFluidCase);
    EXPECT_TRUE(config.root().table("case").tables("probe").empty());
    EXPECT_FALSE(config.root().optional_table("coupling").has_value());
    EXPECT_TRUE(config.root().optional_table("solid").has_value());
}

TEST(CoreConfig, NestedTablesHaveDottedPaths) {
    const CaseConfig config = parse("[solid.material]\nyoung = 1e6\n[solid.material.damage]\n"
                                    "critical_stretch = 0.01\n");
    const ConfigTable damage = config.root().table("solid").table("material").table("damage");
    EXPECT_EQ(damage.path(), "solid.material.damage");
    EXPECT_EQ(damage.number("critical_stretch", fsi::core::positive()), 0.01);
    const std::string message = error_of([&] { damage.number("missing", fsi::core::positive()); });
    expect_contains(message, {"case.toml:3: solid.material.damage.missing"});
}

TEST(CoreConfig, KeysAreListedInFileOrder) {
    const CaseConfig config = parse("[t]\nzeta = 1\nalpha = 2\nmid = 3\n");
    EXPECT_EQ(config.root().table("t").keys(), (std::vector<std::string>{"zeta", "alpha", "mid"}));
}

TEST(CoreConfig, DefaultsAreReturnedWhenAbsentAndValidatedWhenPresent) {
    const CaseConfig config = parse("[fluid]\ndensity = -5.0\n");
    const ConfigTable fluid = config.root().table("fluid");
    EXPECT_EQ(fluid.number_or("viscosity", 1e-6, fsi::core::non_negative("m^2/s")), 1e-6);
    EXPECT_EQ(fluid.integer_or("filter_interval", 20, 1, 1000), 20);
    EXPECT_FALSE(fluid.boolean_or("shifting", false));
    EXPECT_EQ(fluid.string_or("label", "water"), "water");
    EXPECT_EQ(fluid.choice_or("eos", "tait", {"tait", "linear"}), "tait");
    EXPECT_EQ(fluid.vector_or("origin", vec(1.0, 2.0)), vec(1.0, 2.0));
    EXPECT_TRUE(fluid.has("viscosity")); // recorded in the document
    const std::string message =
        error_of([&] { fluid.number_or("density", 1000.0, fsi::core::positive()); });
    expect_contains(message, {"case.toml:2: fluid.density = -5.0: expected a number > 0"});
    EXPECT_NO_THROW(config.check_all_keys_used());
}

TEST(CoreConfig, AllKeysReadPassesTheUnusedKeyCheck) {
    const CaseConfig config = parse(kFluidCase);
    const ConfigTable root = config.root();
    const ConfigTable case_table = root.table("case");
    case_table.string("name");
    case_table.number("t_end", fsi::core::positive());
    case_table.number("output_interval", fsi::core::positive());
    const ConfigTable fluid = root.table("fluid");
    fluid.number("density", fsi::core::positive());
    fluid.choice("eos", {"tait"});
    fluid.integer("steps", 1, 100);
    fluid.vector("gravity");
    fluid.boolean("filter");
    fluid.numbers("levels", fsi::core::positive());
    for (const auto& probe : fluid.tables("probe")) {
        probe.string("name");
        probe.number("x", fsi::core::any_number());
    }
    EXPECT_NO_THROW(config.check_all_keys_used({"solid"}));
}

TEST(CoreConfig, OverridesReplaceFileValuesWithTomlTypes) {
    const CaseConfig config =
        parse(kFluidCase, {"fluid.density=998", "fluid.filter=false", "fluid.eos=linear",
                           "case.name=\"my run\"", "fluid.gravity=" + toml_vec("0", "-1.5"),
                           "fluid.probe[1].x=0.75", " fluid.steps = 5 "});
    const ConfigTable fluid = config.root().table("fluid");
    EXPECT_EQ(fluid.number("density", fsi::core::positive()), 998.0);
    EXPECT_FALSE(fluid.boolean("filter"));
    EXPECT_EQ(fluid.choice("eos", {"tait", "linear"}), "linear"); // bare word -> string
    EXPECT_EQ(config.root().table("case").string("name"), "my run");
    EXPECT_EQ(fluid.vector("gravity"), vec(0.0, -1.5));
    EXPECT_EQ(fluid.tables("probe")[1].number("x", fsi::core::any_number()), 0.75);
    EXPECT_EQ(fluid.integer("steps", 1, 100), 5);
}

TEST(CoreConfig, BareWordWithSpacesIsAString) {
    // What the shell passes for --set case.name="my run": the quotes are gone.
    const CaseConfig config = parse(kFluidCase, {"case.name=my run"});
    EXPECT_EQ(config.root().table("case").string("name"), "my run");
}

TEST(CoreConfig, OverrideCreatesMissingTables) {
    const CaseConfig config = parse(kFluidCase, {"coupling.window.iterations=3"});
    EXPECT_EQ(config.root().table("coupling").table("window").integer("iterations", 1, 10), 3);
}

TEST(CoreConfig, LoadReadsAFileAndNamesIt) {
    const std::filesystem::path file =
        std::filesystem::path(FSI_SOURCE_DIR) / "tests/data/cases/minimal.toml";
    const CaseConfig config = CaseConfig::load(file);
    EXPECT_EQ(config.file(), file);
    const auto probes = config.root().table("fluid").tables("probe");
    ASSERT_EQ(probes.size(), 2u);
    const std::string message = error_of([&] { probes[1].integer("x", 0, 10); });
    expect_contains(message, {file.string() + ":22: fluid.probe[1].x = 0.25"});
}

// ---- resolved configuration ------------------------------------------------------------

// The resolved text without its first line (names the source) and its trailing
// "  # default" / "  # --set ..." annotations: what a re-parse must reproduce.
std::string body_without_annotations(const std::string& resolved) {
    std::string body;
    std::size_t start = resolved.find('\n') + 1;
    while (start < resolved.size()) {
        const std::size_t end = resolved.find('\n', start);
        std::string line = resolved.substr(start, end - start);
        if (const std::size_t mark = line.find("  # "); mark != std::string::npos) {
            line.erase(mark);
        }
        body += line + "\n";
        start = end + 1;
    }
    return body;
}

TEST(CoreConfig, ResolvedTomlReparsesToTheSameValues) {
    const CaseConfig config =
        parse(kFluidCase, {"fluid.density=998.5", "fluid.probe[0].x=0.1", "extra.flag=true"});
    const ConfigTable fluid = config.root().table("fluid");
    fluid.number_or("viscosity", 1.0 / 3.0, fsi::core::positive());
    fluid.vector_or("origin", vec(1e-300, -2.5));
    fluid.string_or("label", "tab\t\"quoted\" #");
    fluid.tables("probe")[1].integer_or("layers", 4, 1, 10);
    const std::string resolved = config.resolved_toml();

    const CaseConfig again = CaseConfig::parse(resolved, "config.resolved.toml");
    const ConfigTable fluid2 = again.root().table("fluid");
    EXPECT_EQ(fluid2.number("density", fsi::core::positive()), 998.5);
    EXPECT_EQ(fluid2.number("viscosity", fsi::core::positive()), 1.0 / 3.0); // bit-exact
    EXPECT_EQ(fluid2.vector("origin"), vec(1e-300, -2.5));
    EXPECT_EQ(fluid2.string("label"), "tab\t\"quoted\" #");
    EXPECT_EQ(fluid2.numbers("levels", fsi::core::positive()),
              (std::vector<double>{0.1, 0.2, 0.3}));
    const auto probes = fluid2.tables("probe");
    ASSERT_EQ(probes.size(), 2u);
    EXPECT_EQ(probes[0].number("x", fsi::core::any_number()), 0.1);
    EXPECT_EQ(probes[1].integer("layers", 1, 10), 4);
    EXPECT_EQ(probes[1].string("name"), "gauge2");
    EXPECT_EQ(again.root().table("case").integer("t_end", 0, 10), 2); // still an integer
    EXPECT_TRUE(again.root().table("extra").boolean("flag"));
    EXPECT_EQ(again.root().table("solid").number("young", fsi::core::positive()), 1e6);
    // Nothing lost, nothing added, same order: writing the re-parsed document gives the
    // same text.
    EXPECT_EQ(body_without_annotations(again.resolved_toml()), body_without_annotations(resolved));
}

TEST(CoreConfig, ResolvedTomlMarksDefaultsAndOverrides) {
    const CaseConfig config = parse(kFluidCase, {"fluid.density=998"});
    config.root().table("fluid").number_or("viscosity", 1e-6, fsi::core::positive());
    const std::string resolved = config.resolved_toml();
    expect_contains(resolved,
                    {"viscosity = 1e-06  # default\n", "density = 998  # --set fluid.density=998\n",
                     "[[fluid.probe]]\n", "t_end = 2\n"});
    // File order is kept: [case] before [fluid] before [solid], name before t_end.
    EXPECT_LT(resolved.find("[case]"), resolved.find("[fluid]"));
    EXPECT_LT(resolved.find("[fluid]"), resolved.find("[solid]"));
    EXPECT_LT(resolved.find("name ="), resolved.find("t_end ="));
    EXPECT_LT(resolved.find("density ="), resolved.find("eos =")) << "an override keeps its place";
}

TEST(CoreConfig, ResolvedTomlStaysValidWithAMultiLineOverride) {
    const CaseConfig config = parse(kFluidCase, {"case.description=\"\"\"two\nlines\"\"\""});
    const CaseConfig again = CaseConfig::parse(config.resolved_toml(), "config.resolved.toml");
    EXPECT_EQ(again.root().table("case").string("description"), "two\nlines");
    EXPECT_EQ(again.root().table("case").string("name"), "dam");
}

// ---- bad case files ----------------------------------------------------------------------

TEST(CoreConfig, UnknownKeyIsReportedWithFileAndLine) {
    const CaseConfig config = parse("[fluid]\ndensity = 1000.0\ndensty = 998.0\n");
    config.root().table("fluid").number("density", fsi::core::positive());
    const std::string message = error_of([&] { config.check_all_keys_used(); });
    EXPECT_EQ(message.rfind("case.toml:3: fluid.densty: unknown key", 0), 0u) << message;
}

TEST(CoreConfig, EveryUnknownKeyIsListedIncludingInArraysOfTables) {
    const CaseConfig config = parse(kFluidCase);
    const ConfigTable fluid = config.root().table("fluid");
    fluid.number("density", fsi::core::positive());
    for (const auto& probe : fluid.tables("probe")) {
        probe.string("name");
    }
    const std::string message = error_of([&] { config.check_all_keys_used({"solid"}); });
    expect_contains(message, {"case.toml:2: case: unknown table", "case.toml:9: fluid.eos",
                              "case.toml:13: fluid.levels", "case.toml:17: fluid.probe[0].x",
                              "case.toml:21: fluid.probe[1].x"});
    EXPECT_EQ(message.find("young"), std::string::npos) << "tables of other programs are skipped";
    EXPECT_EQ(message.find("fluid.density"), std::string::npos);
}

TEST(CoreConfig, UnknownTopLevelTableIsAnError) {
    const CaseConfig config = parse("[fluidd]\ndensity = 1000.0\n");
    const std::string message = error_of([&] { config.check_all_keys_used({"solid"}); });
    expect_contains(message, {"case.toml:1: fluidd: unknown table"});
}

TEST(CoreConfig, MissingRequiredKeyNamesKeyAndTableLine) {
    const CaseConfig config = parse(kFluidCase);
    const std::string message = error_of(
        [&] { config.root().table("fluid").number("viscosity", fsi::core::positive("m^2/s")); });
    expect_contains(message, {"case.toml:7: fluid.viscosity: required key is missing from [fluid]",
                              "a number > 0 [m^2/s]"});
}

TEST(CoreConfig, MissingRequiredTableIsNamed) {
    const CaseConfig config = parse(kFluidCase);
    const std::string message = error_of([&] { config.root().table("coupling"); });
    expect_contains(message, {"case.toml: coupling: required table [coupling] is missing"});
}

TEST(CoreConfig, WrongTypeNamesKeyLineFoundAndExpected) {
    const CaseConfig config = parse("[fluid]\ndensity = \"heavy\"\nfilter = 1\nname = 3\n");
    const ConfigTable fluid = config.root().table("fluid");
    expect_contains(error_of([&] { fluid.number("density", fsi::core::positive("kg/m^3")); }),
                    {"case.toml:2: fluid.density = \"heavy\": expected a number > 0 [kg/m^3], "
                     "found a string"});
    expect_contains(error_of([&] { fluid.boolean("filter"); }),
                    {"case.toml:3: fluid.filter = 1: expected true or false, found an integer"});
    expect_contains(error_of([&] { fluid.string("name"); }),
                    {"case.toml:4: fluid.name = 3: expected a string", "found an integer"});
    expect_contains(error_of([&] { config.root().table("fluid").table("density"); }),
                    {"case.toml:2: fluid.density", "expected a table, found a string"});
}

TEST(CoreConfig, NonPhysicalNumberNamesValueRuleAndUnit) {
    const CaseConfig config = parse("[fluid]\ndensity = -1000\n");
    const std::string message = error_of(
        [&] { config.root().table("fluid").number("density", fsi::core::positive("kg/m^3")); });
    EXPECT_EQ(message, "case.toml:2: fluid.density = -1000: expected a number > 0 [kg/m^3]");
}

TEST(CoreConfig, RangeBoundsAreDescribedAndEnforced) {
    const CaseConfig config = parse("cfl = 1.5\nzero = 0.0\nedge = 1.0\n");
    const ConfigTable root = config.root();
    expect_contains(error_of([&] { root.number("cfl", fsi::core::in_range(0.0, 1.0)); }),
                    {"case.toml:1: cfl = 1.5: expected a number in [0, 1]"});
    expect_contains(error_of([&] { root.number("zero", fsi::core::positive("m")); }),
                    {"case.toml:2: zero = 0.0: expected a number > 0 [m]"});
    EXPECT_EQ(root.number("zero", fsi::core::non_negative()), 0.0);
    EXPECT_EQ(root.number("edge", fsi::core::in_range(0.0, 1.0)), 1.0); // closed interval
    const fsi::core::NumberRule half_open{0.0, 1.0, false, true, "m"};
    expect_contains(error_of([&] { root.number("edge", half_open); }),
                    {"edge = 1.0: expected a number in [0, 1) [m]"});
}

TEST(CoreConfig, NotANumberAndInfinityAreRejected) {
    const CaseConfig config = parse("a = nan\nb = inf\nc = " + toml_vec("1.0", "nan") + "\n");
    expect_contains(error_of([&] { config.root().number("a", fsi::core::any_number()); }),
                    {"case.toml:1: a = nan: expected a finite number"});
    expect_contains(error_of([&] { config.root().number("b", fsi::core::positive()); }),
                    {"case.toml:2: b = inf: expected a finite number > 0"});
    expect_contains(error_of([&] { config.root().vector("c"); }),
                    {"case.toml:3: c = " + toml_vec("1.0", "nan") + ": expected an array of " +
                     std::to_string(kDim) + " finite numbers"});
}

TEST(CoreConfig, IntegerOutOfRangeIsRejected) {
    const CaseConfig config = parse("[fluid]\nsteps = 0\n");
    const std::string message =
        error_of([&] { config.root().table("fluid").integer("steps", 1, 100); });
    EXPECT_EQ(message, "case.toml:2: fluid.steps = 0: expected an integer in [1, 100]");
}

TEST(CoreConfig, NonIntegralNumberIsRejectedWhereIntegerIsExpected) {
    const CaseConfig config = parse("[fluid]\nsteps = 2.5\nhuge = 1e30\n");
    const ConfigTable fluid = config.root().table("fluid");
    expect_contains(
        error_of([&] { fluid.integer("steps", 1, 100); }),
        {"case.toml:2: fluid.steps = 2.5: expected an integer in [1, 100]", "not an integer"});
    expect_contains(error_of([&] { fluid.integer_or("huge", 1, 1, 100); }),
                    {"case.toml:3: fluid.huge = 1e+30: expected an integer in [1, 100]"});
}

TEST(CoreConfig, ChoiceNotAllowedListsTheAlternatives) {
    const CaseConfig config = parse("[fluid]\neos = \"taitt\"\n");
    const std::string message = error_of([&] {
        config.root().table("fluid").choice("eos", {"tait", "linear"});
    });
    EXPECT_EQ(message, "case.toml:2: fluid.eos = \"taitt\": expected one of \"tait\", \"linear\"");
}

TEST(CoreConfig, VectorOfWrongLengthIsRejected) {
    // One component too many; a string in place of the second component.
    const std::string too_long = kDim == 2 ? "[1.0, 0.0, 2.0]" : "[1.0, 0.0, 2.0, 3.0]";
    const CaseConfig config =
        parse("[[solid.probe]]\nposition = " + too_long + "\n" +
              "[[solid.probe]]\nposition = " + toml_vec("1.0", "\"a\"") + "\n");
    const auto probes = config.root().table("solid").tables("probe");
    expect_contains(error_of([&] { probes[0].vector("position"); }),
                    {"case.toml:2: solid.probe[0].position = " + too_long +
                     ": expected an array of " + std::to_string(kDim) +
                     " finite numbers, found an array of length " + std::to_string(kDim + 1)});
    expect_contains(error_of([&] { probes[1].vector("position"); }),
                    {"case.toml:4: solid.probe[1].position", "found a string at index 1"});
}

TEST(CoreConfig, NumbersCheckEachElementAndTheLength) {
    const CaseConfig config = parse("levels = [0.1,\n  -0.2]\nshort = []\n");
    expect_contains(error_of([&] { config.root().numbers("levels", fsi::core::positive("m")); }),
                    {"case.toml:2: levels[1] = -0.2: expected a number > 0 [m]"});
    expect_contains(error_of([&] { config.root().numbers("short", fsi::core::positive(), 1); }),
                    {"case.toml:3: short = []: expected an array of at least 1 numbers",
                     "found an array of length 0"});
}

TEST(CoreConfig, TableGivenWhereArrayOfTablesIsExpectedIsRejected) {
    const CaseConfig config = parse("[fluid.probe]\nx = 1.0\n");
    const std::string message = error_of([&] { config.root().table("fluid").tables("probe"); });
    expect_contains(message, {"case.toml:1: fluid.probe", "[[fluid.probe]]", "found a table"});
}

TEST(CoreConfig, SyntaxErrorNamesFileAndLine) {
    const std::string message = error_of([] { parse("[case]\nname = \"x\"\nt_end = \n"); });
    expect_contains(message, {"case.toml:3: TOML syntax error"});
    const std::string duplicate = error_of([] { parse("a = 1\nb = 2\na = 3\n"); });
    expect_contains(duplicate, {"case.toml:3: TOML syntax error", "already exists"});
}

TEST(CoreConfig, SyntaxErrorInFileNamesTheFile) {
    const std::filesystem::path file =
        std::filesystem::path(FSI_SOURCE_DIR) / "tests/data/cases/syntax_error.toml";
    const std::string message = error_of([&] { CaseConfig::load(file); });
    expect_contains(message, {file.string() + ":3: TOML syntax error"});
}

TEST(CoreConfig, MissingFileAndDirectoryAreNamed) {
    const std::filesystem::path missing =
        std::filesystem::path(FSI_SOURCE_DIR) / "tests/data/cases/does_not_exist.toml";
    EXPECT_EQ(error_of([&] { CaseConfig::load(missing); }),
              missing.string() + ": case file not found");
    const std::filesystem::path directory =
        std::filesystem::path(FSI_SOURCE_DIR) / "tests/data/cases";
    expect_contains(error_of([&] { CaseConfig::load(directory); }),
                    {directory.string() + ": is a directory"});
}

TEST(CoreConfig, FailHelperNamesKeyValueAndLine) {
    const CaseConfig config = parse("[fluid]\ndx = 0.5\n");
    const ConfigTable fluid = config.root().table("fluid");
    EXPECT_EQ(error_of([&] { fluid.fail("dx", "must be smaller than the body (0.1 m)"); }),
              "case.toml:2: fluid.dx = 0.5: must be smaller than the body (0.1 m)");
    EXPECT_EQ(error_of([&] { fluid.fail("tank", "is required when kind = \"fsi\""); }),
              "case.toml:1: fluid.tank: is required when kind = \"fsi\"");
    fluid.number_or("time_step", 1e-3, fsi::core::positive("s"));
    EXPECT_EQ(error_of([&] { fluid.fail("time_step", "exceeds the CFL limit"); }),
              "case.toml:1: fluid.time_step = 0.001 (default): exceeds the CFL limit");
}

// ---- bad overrides -----------------------------------------------------------------------

TEST(CoreConfig, BadOverrideValueNamesTheOverride) {
    const CaseConfig config = parse(kFluidCase, {"fluid.density=-5"});
    const std::string message =
        error_of([&] { config.root().table("fluid").number("density", fsi::core::positive()); });
    EXPECT_EQ(message, "--set fluid.density=-5: fluid.density = -5: expected a number > 0");
}

TEST(CoreConfig, OverrideWithoutEqualsOrKeyIsRejected) {
    expect_contains(error_of([] { parse(kFluidCase, {"fluid.density"}); }),
                    {"--set fluid.density: expected key=value"});
    expect_contains(error_of([] { parse(kFluidCase, {"=998"}); }),
                    {"--set =998: the key is empty"});
    expect_contains(error_of([] { parse(kFluidCase, {"fluid..density=1"}); }),
                    {"--set fluid..density=1: 'fluid..density' is not a dotted key"});
    expect_contains(error_of([] { parse(kFluidCase, {"fluid.density="}); }),
                    {"--set fluid.density=: the value is empty"});
}

TEST(CoreConfig, OverrideWithInvalidTomlValueIsRejected) {
    expect_contains(error_of([] { parse(kFluidCase, {"fluid.gravity=[0, -9.81"}); }),
                    {"--set fluid.gravity=[0, -9.81: the value '[0, -9.81' is not valid TOML"});
}

TEST(CoreConfig, OverrideInMissingTableIsReportedAsUnknownNamingTheOverride) {
    const CaseConfig config = parse("[fluid]\ndensity = 1.0\n", {"fluid.densty=2", "fluidd.x=1"});
    config.root().table("fluid").number("density", fsi::core::positive());
    const std::string message = error_of([&] { config.check_all_keys_used(); });
    expect_contains(message, {"--set fluid.densty=2: fluid.densty: unknown key",
                              "--set fluidd.x=1: fluidd: unknown table"});
}

TEST(CoreConfig, OverrideThroughAScalarOrMissingElementIsRejected) {
    expect_contains(error_of([] { parse(kFluidCase, {"fluid.density.x=1"}); }),
                    {"--set fluid.density.x=1: fluid.density is not a table",
                     "case.toml:8: fluid.density is a floating-point number"});
    expect_contains(error_of([] { parse(kFluidCase, {"fluid.probe[2].x=1"}); }),
                    {"--set fluid.probe[2].x=1: fluid.probe has no element [2]", "length 2"});
}

} // namespace

// A program may read a value with a default from a table that belongs to another program
// (the solid reads the fluid's h_over_dx, say) and then skip that table in the unused-key
// check: the default inserted into the skipped table must not break the check.
TEST(CoreConfig, DefaultReadFromAnIgnoredTableKeepsTheCheckWorking) {
    const CaseConfig config = parse(kFluidCase);
    const ConfigTable fluid = config.root().table("fluid");
    EXPECT_DOUBLE_EQ(fluid.number_or("h_over_dx", 1.2, fsi::core::positive()), 1.2);
    EXPECT_DOUBLE_EQ(config.root().table("solid").number("young", fsi::core::positive("Pa")), 1e6);
    config.root().table("case").number("t_end", fsi::core::positive("s"));
    config.root().table("case").number("output_interval", fsi::core::positive("s"));
    config.root().table("case").string("name");
    EXPECT_NO_THROW(config.check_all_keys_used({"fluid"}));
    EXPECT_NE(config.resolved_toml().find("h_over_dx"), std::string::npos);
}

TEST(CoreConfig, CaseHeaderIsReadAndValidatedLikeAnyTable) {
    const char* const header = R"([case]
name = "plate"
kind = "fsi"
description = "a plate"
t_end = 0.4
output_interval = 0.01
probe_interval = 0.001
)";
    const CaseConfig config = parse(header);
    const fsi::core::CaseHeader h = fsi::core::read_case_header(config.root());
    EXPECT_EQ(h.name, "plate");
    EXPECT_EQ(h.kind, "fsi");
    EXPECT_EQ(h.t_end, 0.4);
    EXPECT_EQ(h.output_interval, 0.01);
    EXPECT_EQ(h.probe_interval, 0.001);
    EXPECT_NO_THROW(config.check_all_keys_used());

    const CaseConfig bad = parse(header, {"case.kind=\"gas\""});
    expect_contains(error_of([&] { (void)fsi::core::read_case_header(bad.root()); }),
                    {"case.kind", "gas"});
    const CaseConfig negative = parse(header, {"case.t_end=-1"});
    expect_contains(error_of([&] { (void)fsi::core::read_case_header(negative.root()); }),
                    {"case.t_end"});
}
