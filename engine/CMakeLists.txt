# icedrill_engine: see DESIGN.md for what this module owns. Sources are picked up from src/ so
# that adding a file (a new heat term, a new design type) needs no edit here.
file(GLOB_RECURSE engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(engine_sources)
  add_library(icedrill_engine STATIC ${engine_sources})
else()
  add_library(icedrill_engine INTERFACE)
endif()
get_target_property(_type icedrill_engine TYPE)
if(_type STREQUAL "INTERFACE_LIBRARY")
  target_include_directories(icedrill_engine INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
else()
  target_include_directories(icedrill_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(icedrill_engine PUBLIC icedrill_core Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE HDF5::HDF5 PRIVATE icedrill_options)
endif()
if(NOT _type STREQUAL "INTERFACE_LIBRARY")
  # The contact loop calls sqrt many times per contact; without errno semantics it is one
  # instruction (no library fallback branch). The engine never reads errno.
  target_compile_options(icedrill_engine PRIVATE -fno-math-errno)
  # The batched contact law has clones for wider vector units (pair_batch.cpp); without
  # contracting a*b+c into fused multiply-adds every clone rounds exactly as the portable one,
  # so a run gives the same numbers on any x86-64 CPU.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/sim/pair_batch.cpp
                              PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
# MPI is optional: with it, `icedrill campaign` under mpirun spreads its mechanical runs over
# the ranks (engine/src/campaign/distributed.cpp); without it, the same code refuses to run as
# several ranks rather than run N copies into one folder.
if(MPI_CXX_FOUND AND NOT _type STREQUAL "INTERFACE_LIBRARY")
  target_link_libraries(icedrill_engine PRIVATE MPI::MPI_CXX)
  target_compile_definitions(icedrill_engine PRIVATE ICEDRILL_HAVE_MPI=1)
endif()
