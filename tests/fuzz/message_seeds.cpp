// Seed corpus of the message fuzzer: one encoded message of every body type, with the
// interface arrays filled as a real run fills them, written to DIR/<name>.bin.
//
//   fuzz_message_seeds DIR
#include "fsi/coupling/messages.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace fsi::coupling;
using fsi::core::Vec;

InterfaceDescription points(int n) {
    InterfaceDescription d;
    for (int i = 0; i < n; ++i) {
        d.ids.push_back(100 + i);
        d.reference_positions.push_back(Vec::Constant(0.01 * i));
        d.volumes.push_back(1e-6);
    }
    return d;
}

InterfaceData kinematics(int n) {
    InterfaceData data;
    for (int i = 0; i < n; ++i) {
        data.positions.push_back(Vec::Constant(0.3 + 0.001 * i));
        data.velocities.push_back(Vec::Constant(0.01 * i));
        data.accelerations.push_back(Vec::Constant(-9.81));
    }
    return data;
}

InterfaceData loads(int n) {
    InterfaceData data;
    for (int i = 0; i < n; ++i) {
        data.forces.push_back(Vec::Constant(1.5 * i));
        data.pressures.push_back(1000.0 + i);
    }
    return data;
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: fuzz_message_seeds DIR\n";
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    Hello fluid;
    fluid.solver_name = "fluid_solver";
    fluid.can_checkpoint = true;
    fluid.ghost_requirements = {0.004, 0.0144, fsi::core::kDim, Vec::Constant(0.002)};
    fluid.available_energy = 12.5;
    Hello solid;
    solid.role = Role::solid;
    solid.solver_name = "solid_solver";
    solid.can_write_checkpoint = true;
    Welcome welcome;
    welcome.t_end = 0.4;
    welcome.window_size = 4e-4;
    welcome.window_count = 1000;
    welcome.output_interval = 0.01;
    welcome.probe_interval = 0.001;
    welcome.timeout = 60.0;
    welcome.heartbeat_interval = 1.0;
    welcome.solid_interface = points(4);
    welcome.case_name = "dam_break_elastic_plate";
    welcome.ghost_requirements = fluid.ghost_requirements;
    const std::vector<std::pair<std::string, Envelope>> seeds = {
        {"hello_fluid", {kProtocolVersion, 0, 0, fluid}},
        {"hello_solid", {kProtocolVersion, 0, 0, solid}},
        {"welcome", {kProtocolVersion, 0, 0, welcome}},
        {"interface_definition", {kProtocolVersion, 0, 0, InterfaceDefinition{points(5)}}},
        {"reject", {kProtocolVersion, 0, 0, Reject{"protocol version mismatch"}}},
        {"advance_request", {kProtocolVersion, 3, 0, AdvanceRequest{8e-4, 4e-4, loads(5)}}},
        {"advanced", {kProtocolVersion, 3, 0, Advanced{1.2e-3, kinematics(5), 12, 0.01}}},
        {"checkpoint_write", {kProtocolVersion, 10, 0, Checkpoint{Checkpoint::Action::write}}},
        {"checkpoint_written",
         {kProtocolVersion, 10, 0, Checkpoint{Checkpoint::Action::written, "solid/ck.h5"}}},
        {"abort", {kProtocolVersion, 7, 1, Abort{"density collapse", "fluid"}}},
        {"heartbeat", {kProtocolVersion, 0, 0, Heartbeat{}}},
        {"finish", {kProtocolVersion, 1000, 0, Finish{0.4}}},
    };
    for (auto [name, envelope] : seeds) {
        envelope.sequence = 5;
        envelope.ack = 4;
        std::ofstream out(dir / (name + ".bin"), std::ios::binary);
        out << encode(envelope);
        if (!out) {
            std::cerr << "fuzz_message_seeds: cannot write " << (dir / name).string() << "\n";
            return 1;
        }
    }
    return 0;
}
