# The icedrill command line. Each subcommand lives in its own src/<name>_command.cpp and
# registers itself (see command_registry.h), so adding one needs no edit here or in main.cpp.
file(GLOB apps_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(icedrill ${apps_sources})
target_include_directories(icedrill PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(icedrill PRIVATE icedrill_core icedrill_doe icedrill_surrogate
                      icedrill_engine icedrill_diagnose CLI11::CLI11 icedrill_options)
target_compile_definitions(icedrill PRIVATE ICEDRILL_VERSION="${PROJECT_VERSION}"
                           ICEDRILL_SOURCE_DIR="${ICEDRILL_SOURCE_DIR}")
set_target_properties(icedrill PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
