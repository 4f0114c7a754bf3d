// fake_solid: prescribed interface motion, for tests and debugging (fake_participants.hpp).
// Exit codes: docs/programs.md.
#include "fsi/core/program.hpp"
#include "fsi/coupler/fake_participants.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("fake_solid", "fake_solid", [&] {
        return fsi::coupler::run_fake_participant(fsi::coupling::Role::solid, argc, argv);
    });
}
