#include "fsi/coupler/coupler_settings.hpp"

#include <limits>
#include <sstream>

namespace fsi::coupler {

CouplerSettings read_coupler_settings(const core::CaseConfig& config) {
    const core::ConfigTable root = config.root();
    const core::CaseHeader header = core::read_case_header(root);
    if (header.kind != "fsi") {
        root.table("case").fail("kind", "the coupler runs only fsi cases (a '" + header.kind +
                                            "' case runs its solver alone)");
    }
    CouplerSettings settings;
    settings.case_name = header.name;
    settings.t_end = header.t_end;
    settings.output_interval = header.output_interval;
    settings.probe_interval = header.probe_interval;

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
    settings.max_message_mb =
        coupling.number_or("max_message_mb", settings.max_message_mb, core::positive("MiB"));
    settings.energy_check = coupling.boolean_or("energy_check", true);
    settings.energy_factor =
        coupling.number_or("energy_factor", kDefaultEnergyFactor, core::positive("-"));
    settings.residual_check = coupling.boolean_or("residual_check", kDefaultResidualCheck);
    settings.residual_windows =
        coupling.integer_or("residual_windows", kDefaultResidualWindows, 2, 100000);
    settings.residual_growth = coupling.number_or(
        "residual_growth", kDefaultResidualGrowth,
        core::NumberRule{1.0, std::numeric_limits<double>::infinity(), true, false, "-"});
    settings.checkpoint_interval =
        coupling.integer_or("checkpoint_interval", 0, 0, std::numeric_limits<std::int32_t>::max());
    return settings;
}

} // namespace fsi::coupler
