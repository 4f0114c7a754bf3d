// The coupler's part of a case file: defaults, and user errors named by key and value.
#include "fsi/coupler/coupler_settings.hpp"

#include <gtest/gtest.h>

#include <string>

using fsi::core::CaseConfig;
using fsi::core::ConfigError;
using namespace fsi::coupler;

namespace {

const std::string kCase = R"(
[case]
name = "plate"
kind = "fsi"
description = "test"
t_end = 0.5
output_interval = 0.01
probe_interval = 0.001

[coupling]
window = 2e-4
)";

CouplerSettings read(std::vector<std::string> overrides = {}) {
    const CaseConfig config = CaseConfig::parse(kCase, "plate.toml", overrides);
    CouplerSettings settings = read_coupler_settings(config);
    config.check_all_keys_used({"fluid", "solid"});
    return settings;
}

// The ConfigError message for the given overrides ("" if none was thrown).
std::string error_of(std::vector<std::string> overrides) {
    try {
        read(std::move(overrides));
    } catch (const ConfigError& error) {
        return error.what();
    }
    return "";
}

} // namespace

TEST(CouplerSettings, DefaultsAreSerialWithTimeoutAndHeartbeat) {
    const CouplerSettings settings = read();
    EXPECT_EQ(settings.case_name, "plate");
    EXPECT_EQ(settings.t_end, 0.5);
    EXPECT_EQ(settings.window, 2e-4);
    EXPECT_EQ(settings.scheme, fsi::coupling::Scheme::serial_explicit);
    EXPECT_EQ(settings.timeout, 30.0);
    EXPECT_LT(settings.heartbeat_interval, settings.timeout);
    EXPECT_EQ(settings.output_interval, 0.01);
}

TEST(CouplerSettings, ParallelSchemeIsSelectable) {
    EXPECT_EQ(read({"coupling.scheme=\"parallel\""}).scheme,
              fsi::coupling::Scheme::parallel_explicit);
}

TEST(CouplerSettings, UnknownSchemeNamesKeyAndValue) {
    const std::string what = error_of({"coupling.scheme=\"implicit\""});
    EXPECT_NE(what.find("coupling.scheme"), std::string::npos) << what;
    EXPECT_NE(what.find("implicit"), std::string::npos) << what;
}

TEST(CouplerSettings, WindowLongerThanTheRunIsRefused) {
    const std::string what = error_of({"coupling.window=1.0"});
    EXPECT_NE(what.find("coupling.window"), std::string::npos) << what;
}

TEST(CouplerSettings, NonPositiveWindowIsRefused) {
    EXPECT_NE(error_of({"coupling.window=0.0"}).find("coupling.window"), std::string::npos);
}

TEST(CouplerSettings, HeartbeatNotShorterThanTimeoutIsRefused) {
    const std::string what = error_of({"coupling.timeout=1.0", "coupling.heartbeat_interval=1.0"});
    EXPECT_NE(what.find("coupling.heartbeat_interval"), std::string::npos) << what;
}

TEST(CouplerSettings, NonFsiCaseIsRefusedNamingTheKind) {
    const std::string what = error_of({"case.kind=\"fluid\""});
    EXPECT_NE(what.find("case.kind"), std::string::npos) << what;
}

TEST(CouplerSettings, TypoInCouplingTableIsReported) {
    const std::string what = error_of({"coupling.windw=1e-3"});
    EXPECT_NE(what.find("windw"), std::string::npos) << what;
}

TEST(CouplerSettings, EnergyCheckIsOnByDefaultAndCanBeSwitchedOff) {
    const CouplerSettings settings = read();
    EXPECT_TRUE(settings.energy_check);
    EXPECT_EQ(settings.energy_factor, kDefaultEnergyFactor);
    EXPECT_FALSE(read({"coupling.energy_check=false"}).energy_check);
    EXPECT_EQ(read({"coupling.energy_factor=3.0"}).energy_factor, 3.0);
}

TEST(CouplerSettings, NonPositiveEnergyFactorIsRefused) {
    const std::string what = error_of({"coupling.energy_factor=0.0"});
    EXPECT_NE(what.find("coupling.energy_factor"), std::string::npos) << what;
}

TEST(CouplerSettings, ResidualCheckDefaultsAndOverrides) {
    const CouplerSettings settings = read();
    EXPECT_EQ(settings.residual_check, kDefaultResidualCheck);
    EXPECT_EQ(settings.residual_windows, kDefaultResidualWindows);
    EXPECT_EQ(settings.residual_growth, kDefaultResidualGrowth);
    const CouplerSettings set =
        read({"coupling.residual_check=true", "coupling.residual_windows=12",
              "coupling.residual_growth=1.2"});
    EXPECT_TRUE(set.residual_check);
    EXPECT_EQ(set.residual_windows, 12);
    EXPECT_EQ(set.residual_growth, 1.2);
}

TEST(CouplerSettings, ResidualGrowthNotAboveOneIsRefused) {
    // A factor <= 1 would stop a decaying (stable) oscillation.
    const std::string what = error_of({"coupling.residual_growth=1.0"});
    EXPECT_NE(what.find("coupling.residual_growth"), std::string::npos) << what;
    EXPECT_NE(error_of({"coupling.residual_windows=1"}).find("coupling.residual_windows"),
              std::string::npos);
}
