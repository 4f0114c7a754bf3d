#include "fsi/conformance/kit.hpp"

#include "fsi/core/config.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace fsi::conformance {
namespace {

// The checks by name, in their order (numbers: conformance/README.md).
const std::vector<std::string> kChecks{"handshake", "refusal", "points",  "translation",
                                       "rotation",  "energy",  "windows", "reactions",
                                       "abort",     "replay"};

// A bad command line: exit 2 (core::run_program), with a pointer to the help.
core::ConfigError usage(const std::string& what) {
    return core::ConfigError("fsi_conform: " + what + " (see fsi_conform --help)");
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, separator)) {
        parts.push_back(part);
    }
    return parts;
}

struct CommandLine {
    KitOptions options;
    std::optional<std::filesystem::path> keep;
};

CommandLine parse(int argc, const char* const* argv) {
    CommandLine line;
    KitOptions& o = line.options;
    std::string solid, case_file, support, origin, only, record, replay, keep;
    CLI::App app{"Conformance kit of the coupling protocol: plays the coupler and the fluid "
                 "against a solid executable and checks the obligations of a solid "
                 "(conformance/README.md)",
                 "fsi_conform"};
    app.add_option("--solid", solid, "solid executable under test")->required()->type_name("PATH");
    app.add_option("--case", case_file, "case of a free body (no supports, no gravity)")
        ->required()
        ->check(CLI::ExistingFile)
        ->type_name("CASE");
    app.add_option("--support-case", support,
                   "the same body clamped, with a reaction probe "
                   "'support' (check reactions)")
        ->check(CLI::ExistingFile)
        ->type_name("CASE2");
    app.add_option("--spacing", o.spacing, "ghost spacing asked for [m]")
        ->check(CLI::PositiveNumber);
    app.add_option("--band-depth", o.band_depth, "band depth asked for [m]")
        ->check(CLI::PositiveNumber);
    app.add_option("--lattice-origin", origin, "a site of the fluid lattice [m]")->type_name("X,Y");
    app.add_option(
           "--only", only,
           "run only these checks (" +
               [] {
                   std::string names;
                   for (const std::string& c : kChecks) {
                       names += (names.empty() ? "" : ",") + c;
                   }
                   return names;
               }() +
               ")")
        ->type_name("CHECK,...");
    app.add_option("--set", o.command.overrides, "case override passed on to the solid")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false);
    auto* rec = app.add_option("--record", record, "write the translation run's exchange here")
                    ->type_name("FILE");
    app.add_option("--replay", replay,
                   "replay a record file (fsi_conform --record, coupler "
                   "--record) against the solid, compare bit for bit")
        ->check(CLI::ExistingFile)
        ->excludes(rec)
        ->type_name("FILE");
    app.add_option("--keep", keep, "keep logs and outputs of the solid in this directory")
        ->type_name("DIR");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        std::exit(EXIT_SUCCESS);
    } catch (const CLI::ParseError& error) {
        throw usage(error.what());
    }
    o.command.solid = std::filesystem::absolute(solid);
    o.command.case_file = std::filesystem::absolute(case_file);
    if (!support.empty()) {
        o.support_case = std::filesystem::absolute(support);
    }
    if (!origin.empty()) {
        const std::vector<std::string> xy = split(origin, ',');
        try {
            if (xy.size() != 2) {
                throw std::invalid_argument("two values");
            }
            o.lattice_origin = core::Vec(std::stod(xy[0]), std::stod(xy[1]));
        } catch (const std::exception&) {
            throw usage("--lattice-origin " + origin + ": expected X,Y (two numbers)");
        }
    }
    for (const std::string& name : split(only, ',')) {
        if (std::find(kChecks.begin(), kChecks.end(), name) == kChecks.end()) {
            throw usage("--only: unknown check '" + name + "'");
        }
        o.only.push_back(name);
    }
    if (!record.empty()) {
        o.record = std::filesystem::absolute(record);
    }
    if (!replay.empty()) {
        o.replay = std::filesystem::absolute(replay);
    }
    if (!keep.empty()) {
        line.keep = std::filesystem::absolute(keep);
    }
    return line;
}

// A fresh private directory under /tmp (short: Unix socket paths are limited to 107 bytes).
std::filesystem::path make_temp_dir() {
    std::string pattern = "/tmp/fsi-conform-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
        throw core::Error("fsi_conform: cannot create a temporary directory under /tmp");
    }
    return pattern;
}

} // namespace

std::string format_verdict(const Verdict& verdict) {
    const char* word = verdict.status == Status::pass   ? "PASS"
                       : verdict.status == Status::fail ? "FAIL"
                                                        : "SKIP";
    return std::string(word) + " " + verdict.name + ": " + verdict.message;
}

Kit::Kit(KitOptions options, BodyGeometry body, std::optional<BodyGeometry> support)
    : options_(std::move(options)), body_(std::move(body)), support_(std::move(support)) {}

bool Kit::wanted(const std::string& name) const {
    if (options_.replay) {
        return name == "replay";
    }
    if (name == "replay") {
        return false;
    }
    return options_.only.empty() ||
           std::find(options_.only.begin(), options_.only.end(), name) != options_.only.end();
}

void Kit::add(Verdict verdict) {
    std::cout << format_verdict(verdict) << std::endl;
    verdicts_.push_back(std::move(verdict));
}

void Kit::add(Status status, const std::string& name, const std::string& message) {
    add(Verdict{status, name, message});
}

std::vector<Verdict> Kit::run() {
    if (wanted("handshake")) {
        check_handshake();
    }
    if (wanted("refusal")) {
        check_refusal();
    }
    if (wanted("points")) {
        check_points();
    }
    if (wanted("translation") || wanted("energy") || wanted("windows")) {
        check_motion();
    }
    if (wanted("rotation")) {
        check_rotation();
    }
    if (wanted("reactions")) {
        check_reactions();
    }
    if (wanted("abort")) {
        check_abort();
    }
    if (wanted("replay")) {
        check_replay();
    }
    return verdicts_;
}

int run_conform_program(int argc, const char* const* argv) {
    CommandLine line = parse(argc, argv);
    const core::CaseConfig config =
        core::CaseConfig::load(line.options.command.case_file, line.options.command.overrides);
    BodyGeometry body = BodyGeometry::read(config.root().table("solid"));
    std::optional<BodyGeometry> support;
    if (line.options.support_case) {
        const core::CaseConfig clamped =
            core::CaseConfig::load(*line.options.support_case, line.options.command.overrides);
        support = BodyGeometry::read(clamped.root().table("solid"));
    }
    const std::filesystem::path temp = make_temp_dir();
    line.options.command.endpoint_dir = temp;
    line.options.command.work_dir = line.keep ? *line.keep : temp;
    std::filesystem::create_directories(line.options.command.work_dir);
    // Participants take turns; spinning OpenMP threads of a waiting solid take cores.
    setenv("OMP_WAIT_POLICY", "passive", 0);
    Kit kit(line.options, std::move(body), std::move(support));
    const std::vector<Verdict> verdicts = kit.run();
    const auto count = [&](Status s) {
        return std::count_if(verdicts.begin(), verdicts.end(),
                             [s](const Verdict& v) { return v.status == s; });
    };
    const auto failed = count(Status::fail);
    std::cout << "fsi_conform: " << verdicts.size() << " checks: " << count(Status::pass)
              << " passed, " << failed << " failed, " << count(Status::skip) << " skipped";
    if (failed > 0) {
        std::cout << "; logs of the solid in " << line.options.command.work_dir.string();
    }
    std::cout << std::endl;
    if (failed == 0 && !line.keep) {
        std::filesystem::remove_all(temp);
    } else if (line.keep) {
        std::filesystem::remove_all(temp);
    }
    return failed > 0 ? 1 : 0;
}

} // namespace fsi::conformance
