// fake_fluid: prescribed interface load, for tests and debugging (fake_participants.hpp).
// Exit codes: docs/programs.md.
#include "fsi/core/program.hpp"
#include "fsi/coupler/fake_participants.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("fake_fluid", "fake_fluid", [&] {
        return fsi::coupler::run_fake_participant(fsi::coupling::Role::fluid, argc, argv);
    });
}
