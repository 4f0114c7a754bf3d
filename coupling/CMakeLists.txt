# placeholder: filled in by the coupling work
