# Tier-3 tests: real executables as separate processes on loopback, each test on its own domain
# (docs/testing.md lists the ids), with hard timeouts; every process a test starts is ended by it.
add_subdirectory(support)
add_subdirectory(integration)
