// fake_fluid: prescribed interface load, for tests and debugging (fake_participants.hpp).
#include "fsi/coupler/fake_participants.hpp"

int main(int argc, char** argv) {
    return fsi::coupler::run_fake_participant(fsi::coupling::Role::fluid, argc, argv);
}
