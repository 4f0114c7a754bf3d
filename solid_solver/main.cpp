// solid_solver: stand-alone NOSB-PD solid run of a case file (see docs/solid.md).
#include "fsi/solid/solid_case.hpp"

int main(int argc, char** argv) {
    return fsi::solid::solid_solver_main(argc, argv);
}
