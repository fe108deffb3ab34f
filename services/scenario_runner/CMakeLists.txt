# placeholder: filled in by the issue that builds services/scenario_runner
