// Check 8 (reactions): the same body clamped (--support-case) under a constant uniform load of
// total F must, in its static limit, hold reactions support.fx, support.fy = -F (probes.csv).
#include "fsi/conformance/kit.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace fsi::conformance {
namespace {

using core::Vec;

// Total load [N/m] (along y: a body standing on its support carries it axially, its stiffest
// and fastest mode), and the windows it is held for: the support case's damping (or its static
// mode) must settle within them.
const Vec kLoad(0.0, -3.0);
constexpr int kReactionWindows = 40;
constexpr double kReactionWindow = 1e-3; // [s]
// The static limit is approached, not reached: 1 % of |F|.
constexpr double kReactionTolerance = 1e-2;

// The last row of probes.csv as column -> value.
std::vector<std::pair<std::string, double>> last_probe_row(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::string header;
    std::string line;
    std::string last;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') {
            continue;
        }
        if (header.empty()) {
            header = line;
        } else {
            last = line;
        }
    }
    std::vector<std::pair<std::string, double>> row;
    std::stringstream names(header);
    std::stringstream values(last);
    std::string name;
    std::string value;
    while (std::getline(names, name, ',') && std::getline(values, value, ',')) {
        row.emplace_back(name, std::strtod(value.c_str(), nullptr));
    }
    return row;
}

} // namespace

void Kit::check_reactions() {
    if (!options_.support_case) {
        add(Status::skip, "reactions", "no --support-case given (obligation 8)");
        return;
    }
    SolidCommand command = options_.command;
    command.case_file = *options_.support_case;
    Session session(command, "reactions");
    try {
        const std::vector<double> windows(kReactionWindows, kReactionWindow);
        DrivenRun run = start(session, welcome(windows));
        double volume = 0.0;
        for (double v : run.points.volumes) {
            volume += v;
        }
        const ForceLaw law = [volume](const coupling::InterfaceDescription& points,
                                      const coupling::Advanced&) {
            std::vector<Vec> f(points.size());
            for (std::size_t s = 0; s < points.size(); ++s) {
                f[s] = kLoad * (points.volumes[s] / volume);
            }
            return f;
        };
        drive(session, run, windows, law);
        session.send(kReactionWindows, coupling::Finish{kReactionWindows * kReactionWindow});
        const std::optional<int> status = session.wait_exit(10.0);
        if (!status || !exited_cleanly(*status)) {
            throw CheckFailure(
                "after Finish the solid " +
                (status ? describe_status(*status) : std::string("still ran 10 s later (killed)")));
        }
        const auto file = session.output_dir() / "probes.csv";
        Vec reaction = Vec::Constant(NAN);
        for (const auto& [name, value] : last_probe_row(file)) {
            if (name == "support.fx") {
                reaction[0] = value;
            } else if (name == "support.fy") {
                reaction[1] = value;
            }
        }
        std::ostringstream what;
        what << std::setprecision(5);
        if (!reaction.allFinite()) {
            what << file.string() << " has no support.fx, support.fy columns (a [[solid.probe]] "
                 << "type = \"reaction\" named support) (obligation 8)";
            add(Status::fail, "reactions", what.str());
            return;
        }
        const double error = (reaction + kLoad).norm() / kLoad.norm();
        what << "under a uniform load F = (" << kLoad.transpose() << ") N/m for "
             << kReactionWindows << " windows of " << kReactionWindow << " s the support holds ("
             << reaction.transpose() << ") N/m, error " << error
             << " of |F| (tolerance 0.01) (obligation 8)";
        add(error <= kReactionTolerance ? Status::pass : Status::fail, "reactions", what.str());
    } catch (const CheckFailure& failure) {
        add(Status::fail, "reactions", failure.what());
    }
}

} // namespace fsi::conformance
