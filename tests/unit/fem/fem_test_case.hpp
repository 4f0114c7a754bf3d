#pragma once
// Case text for the finite-element solid's tests: a box [0, 1] x [0, 0.5] of `model`, Q`degree`.
#include "fsi/core/config.hpp"
#include "fsi/fem/fem_settings.hpp"

#include <string>

namespace fsi::fem::testing {

inline std::string box_case(const std::string& model, int degree, const std::string& extra = "",
                            const std::string& fem_extra = "") {
    return "[solid]\nplane = \"strain\"\n"
           "[solid.fem]\ndegree = " +
           std::to_string(degree) + "\nelement_size = 0.125\n" +
           (fem_extra.find("analysis") == std::string::npos ? "analysis = \"static\"\n" : "") +
           fem_extra + "[solid.material]\nmodel = \"" + model +
           "\"\ndensity = 1000.0\nyoungs_modulus = 1e6\npoisson_ratio = 0.3\n"
           "[[solid.body]]\nlower = [0.0, 0.0]\nupper = [1.0, 0.5]\n" +
           extra;
}

inline FemSettings settings_from(const std::string& text) {
    const core::CaseConfig config = core::CaseConfig::parse(text, "test.toml");
    FemSettings settings = read_fem_settings(config.root().table("solid"));
    config.check_all_keys_used();
    return settings;
}

} // namespace fsi::fem::testing
