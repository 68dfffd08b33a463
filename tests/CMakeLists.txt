# One GoogleTest executable per module: tests/<module>/*_test.cpp. Test data paths are
# passed in as ICEDRILL_SOURCE_DIR; the CLI tests get the binary's path as ICEDRILL_BIN.
function(icedrill_module_tests module)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_executable(icedrill_${module}_tests ${_srcs})
  target_include_directories(icedrill_${module}_tests PRIVATE ${ICEDRILL_SOURCE_DIR}/tests)
  target_link_libraries(icedrill_${module}_tests PRIVATE ${ARGN} GTest::gtest_main GTest::gmock
                        icedrill_options)
  target_compile_definitions(icedrill_${module}_tests PRIVATE
                             ICEDRILL_SOURCE_DIR="${ICEDRILL_SOURCE_DIR}"
                             ICEDRILL_BIN="$<TARGET_FILE:icedrill>")
  add_dependencies(icedrill_${module}_tests icedrill)
  gtest_discover_tests(icedrill_${module}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "ICEDRILL_BIN=$<TARGET_FILE:icedrill>")
endfunction()

add_subdirectory(core)
add_subdirectory(doe)
add_subdirectory(surrogate)
add_subdirectory(engine)
add_subdirectory(diagnose)
add_subdirectory(apps)
