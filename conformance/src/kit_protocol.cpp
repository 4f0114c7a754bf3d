// The protocol part of the kit: Welcome, start, drive, and the checks of the handshake (1),
// the refusals (2) and the abort paths (9).
#include "fsi/conformance/kit.hpp"

#include <chrono>
#include <iomanip>
#include <numeric>
#include <sstream>

namespace fsi::conformance {
namespace {

using coupling::Advanced;
using coupling::Envelope;
using Clock = std::chrono::steady_clock;

constexpr double kHelloSeconds = 30.0;   // [s] obligation 1: the Hello within this
constexpr double kAnswerSeconds = 60.0;  // [s] any other answer of the solid
constexpr double kRefusalSeconds = 10.0; // [s] obligations 2 and 9: exit within this
constexpr double kRunTimeout = 30.0;     // [s] the Welcome's timeout of a normal run
constexpr double kVanishTimeout = 3.0;   // [s] ... of the vanished-coupler run
constexpr double kHeartbeat = 0.5;       // [s] the Welcome's heartbeat interval

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// The Hello of obligation 1, or CheckFailure.
coupling::Hello expect_hello(Session& session) {
    const Envelope envelope = session.receive(kHelloSeconds, "its Hello (obligation 1)");
    const auto* hello = std::get_if<coupling::Hello>(&envelope.body);
    std::ostringstream what;
    if (hello == nullptr) {
        what << "the first message is a " << coupling::body_name(envelope.body)
             << ", not a Hello (obligation 1)";
    } else if (hello->role != coupling::Role::solid) {
        what << "the Hello announces role " << coupling::to_string(hello->role)
             << ", expected solid (obligation 1)";
    } else if (hello->protocol_version != coupling::kProtocolVersion ||
               envelope.protocol_version != coupling::kProtocolVersion) {
        what << "the Hello announces protocol version " << hello->protocol_version
             << " in an envelope of version " << envelope.protocol_version << ", expected "
             << coupling::kProtocolVersion << " (obligation 1)";
    } else if (hello->dim != 2) {
        what << "the Hello announces dimension " << hello->dim << ", expected 2 (obligation 1)";
    } else {
        return *hello;
    }
    throw CheckFailure(what.str());
}

void require_state(const coupling::InterfaceData& data, std::size_t n, std::int64_t window) {
    for (auto [size, field] : {std::pair{data.positions.size(), "positions"},
                               std::pair{data.velocities.size(), "velocities"},
                               std::pair{data.accelerations.size(), "accelerations"}}) {
        if (size != n) {
            std::ostringstream what;
            what << "the Advanced of window " << window << " holds " << size << " " << field
                 << ", the interface has " << n << " points (obligation 6)";
            throw CheckFailure(what.str());
        }
    }
}

// Waits up to kRefusalSeconds for the solid to give up. Returns an explanation if it did
// not (it went on with the run, or stayed), empty if it exited non-zero.
std::string await_refusal(Session& session, const std::string& refused_what,
                          const std::string& must_name, double& seconds) {
    const Clock::time_point started = Clock::now();
    std::ostringstream what;
    try {
        for (;;) {
            const Envelope envelope =
                session.receive(kRefusalSeconds - seconds_since(started), "its exit");
            if (!std::holds_alternative<coupling::Abort>(envelope.body)) {
                what << "the solid accepted " << refused_what << ": it answered with a "
                     << coupling::body_name(envelope.body) << " of window " << envelope.window;
                return what.str();
            }
        }
    } catch (const CheckFailure&) {
        // It exited (or stayed silent: then it was killed, seen below).
    }
    seconds = seconds_since(started);
    const std::optional<int> status = session.wait_exit(kRefusalSeconds);
    if (!status || seconds > kRefusalSeconds) {
        what << "the solid still ran " << kRefusalSeconds << " s after " << refused_what
             << " (killed)";
    } else if (exited_cleanly(*status)) {
        what << "the solid exited with status 0 after " << refused_what << ", expected non-zero";
    } else if (session.log_text().find(must_name) == std::string::npos) {
        what << "the solid " << describe_status(*status) << " after " << refused_what
             << " but its log (" << session.log_file().string() << ") does not contain \""
             << must_name << "\"";
    }
    return what.str();
}

} // namespace

coupling::Welcome Kit::welcome(const std::vector<double>& windows) const {
    coupling::Welcome w;
    w.t_begin = 0.0;
    w.t_end = std::accumulate(windows.begin(), windows.end(), 0.0);
    w.window_size = windows.empty() ? 1e-3 : windows.front();
    w.window_count = static_cast<std::int64_t>(windows.size());
    w.scheme = coupling::Scheme::serial_explicit;
    w.output_interval = w.t_end > 0.0 ? w.t_end : 1.0;
    w.probe_interval = w.window_size;
    w.timeout = kRunTimeout;
    w.heartbeat_interval = kHeartbeat;
    w.case_name = "conformance";
    w.ghost_requirements.spacing = options_.spacing;
    w.ghost_requirements.band_depth = options_.band_depth;
    w.ghost_requirements.dim = 2;
    w.ghost_requirements.lattice_origin = options_.lattice_origin;
    return w;
}

DrivenRun Kit::start(Session& session, const coupling::Welcome& welcome) const {
    (void)expect_hello(session);
    session.send(0, welcome);
    const Envelope definition =
        session.receive(kAnswerSeconds, "its InterfaceDefinition (obligation 3)");
    const auto* points = std::get_if<coupling::InterfaceDefinition>(&definition.body);
    if (points == nullptr || definition.window != 0) {
        std::ostringstream what;
        what << "after the Welcome the solid sent a " << coupling::body_name(definition.body)
             << " of window " << definition.window
             << ", expected its InterfaceDefinition of window 0 (obligation 3)";
        if (const auto* abort = std::get_if<coupling::Abort>(&definition.body)) {
            what << ": " << abort->reason;
        }
        throw CheckFailure(what.str());
    }
    DrivenRun run;
    run.points = points->points;
    const Envelope initial = session.receive(kAnswerSeconds, "its Advanced of window 0");
    const auto* advanced = std::get_if<Advanced>(&initial.body);
    if (advanced == nullptr || initial.window != 0) {
        throw CheckFailure("after its InterfaceDefinition the solid sent a " +
                           std::string(coupling::body_name(initial.body)) + " of window " +
                           std::to_string(initial.window) +
                           ", expected its Advanced of window 0 (obligation 6)");
    }
    require_state(advanced->data, run.points.size(), 0);
    run.initial = *advanced;
    return run;
}

void Kit::drive(Session& session, DrivenRun& run, const std::vector<double>& windows,
                const ForceLaw& law) const {
    double t = 0.0;
    const std::size_t n = run.points.size();
    for (std::size_t k = 0; k < windows.size(); ++k) {
        WindowRecord record;
        record.window = static_cast<std::int64_t>(k + 1);
        record.t_begin = t;
        record.dt = windows[k];
        const Advanced& last = run.windows.empty() ? run.initial : run.windows.back().advanced();
        record.forces = law(run.points, last);
        coupling::InterfaceData data;
        data.forces = record.forces;
        data.pressures.assign(n, 0.0);
        session.send(record.window, coupling::AdvanceRequest{t, windows[k], std::move(data)});
        record.answer = session.receive(kAnswerSeconds,
                                        "its Advanced of window " + std::to_string(record.window));
        if (const auto* abort = std::get_if<coupling::Abort>(&record.answer.body)) {
            throw CheckFailure("the solid aborted in window " + std::to_string(record.window) +
                               ": " + abort->reason);
        }
        if (!std::holds_alternative<Advanced>(record.answer.body)) {
            throw CheckFailure("the solid answered the AdvanceRequest of window " +
                               std::to_string(record.window) + " with a " +
                               std::string(coupling::body_name(record.answer.body)) +
                               " (obligation 7)");
        }
        require_state(record.advanced().data, n, record.window);
        run.windows.push_back(std::move(record));
        t += windows[k];
    }
}

void Kit::check_handshake() {
    Session session(options_.command, "handshake");
    const Clock::time_point started = Clock::now();
    try {
        const coupling::Hello hello = expect_hello(session);
        std::ostringstream what;
        what << std::setprecision(3) << "the first message is a Hello of solid '"
             << hello.solver_name << "', protocol version " << hello.protocol_version
             << ", dimension " << hello.dim << ", " << seconds_since(started)
             << " s after the start (obligation 1)";
        add(Status::pass, "handshake", what.str());
    } catch (const CheckFailure& failure) {
        add(Status::fail, "handshake", failure.what());
    }
}

void Kit::check_refusal() {
    struct Case {
        std::string name;
        std::string refused;   // what the kit sends, for messages
        std::string must_name; // the log must contain this
    };
    const Case cases[] = {{"refusal.reject", "a Reject of its Hello", "protocol version mismatch"},
                          {"refusal.version", "a Welcome of protocol version 1", "version 1"},
                          {"refusal.dimension", "a Welcome asking for 3D interface points", ""}};
    for (const Case& c : cases) {
        Session session(options_.command, c.name);
        try {
            (void)expect_hello(session);
            if (c.name == "refusal.reject") {
                session.send(0, coupling::Reject{"protocol version mismatch: the conformance kit "
                                                 "refuses this solid on purpose (check 2)"});
            } else if (c.name == "refusal.version") {
                session.send(0, welcome({1e-3}), 1);
            } else {
                coupling::Welcome w = welcome({1e-3});
                w.ghost_requirements.dim = 3;
                session.send(0, w);
            }
            double seconds = 0.0;
            const std::string problem = await_refusal(session, c.refused, c.must_name, seconds);
            if (!problem.empty()) {
                add(Status::fail, c.name, problem + " (obligation 2)");
                continue;
            }
            std::ostringstream what;
            what << std::setprecision(3) << "after " << c.refused
                 << " the solid exited non-zero in " << seconds << " s"
                 << (c.must_name.empty() ? "" : ", its log names \"" + c.must_name + "\"")
                 << " (obligation 2)";
            add(Status::pass, c.name, what.str());
        } catch (const CheckFailure& failure) {
            add(Status::fail, c.name, failure.what());
        }
    }
}

void Kit::check_abort() {
    const ForceLaw no_force = [](const coupling::InterfaceDescription& points, const Advanced&) {
        return std::vector<core::Vec>(points.size(), core::Vec::Zero());
    };
    {
        Session session(options_.command, "abort");
        try {
            DrivenRun run = start(session, welcome({1e-3, 1e-3, 1e-3, 1e-3}));
            drive(session, run, {1e-3, 1e-3}, no_force);
            const std::string reason = "run aborted on purpose by the conformance kit in window 3";
            session.send(3, coupling::Abort{reason, "the coupler"});
            double seconds = 0.0;
            const std::string problem = await_refusal(session, "an Abort", reason, seconds);
            std::ostringstream what;
            what << std::setprecision(3);
            if (problem.empty()) {
                what << "after an Abort in window 3 the solid exited non-zero in " << seconds
                     << " s, its log names the reason (obligation 9)";
            } else {
                what << problem << " (obligation 9)";
            }
            add(problem.empty() ? Status::pass : Status::fail, "abort.abort", what.str());
        } catch (const CheckFailure& failure) {
            add(Status::fail, "abort.abort", failure.what());
        }
    }
    Session session(options_.command, "vanished");
    try {
        coupling::Welcome w = welcome({1e-3, 1e-3, 1e-3});
        w.timeout = kVanishTimeout;
        DrivenRun run = start(session, w);
        drive(session, run, {1e-3}, no_force);
        session.close_socket();
        const Clock::time_point closed = Clock::now();
        const std::optional<int> status = session.wait_exit(kVanishTimeout + kRefusalSeconds);
        const double seconds = seconds_since(closed);
        std::ostringstream what;
        what << std::setprecision(3);
        Status verdict = Status::fail;
        if (!status) {
            what << "the solid still ran " << kVanishTimeout + kRefusalSeconds
                 << " s after the kit closed its socket in window 2 (Welcome timeout "
                 << kVanishTimeout << " s; killed)";
        } else if (exited_cleanly(*status)) {
            what << "the solid exited with status 0 after the kit vanished, expected non-zero";
        } else if (session.log_text().find("coupler") == std::string::npos) {
            what << "the solid " << describe_status(*status)
                 << " after the kit vanished, but its log (" << session.log_file().string()
                 << ") does not name the coupler";
        } else {
            verdict = Status::pass;
            what << "the kit closed its socket in window 2: the solid " << describe_status(*status)
                 << " " << seconds << " s later, naming the coupler";
        }
        add(verdict, "abort.vanished", what.str() + " (obligation 9)");
    } catch (const CheckFailure& failure) {
        add(Status::fail, "abort.vanished", failure.what());
    }
}

} // namespace fsi::conformance
