# placeholder: filled in by the fluid_solver work
