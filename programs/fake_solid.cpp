// fake_solid: prescribed interface motion, for tests and debugging (fake_participants.hpp).
#include "fsi/coupler/fake_participants.hpp"

int main(int argc, char** argv) {
    return fsi::coupler::run_fake_participant(fsi::coupling::Role::solid, argc, argv);
}
