# placeholder: filled in by the issue that builds services/replay_buffer
