// fem_solid: stand-alone finite-element solid run of a case file, or the solid participant of
// a coupled run with --coupler (docs/fem_solid.md).
#include "fsi/fem/fem_case.hpp"

int main(int argc, char** argv) {
    return fsi::fem::fem_solid_main(argc, argv);
}
