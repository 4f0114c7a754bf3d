// Message codec: every field survives encode/decode bit for bit, arrays travel packed, and
// malformed or foreign messages are refused with the sender named.
#include "fsi/coupling/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using fsi::core::Vec;
using namespace fsi::coupling;

namespace {

// Values that a lossy encoding (float, text) would change.
std::vector<Vec> awkward_vectors(std::size_t n, double offset) {
    std::vector<Vec> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        for (int d = 0; d < fsi::core::kDim; ++d) {
            out[i][d] = offset + 0.1 * static_cast<double>(i) + 1e-17 * d -
                        std::numeric_limits<double>::denorm_min() * static_cast<double>(i % 2);
        }
    }
    if (n > 0) {
        out[0][0] = -0.0;
    }
    return out;
}

InterfaceDescription description(std::size_t n) {
    InterfaceDescription d;
    for (std::size_t i = 0; i < n; ++i) {
        d.ids.push_back(static_cast<fsi::core::ParticleId>(1'000'000'000'000 + i));
        d.volumes.push_back(1e-6 / 3.0 * static_cast<double>(i + 1));
    }
    d.reference_positions = awkward_vectors(n, 0.3);
    return d;
}

void expect_bitwise_equal(const std::vector<Vec>& a, const std::vector<Vec>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        for (int d = 0; d < fsi::core::kDim; ++d) {
            EXPECT_EQ(std::signbit(a[i][d]), std::signbit(b[i][d]));
            EXPECT_EQ(a[i][d], b[i][d]) << "particle " << i << " component " << d;
        }
    }
}

Envelope round_trip(const Envelope& envelope) {
    return decode(encode(envelope), "the test peer");
}

} // namespace

GhostRequirements requirements() {
    GhostRequirements needs;
    needs.spacing = 0.004 / 3.0;
    needs.band_depth = 3.6 * needs.spacing;
    needs.dim = fsi::core::kDim;
    needs.lattice_origin = awkward_vectors(1, 0.7)[0];
    return needs;
}

void expect_same_requirements(const GhostRequirements& a, const GhostRequirements& b) {
    EXPECT_EQ(a.spacing, b.spacing);
    EXPECT_EQ(a.band_depth, b.band_depth);
    EXPECT_EQ(a.dim, b.dim);
    expect_bitwise_equal({a.lattice_origin}, {b.lattice_origin});
}

TEST(CouplingMessages, HelloRoundTripKeepsEveryField) {
    Hello hello;
    hello.role = Role::fluid;
    hello.solver_name = "fluid_solver";
    hello.dim = fsi::core::kDim;
    hello.can_checkpoint = true;
    hello.can_write_checkpoint = true;
    hello.ghost_requirements = requirements();
    hello.available_energy = 2.0 / 3.0;
    const Envelope out = round_trip(Envelope{kProtocolVersion, 0, 0, hello});
    const auto& back = std::get<Hello>(out.body);
    EXPECT_EQ(back.role, Role::fluid);
    EXPECT_EQ(back.solver_name, "fluid_solver");
    EXPECT_EQ(back.protocol_version, kProtocolVersion);
    EXPECT_EQ(back.dim, fsi::core::kDim);
    EXPECT_TRUE(back.can_checkpoint);
    EXPECT_TRUE(back.can_write_checkpoint);
    EXPECT_EQ(back.available_energy, hello.available_energy);
    expect_same_requirements(back.ghost_requirements, hello.ghost_requirements);
}

TEST(CouplingMessages, InterfaceDefinitionRoundTripKeepsEveryPointBitForBit) {
    const InterfaceDefinition definition{description(7)};
    const Envelope out = round_trip(Envelope{kProtocolVersion, 0, 0, definition});
    const auto& back = std::get<InterfaceDefinition>(out.body);
    EXPECT_EQ(back.points.ids, definition.points.ids);
    EXPECT_EQ(back.points.volumes, definition.points.volumes);
    expect_bitwise_equal(back.points.reference_positions, definition.points.reference_positions);
    EXPECT_EQ(body_name(out.body), "InterfaceDefinition");
}

TEST(CouplingMessages, WelcomeRoundTripKeepsSettingsAndSolidInterface) {
    Welcome welcome;
    welcome.t_begin = 0.0;
    welcome.t_end = 1.5;
    welcome.window_size = 1e-3 / 3.0;
    welcome.window_count = 4501;
    welcome.scheme = Scheme::parallel_explicit;
    welcome.output_interval = 0.01;
    welcome.probe_interval = 1e-4;
    welcome.timeout = 12.5;
    welcome.heartbeat_interval = 0.75;
    welcome.case_name = "dam_break_plate";
    welcome.restart_window = 40;
    welcome.solid_interface = description(3);
    welcome.ghost_requirements = requirements();
    const Envelope out = round_trip(Envelope{kProtocolVersion, 0, 0, welcome});
    const auto& back = std::get<Welcome>(out.body);
    EXPECT_EQ(back.t_end, 1.5);
    EXPECT_EQ(back.window_size, 1e-3 / 3.0);
    EXPECT_EQ(back.window_count, 4501);
    EXPECT_EQ(back.scheme, Scheme::parallel_explicit);
    EXPECT_EQ(back.output_interval, 0.01);
    EXPECT_EQ(back.probe_interval, 1e-4);
    EXPECT_EQ(back.timeout, 12.5);
    EXPECT_EQ(back.heartbeat_interval, 0.75);
    EXPECT_EQ(back.case_name, "dam_break_plate");
    EXPECT_EQ(back.restart_window, 40);
    EXPECT_EQ(back.solid_interface.ids, welcome.solid_interface.ids);
    expect_bitwise_equal(back.solid_interface.reference_positions,
                         welcome.solid_interface.reference_positions);
    expect_same_requirements(back.ghost_requirements, welcome.ghost_requirements);
}

TEST(CouplingMessages, AdvanceRequestRoundTripKeepsSolidStateAndEnvelope) {
    AdvanceRequest request;
    request.t_begin = 0.123456789012345678;
    request.dt_window = 2.5e-4;
    request.data.positions = awkward_vectors(11, 1.0);
    request.data.velocities = awkward_vectors(11, -2.0);
    request.data.accelerations = awkward_vectors(11, 9.81);
    const Envelope out = round_trip(Envelope{kProtocolVersion, 42, 3, request});
    EXPECT_EQ(out.protocol_version, kProtocolVersion);
    EXPECT_EQ(out.window, 42);
    EXPECT_EQ(out.iteration, 3);
    const auto& back = std::get<AdvanceRequest>(out.body);
    EXPECT_EQ(back.t_begin, request.t_begin);
    EXPECT_EQ(back.dt_window, request.dt_window);
    expect_bitwise_equal(back.data.positions, request.data.positions);
    expect_bitwise_equal(back.data.velocities, request.data.velocities);
    expect_bitwise_equal(back.data.accelerations, request.data.accelerations);
    EXPECT_TRUE(back.data.forces.empty());
    EXPECT_TRUE(back.data.pressures.empty());
}

TEST(CouplingMessages, AdvancedRoundTripKeepsForcesPressuresAndCounters) {
    Advanced advanced;
    advanced.t = 0.5;
    advanced.substeps = 17;
    advanced.wall_seconds = 0.25;
    advanced.data.forces = awkward_vectors(5, -1e5);
    advanced.data.pressures = {1.0, -2.0, 3.5e4, 0.1, 1e-300};
    const Envelope out = round_trip(Envelope{kProtocolVersion, 7, 0, advanced});
    const auto& back = std::get<Advanced>(out.body);
    EXPECT_EQ(back.t, 0.5);
    EXPECT_EQ(back.substeps, 17);
    EXPECT_EQ(back.wall_seconds, 0.25);
    expect_bitwise_equal(back.data.forces, advanced.data.forces);
    EXPECT_EQ(back.data.pressures, advanced.data.pressures);
}

TEST(CouplingMessages, SmallMessagesRoundTrip) {
    EXPECT_EQ(
        std::get<Reject>(round_trip(Envelope{kProtocolVersion, 0, 0, Reject{"why"}}).body).reason,
        "why");
    const auto abort =
        std::get<Abort>(round_trip(Envelope{kProtocolVersion, 9, 0, Abort{"NaN", "fluid"}}).body);
    EXPECT_EQ(abort.reason, "NaN");
    EXPECT_EQ(abort.origin, "fluid");
    EXPECT_EQ(std::get<Checkpoint>(round_trip(Envelope{kProtocolVersion, 1, 0,
                                                       Checkpoint{Checkpoint::Action::restore}})
                                       .body)
                  .action,
              Checkpoint::Action::restore);
    EXPECT_EQ(std::get<Finish>(round_trip(Envelope{kProtocolVersion, 1, 0, Finish{2.0}}).body).t,
              2.0);
    const auto written = std::get<Checkpoint>(
        round_trip(Envelope{kProtocolVersion, 30, 0,
                            Checkpoint{Checkpoint::Action::written, "fluid/checkpoint/w.h5"}})
            .body);
    EXPECT_EQ(written.action, Checkpoint::Action::written);
    EXPECT_EQ(written.path, "fluid/checkpoint/w.h5");
    for (const auto action :
         {Checkpoint::Action::save, Checkpoint::Action::write, Checkpoint::Action::commit}) {
        EXPECT_EQ(std::get<Checkpoint>(
                      round_trip(Envelope{kProtocolVersion, 3, 0, Checkpoint{action}}).body)
                      .action,
                  action);
    }
    EXPECT_TRUE(std::holds_alternative<Heartbeat>(
        round_trip(Envelope{kProtocolVersion, 1, 0, Heartbeat{}}).body));
    EXPECT_EQ(body_name(Body{AdvanceRequest{}}), "AdvanceRequest");
}

TEST(CouplingMessages, VectorArraysTravelPackedNotPerValue) {
    // Packed repeated double costs 8 bytes per value; unpacked would cost 9 (tag + value).
    constexpr std::size_t n = 1000;
    Advanced advanced;
    advanced.data.forces = awkward_vectors(n, 1.0);
    const std::size_t payload = 8 * n * fsi::core::kDim;
    const std::size_t overhead = 64; // envelope, tags and lengths: a few bytes each
    EXPECT_LE(encode(Envelope{kProtocolVersion, 1, 0, advanced}).size(), payload + overhead);
}

TEST(CouplingMessages, GarbageIsRefusedNamingTheSender) {
    try {
        decode(std::string("\xff\xff\xff\xff", 4), "fluid 'fluid_solver'");
        FAIL() << "garbage was accepted";
    } catch (const CouplingError& error) {
        EXPECT_NE(std::string(error.what()).find("fluid 'fluid_solver'"), std::string::npos);
    }
}

TEST(CouplingMessages, EnvelopeWithoutBodyIsRefused) {
    EXPECT_THROW(decode("", "solid 'x'"), CouplingError);
}

TEST(CouplingMessages, InconsistentArrayLengthsAreRefusedOnDecode) {
    // Concatenated protobuf messages merge (repeated fields append): 3 forces + 2 pressures.
    Advanced forces;
    forces.data.forces = awkward_vectors(3, 0.0);
    Advanced pressures;
    pressures.data.pressures = {1.0, 2.0};
    const std::string bytes = encode(Envelope{kProtocolVersion, 1, 0, forces}) +
                              encode(Envelope{kProtocolVersion, 1, 0, pressures});
    try {
        decode(bytes, "fluid 'f'");
        FAIL() << "inconsistent arrays were accepted";
    } catch (const CouplingError& error) {
        EXPECT_NE(std::string(error.what()).find("pressures"), std::string::npos) << error.what();
    }
}

TEST(CouplingMessages, InconsistentArrayLengthsAreRefusedOnEncode) {
    InterfaceData data;
    data.positions = awkward_vectors(3, 0.0);
    data.velocities = awkward_vectors(2, 0.0);
    EXPECT_THROW(encode(Envelope{kProtocolVersion, 1, 0, Advanced{0.0, data, 0, 0.0}}),
                 CouplingError);
    InterfaceDescription bad = description(2);
    bad.volumes.pop_back();
    EXPECT_THROW(encode(Envelope{kProtocolVersion, 0, 0, InterfaceDefinition{bad}}), CouplingError);
}

TEST(CouplingMessages, HelloOfAnotherDimensionKeepsItsDimensionButNoArrays) {
    Hello hello;
    hello.role = Role::fluid;
    hello.dim = fsi::core::kDim;
    hello.ghost_requirements = requirements();
    const std::string bytes = encode(Envelope{kProtocolVersion, 0, 0, hello});
    const int other_dim = fsi::core::kDim == 2 ? 3 : 2;
    // The receiver is told it expects other_dim: the arrays cannot be laid out, only reported.
    const auto back = std::get<Hello>(decode(bytes, "fluid 'f'", other_dim).body);
    EXPECT_EQ(back.dim, fsi::core::kDim);
    EXPECT_FALSE(back.ghost_requirements.stated());
}

TEST(CouplingProtocolVersion, VersionOneIsRefusedByItsPackageName) {
    try {
        check_protocol_version(Envelope{1, 0, 0, Heartbeat{}}, "solid 'old_solid'");
        FAIL() << "a fsi.v1 peer was accepted";
    } catch (const CouplingError& error) {
        const std::string what = error.what();
        EXPECT_NE(what.find("solid 'old_solid' speaks protocol version 1 (fsi.v1)"),
                  std::string::npos)
            << what;
        EXPECT_NE(what.find("version 2 (fsi.v2)"), std::string::npos) << what;
    }
}

TEST(CouplingProtocolVersion, MatchingVersionIsAccepted) {
    EXPECT_NO_THROW(check_protocol_version(Envelope{kProtocolVersion, 0, 0, Heartbeat{}}, "x"));
}

TEST(CouplingProtocolVersion, MismatchNamesSenderAndBothVersions) {
    try {
        check_protocol_version(Envelope{kProtocolVersion + 1, 0, 0, Heartbeat{}}, "fluid 'old'");
        FAIL() << "a foreign protocol version was accepted";
    } catch (const CouplingError& error) {
        const std::string what = error.what();
        EXPECT_NE(what.find("fluid 'old'"), std::string::npos) << what;
        EXPECT_NE(what.find(std::to_string(kProtocolVersion + 1)), std::string::npos) << what;
        EXPECT_NE(what.find(std::to_string(kProtocolVersion)), std::string::npos) << what;
    }
}
