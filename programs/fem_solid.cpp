// fem_solid: stand-alone finite-element solid run of a case file, or the solid participant of
// a coupled run with --coupler (docs/fem_solid.md). Exit codes: docs/programs.md.
#include "fsi/core/program.hpp"
#include "fsi/fem/fem_case.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("fem_solid", "solid", [&] {
        fsi::fem::run_fem_solid(fsi::core::parse_command_line(
            argc, argv, "fem_solid",
            "Finite-element solid (deal.II; Q1/Q2, linear elastic and Saint Venant-Kirchhoff): "
            "runs the [solid] part of a case"));
        return 0;
    });
}
