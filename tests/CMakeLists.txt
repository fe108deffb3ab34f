# Cross-cutting tests (end-to-end runs of the binaries) live here; unit tests sit beside the code.
