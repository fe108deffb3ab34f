# placeholder: filled in by the issue that builds services/learner
