# placeholder: filled in by the issue that builds libs/rig_protocol
