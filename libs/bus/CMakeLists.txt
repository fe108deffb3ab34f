# placeholder: filled in by the issue that builds libs/bus
