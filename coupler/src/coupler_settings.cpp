#include "fsi/coupler/coupler_settings.hpp"

#include <sstream>

namespace fsi::coupler {

CouplerSettings read_coupler_settings(const core::CaseConfig& config) {
    const core::ConfigTable root = config.root();
    const core::ConfigTable case_table = root.table("case");
    CouplerSettings settings;
    settings.case_name = case_table.string("name");
    const std::string kind = case_table.choice("kind", {"fluid", "solid", "fsi"});
    if (kind != "fsi") {
        case_table.fail("kind", "the coupler runs only fsi cases (a '" + kind +
                                    "' case runs its solver alone)");
    }
    (void)case_table.string_or("description", "");
    settings.t_end = case_table.number("t_end", core::positive("s"));
    settings.output_interval = case_table.number("output_interval", core::positive("s"));
    settings.probe_interval = case_table.number("probe_interval", core::positive("s"));

    const core::ConfigTable coupling = root.table("coupling");
    settings.window = coupling.number("window", core::positive("s"));
    if (settings.window > settings.t_end) {
        std::ostringstream what;
        what << "the coupling window must not exceed case.t_end = " << settings.t_end << " s";
        coupling.fail("window", what.str());
    }
    const std::string scheme = coupling.choice_or("scheme", "serial", {"serial", "parallel"});
    settings.scheme = scheme == "serial" ? coupling::Scheme::serial_explicit
                                         : coupling::Scheme::parallel_explicit;
    settings.timeout = coupling.number_or("timeout", 30.0, core::positive("s"));
    settings.heartbeat_interval = coupling.number_or(
        "heartbeat_interval", std::min(1.0, settings.timeout / 4.0), core::positive("s"));
    if (settings.heartbeat_interval >= settings.timeout) {
        std::ostringstream what;
        what << "must be shorter than coupling.timeout = " << settings.timeout
             << " s (a busy peer would look lost)";
        coupling.fail("heartbeat_interval", what.str());
    }
    return settings;
}

} // namespace fsi::coupler
