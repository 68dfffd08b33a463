icedrill_module_tests(engine icedrill_engine)

# A test program (the campaign with the FakeRunner test double) that campaign_mpi_test.cpp
# starts under mpirun; it is not a *_test.cpp, so the glob above leaves it out. It is built
# beside icedrill_engine_tests, which finds it there.
add_executable(icedrill_campaign_fake campaign_mpi_fake_main.cpp)
target_include_directories(icedrill_campaign_fake PRIVATE ${ICEDRILL_SOURCE_DIR}/tests)
target_link_libraries(icedrill_campaign_fake PRIVATE icedrill_engine icedrill_options)
add_dependencies(icedrill_engine_tests icedrill_campaign_fake)
