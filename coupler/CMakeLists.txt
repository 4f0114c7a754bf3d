# placeholder: filled in by the coupler work
