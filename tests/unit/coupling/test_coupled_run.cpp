// The coupled time loop against a scripted coupler (a ROUTER socket played by the test):
// substeps land on window ends, checkpoint/restore rewinds the clock, and a request for the
// wrong time is refused with an Abort naming both times.
#include "fsi/coupling/coupled_run.hpp"

#include <gtest/gtest.h>
#include <zmq.hpp>

#include <chrono>
#include <filesystem>
#include <optional>
#include <thread>
#include <unistd.h>

using fsi::core::Vec;
using namespace fsi::coupling;

namespace {

// Every receive of the scripted coupler waits at most this long (a hung loop fails the test).
constexpr std::chrono::milliseconds kReceiveDeadline{5000};

// A solid with one interface point that records what the loop asks of it. Its point's volume
// is the square of the spacing the fluid asked for (fsi.v2: describe() after initialize()).
class RecordingSolid : public SolverAdapter {
  public:
    InterfaceDescription describe() override {
        ++describes;
        return {{7}, {Vec::Constant(0.5)}, {spacing * spacing}};
    }
    void initialize(const Welcome& welcome) override {
        EXPECT_EQ(describes, 0) << "describe() before initialize()";
        t = welcome.t_begin;
        spacing = welcome.ghost_requirements.spacing;
    }
    void write_interface(InterfaceData& data) override {
        data.positions = {Vec::Constant(t)}; // the clock, readable by the coupler
        data.velocities = {Vec::Zero()};
        data.accelerations = {Vec::Zero()};
    }
    void read_interface(const InterfaceData& data, double, double) override {
        last_force = data.forces.empty() ? 0.0 : data.forces[0][0];
    }
    double stable_time_step() override { return 0.3; }
    void advance(double t_step, double dt) override {
        EXPECT_EQ(t_step, t);
        EXPECT_LE(dt, 0.3);
        t = t_step + dt;
        ++substeps;
    }
    void write_output(double) override { ++snapshots; }
    bool can_checkpoint() const override { return true; }
    void checkpoint() override { saved = t; }
    void restore() override {
        t = saved;
        ++restores;
    }

    double t = 0.0;
    double spacing = 0.0;
    int describes = 0;
    double saved = -1.0;
    double last_force = 0.0;
    int substeps = 0;
    int snapshots = 0;
    int restores = 0;
};

class ScriptedCoupler {
  public:
    ScriptedCoupler()
        : endpoint_("ipc://" + (std::filesystem::temp_directory_path() /
                                ("fsi-test-coupled-run-" + std::to_string(::getpid()) + ".ipc"))
                                   .string()) {
        socket_.set(zmq::sockopt::linger, 0);
        socket_.bind(endpoint_);
    }
    const std::string& endpoint() const { return endpoint_; }

    // Next non-Heartbeat message (nullopt after the deadline).
    std::optional<Envelope> receive() {
        for (;;) {
            zmq::pollitem_t items[] = {{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0}};
            zmq::poll(items, 1, kReceiveDeadline);
            if ((items[0].revents & ZMQ_POLLIN) == 0) {
                return std::nullopt;
            }
            zmq::message_t identity;
            zmq::message_t payload;
            (void)socket_.recv(identity);
            (void)socket_.recv(payload);
            identity_ = identity.to_string();
            Envelope envelope = decode(payload.to_string_view(), "the participant");
            if (!std::holds_alternative<Heartbeat>(envelope.body)) {
                return envelope;
            }
        }
    }
    template <class T> T expect(std::int64_t window) {
        std::optional<Envelope> envelope = receive();
        EXPECT_TRUE(envelope.has_value()) << "no message within the deadline";
        if (!envelope) {
            return T{};
        }
        EXPECT_EQ(envelope->window, window);
        const T* body = std::get_if<T>(&envelope->body);
        EXPECT_NE(body, nullptr) << "got " << body_name(envelope->body);
        return body ? *body : T{};
    }
    void send(std::int64_t window, Body body) {
        const std::string bytes = encode(Envelope{kProtocolVersion, window, 0, std::move(body)});
        socket_.send(zmq::buffer(identity_), zmq::send_flags::sndmore);
        socket_.send(zmq::buffer(bytes), zmq::send_flags::none);
    }
    Welcome welcome() const {
        Welcome w;
        w.t_begin = 0.0;
        w.t_end = 2.0;
        w.window_size = 1.0;
        w.window_count = 2;
        w.output_interval = 1.0;
        w.probe_interval = 1.0;
        w.timeout = 5.0;
        w.heartbeat_interval = 0.5;
        w.ghost_requirements.spacing = 0.01;
        w.ghost_requirements.band_depth = 0.036;
        return w;
    }

  private:
    std::string endpoint_;
    zmq::context_t context_{1};
    zmq::socket_t socket_{context_, zmq::socket_type::router};
    std::string identity_;
};

AdvanceRequest request(double t_begin, double dt, double force) {
    AdvanceRequest r;
    r.t_begin = t_begin;
    r.dt_window = dt;
    r.data.forces = {Vec::Constant(force)};
    return r;
}

} // namespace

TEST(CouplingCoupledRun, CheckpointRestoreRepeatsAWindowFromItsStart) {
    ScriptedCoupler coupler;
    RecordingSolid solid;
    std::optional<std::string> failure;
    CoupledRunSummary summary;
    std::thread participant([&] {
        try {
            summary = run_coupled(solid, {coupler.endpoint(), Role::solid, "recording", true, 5.0});
        } catch (const std::exception& error) {
            failure = error.what();
        }
    });
    const Hello hello = coupler.expect<Hello>(0);
    EXPECT_TRUE(hello.can_checkpoint);
    EXPECT_FALSE(hello.ghost_requirements.stated()); // a solid states no requirements
    coupler.send(0, coupler.welcome());
    // The interface points answer the Welcome, placed by its ghost requirements.
    const InterfaceDefinition definition = coupler.expect<InterfaceDefinition>(0);
    ASSERT_EQ(definition.points.size(), 1u);
    EXPECT_EQ(definition.points.volumes[0], 0.01 * 0.01);
    EXPECT_EQ(solid.describes, 1);
    EXPECT_EQ(coupler.expect<Advanced>(0).data.positions.at(0)[0], 0.0);

    coupler.send(1, Checkpoint{Checkpoint::Action::save});
    coupler.send(1, request(0.0, 1.0, 3.0));
    const Advanced first = coupler.expect<Advanced>(1);
    EXPECT_EQ(first.t, 1.0);
    EXPECT_EQ(first.substeps, 4); // ceil(1.0 / 0.3) equal substeps
    coupler.send(1, Checkpoint{Checkpoint::Action::restore});
    coupler.send(1, request(0.0, 1.0, 5.0)); // the same window again, from its start
    const Advanced again = coupler.expect<Advanced>(1);
    EXPECT_EQ(again.t, 1.0);
    EXPECT_EQ(again.data.positions.at(0)[0], 1.0);
    coupler.send(2, request(1.0, 1.0, 6.0));
    EXPECT_EQ(coupler.expect<Advanced>(2).t, 2.0);
    coupler.send(2, Finish{2.0});
    participant.join();
    ASSERT_FALSE(failure.has_value()) << *failure;
    EXPECT_EQ(solid.restores, 1);
    EXPECT_EQ(solid.last_force, 6.0);
    EXPECT_EQ(solid.t, 2.0);
    EXPECT_EQ(summary.windows, 2);
    EXPECT_EQ(summary.substeps, 8); // the repeated window counts once
    EXPECT_EQ(solid.snapshots, 3);  // t = 0, 1, 2
}

TEST(CouplingCoupledRun, RequestForTheWrongTimeIsRefusedWithAnAbort) {
    ScriptedCoupler coupler;
    RecordingSolid solid;
    std::optional<std::string> failure;
    std::thread participant([&] {
        try {
            run_coupled(solid, {coupler.endpoint(), Role::solid, "recording", true, 5.0});
        } catch (const CouplingError& error) {
            failure = error.what();
        }
    });
    (void)coupler.expect<Hello>(0);
    coupler.send(0, coupler.welcome());
    (void)coupler.expect<InterfaceDefinition>(0);
    (void)coupler.expect<Advanced>(0);
    coupler.send(1, request(0.5, 1.0, 0.0));      // the participant is at t = 0
    const Abort abort = coupler.expect<Abort>(1); // names the window it refused
    participant.join();
    ASSERT_TRUE(failure.has_value());
    EXPECT_NE(failure->find("t = 0.5"), std::string::npos) << *failure;
    EXPECT_NE(abort.reason.find("t = 0.5"), std::string::npos) << abort.reason;
    EXPECT_NE(abort.origin.find("solid 'recording'"), std::string::npos) << abort.origin;
}

TEST(CouplingCoupledRun, AbortFromTheCouplerStopsTheParticipantWithItsReason) {
    ScriptedCoupler coupler;
    RecordingSolid solid;
    std::optional<std::string> failure;
    std::thread participant([&] {
        try {
            run_coupled(solid, {coupler.endpoint(), Role::solid, "recording", true, 5.0});
        } catch (const CouplingError& error) {
            failure = error.what();
        }
    });
    (void)coupler.expect<Hello>(0);
    coupler.send(0, coupler.welcome());
    (void)coupler.expect<InterfaceDefinition>(0);
    (void)coupler.expect<Advanced>(0);
    coupler.send(1, Abort{"fluid diverged", "the coupler"});
    participant.join();
    ASSERT_TRUE(failure.has_value());
    EXPECT_NE(failure->find("run aborted by the coupler: fluid diverged"), std::string::npos)
        << *failure;
}

// The participant's timing: compute = the per-window wall times it reported to the coupler
// (summed in the same order), and compute + waiting never exceed the wall time of the run.
TEST(CouplingCoupledRun, ComputeTimeIsTheSumOfTheReportedWindowTimesAndFitsInTheRun) {
    ScriptedCoupler coupler;
    RecordingSolid solid;
    std::optional<std::string> failure;
    CoupledRunSummary summary;
    double run_wall = 0.0;
    std::thread participant([&] {
        try {
            const auto started = std::chrono::steady_clock::now();
            summary = run_coupled(solid, {coupler.endpoint(), Role::solid, "recording", true, 5.0});
            run_wall =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        } catch (const std::exception& error) {
            failure = error.what();
        }
    });
    (void)coupler.expect<Hello>(0);
    coupler.send(0, coupler.welcome());
    (void)coupler.expect<InterfaceDefinition>(0);
    EXPECT_EQ(coupler.expect<Advanced>(0).wall_seconds, 0.0); // initial data: nothing computed
    double reported = 0.0;
    coupler.send(1, request(0.0, 1.0, 1.0));
    reported += coupler.expect<Advanced>(1).wall_seconds;
    coupler.send(2, request(1.0, 1.0, 1.0));
    reported += coupler.expect<Advanced>(2).wall_seconds;
    coupler.send(2, Finish{2.0});
    participant.join();
    ASSERT_FALSE(failure.has_value()) << *failure;
    EXPECT_GT(summary.compute_seconds, 0.0);
    EXPECT_EQ(summary.compute_seconds, reported);
    // The loop waited for three messages (two requests and Finish), each sent only after the
    // coupler had received the previous answer.
    EXPECT_GT(summary.wait_seconds, 0.0);
    EXPECT_LE(summary.compute_seconds + summary.wait_seconds, run_wall);
}

// Obligation 2 (docs/coupling.md §7): a solid asked for points of another dimension refuses.
TEST(CouplingCoupledRun, SolidRefusesGhostRequirementsOfAnotherDimension) {
    ScriptedCoupler coupler;
    RecordingSolid solid;
    std::optional<std::string> failure;
    std::thread participant([&] {
        try {
            run_coupled(solid, {coupler.endpoint(), Role::solid, "recording", true, 5.0});
        } catch (const CouplingError& error) {
            failure = error.what();
        }
    });
    (void)coupler.expect<Hello>(0);
    Welcome welcome = coupler.welcome();
    welcome.ghost_requirements.dim = fsi::core::kDim + 1;
    coupler.send(0, welcome);
    const Abort abort = coupler.expect<Abort>(0);
    participant.join();
    ASSERT_TRUE(failure.has_value());
    const std::string expected = "asks for interface points in " +
                                 std::to_string(fsi::core::kDim + 1) + "D, this solid is " +
                                 std::to_string(fsi::core::kDim) + "D";
    EXPECT_NE(failure->find(expected), std::string::npos) << *failure;
    EXPECT_NE(abort.reason.find(expected), std::string::npos) << abort.reason;
    EXPECT_EQ(solid.describes, 0); // no points were placed
}
