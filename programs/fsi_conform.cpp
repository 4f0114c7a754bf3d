// fsi_conform: the conformance kit of the coupling protocol (conformance/README.md).
#include "fsi/conformance/kit.hpp"

int main(int argc, char** argv) {
    return fsi::conformance::run_conform_program(argc, argv);
}
