// coupler: the clock of a coupled run (docs/coupling.md).
//   coupler --bind tcp://*:5555 --case cases/X.toml [--output DIR] [--set k=v]... [--force]
#include "fsi/coupler/coupler_main.hpp"

int main(int argc, char** argv) {
    return fsi::coupler::run_coupler_program(argc, argv);
}
