#pragma once
// Case-file front end of the solid solver (filled in by the next step).
namespace fsi::solid {
int solid_solver_main(int argc, char** argv);
} // namespace fsi::solid
