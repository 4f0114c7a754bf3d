// fsi_conform: the conformance kit of the coupling protocol (conformance/README.md). Exit
// codes: docs/programs.md (1 also when a check failed).
#include "fsi/conformance/kit.hpp"
#include "fsi/core/program.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("fsi_conform", "fsi_conform", [&] {
        return fsi::conformance::run_conform_program(argc, argv);
    });
}
