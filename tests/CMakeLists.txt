# Tier-3 tests: real executables as separate processes on loopback, each test on its own domain
# (docs/testing.md lists the ids), with hard timeouts; every process a test starts is ended by it.
add_subdirectory(support)
add_subdirectory(integration)
add_subdirectory(security)

# The tree's format (docs/style.md): every tracked C/C++ file as .clang-format says.
add_test(NAME format_check COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/check-format.sh)
set_tests_properties(format_check PROPERTIES LABELS style TIMEOUT 120)
