#pragma once
// The conformance kit: numbered checks that any solid executable speaking fsi.v2 can be run
// against (conformance/README.md lists the checks and the obligations of a solid they enforce,
// docs/coupling.md §7). Each check that needs a fresh solid starts a new process (Session).

#include "fsi/conformance/body_geometry.hpp"
#include "fsi/conformance/session.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace fsi::conformance {

struct KitOptions {
    SolidCommand command;                              // solid, case, overrides, work dirs
    std::optional<std::filesystem::path> support_case; // the same body clamped (check 8)
    double spacing = 0.004;                            // [m] ghost requirements sent in the Welcome
    double band_depth = 0.0144;                        // [m]
    core::Vec lattice_origin = core::Vec::Zero();      // [m]
    std::vector<std::string> only;                     // run only these checks (names); empty: all
    std::optional<std::filesystem::path> record;       // write the translation run's exchange here
    std::optional<std::filesystem::path> replay;       // replay this recording (check 10 only)
};

enum class Status { pass, fail, skip };

struct Verdict {
    Status status = Status::pass;
    std::string name;    // "handshake", "points.volume", ...
    std::string message; // what was found, with the values and the obligation
};

// "PASS handshake: ...".
std::string format_verdict(const Verdict& verdict);

// One exchanged window of a driven run.
struct WindowRecord {
    std::int64_t window = 0;
    double t_begin = 0.0;
    double dt = 0.0;
    std::vector<core::Vec> forces; // what the kit applied
    coupling::Envelope answer;     // the solid's Advanced
    const coupling::Advanced& advanced() const { return std::get<coupling::Advanced>(answer.body); }
};

// A solid started, welcomed and driven through a list of windows.
struct DrivenRun {
    coupling::InterfaceDescription points;
    coupling::Advanced initial;        // window 0
    std::vector<WindowRecord> windows; // 1..N
};

// Forces for the next window from the points and the last reported state.
using ForceLaw = std::function<std::vector<core::Vec>(const coupling::InterfaceDescription&,
                                                      const coupling::Advanced& last)>;

class Kit {
  public:
    Kit(KitOptions options, BodyGeometry body, std::optional<BodyGeometry> support);
    // Runs the selected checks, printing each verdict as it is reached; returns them all.
    std::vector<Verdict> run();

    // ---- building blocks (kit_protocol.cpp) ----
    coupling::Welcome welcome(const std::vector<double>& windows) const;
    // Hello (checked: obligation 1) -> Welcome -> InterfaceDefinition -> Advanced(0).
    DrivenRun start(Session& session, const coupling::Welcome& welcome) const;
    // Drive `windows` with `law` after start(); throws CheckFailure on a protocol error.
    void drive(Session& session, DrivenRun& run, const std::vector<double>& windows,
               const ForceLaw& law) const;

    const KitOptions& options() const { return options_; }
    const BodyGeometry& body() const { return body_; }

  private:
    bool wanted(const std::string& name) const;
    void add(Verdict verdict);
    void add(Status status, const std::string& name, const std::string& message);
    // The checks, in their order (numbers in conformance/README.md).
    void check_handshake();
    void check_refusal();
    void check_points();
    void check_motion(); // translation, energy, windows
    void check_rotation();
    void check_reactions();
    void check_abort();
    void check_replay();
    // Shared by the motion checks: the band must be the body whole for a rigid response.
    std::optional<std::string> band_not_whole() const;

    KitOptions options_;
    BodyGeometry body_;
    std::optional<BodyGeometry> support_;
    std::vector<Verdict> verdicts_;
};

// Check functions of the points (check 3): one verdict per property (kit_points.cpp).
std::vector<Verdict> check_point_set(const coupling::InterfaceDescription& points,
                                     const BodyGeometry& body, double spacing, double band_depth,
                                     const core::Vec& lattice_origin);

// Record file (conformance/README.md "Record format"): what was sent to ('S') and received
// from ('R') the solid, per message: direction, window, raw fsi.v2 Envelope bytes.
void write_record(const std::filesystem::path& file, const std::vector<RecordEntry>& entries);
std::vector<RecordEntry> read_record(const std::filesystem::path& file);

// The program: fsi_conform --solid PATH --case CASE [...]. Returns 0 when every check passed,
// 1 when one failed; throws core::ConfigError for a bad command line or case (exit 2 through
// core::run_program, programs/fsi_conform.cpp).
int run_conform_program(int argc, const char* const* argv);

} // namespace fsi::conformance
