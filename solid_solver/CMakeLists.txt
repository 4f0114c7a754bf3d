# placeholder: filled in by the solid_solver work
