# placeholder: filled in by the issue that builds services/hardware_bridge
