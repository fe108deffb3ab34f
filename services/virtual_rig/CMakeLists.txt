# placeholder: filled in by the issue that builds services/virtual_rig
