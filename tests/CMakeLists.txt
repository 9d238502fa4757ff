# Unit tests: one GoogleTest binary per core area / library, from tests/unit/<area>/*.cpp, so a
# change in one area cannot break the build of another's tests.
# Everything a test reads lives in the repository (tests/data/README says where it comes from).
set(VVT_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(VVT_REFERENCE_DIR "${VVT_TEST_DATA_DIR}/reference")

set(VVT_TEST_COST_sim 100)
set(VVT_TEST_COST_cli 60)
set(VVT_TEST_COST_ident 40)

function(vvt_unit_test_area area)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${area}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${area} ${sources})
  target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main vvt_warnings
                                             vvt_test_support)
  vvt_unity(test_${area})
  # COST orders the first run on a clean build (ctest keeps measured costs after that): the
  # simulation-heavy areas start first so that the two cores finish together.
  set(cost 1)
  if(DEFINED VVT_TEST_COST_${area})
    set(cost ${VVT_TEST_COST_${area}})
  endif()
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS unit TIMEOUT 120 COST ${cost})
endfunction()

add_library(vvt_test_support INTERFACE)
target_include_directories(vvt_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(vvt_test_support INTERFACE nlohmann_json::nlohmann_json Eigen3::Eigen)
# Paths relative to the folder of the test binaries (tests/support/test_paths.hpp resolves them),
# so that no absolute path of this clone is compiled into a test.
function(vvt_test_relative var path)
  file(RELATIVE_PATH rel "${CMAKE_CURRENT_BINARY_DIR}" "${path}")
  if(rel STREQUAL "")
    set(rel ".")
  endif()
  set(${var} "${rel}" PARENT_SCOPE)
endfunction()
vvt_test_relative(rel_reference "${VVT_REFERENCE_DIR}")
vvt_test_relative(rel_data "${VVT_TEST_DATA_DIR}")
vvt_test_relative(rel_source "${PROJECT_SOURCE_DIR}")
vvt_test_relative(rel_binary "${PROJECT_BINARY_DIR}")
vvt_test_relative(rel_vvtctl "${PROJECT_BINARY_DIR}/server/vvtctl")
vvt_test_relative(rel_server "${PROJECT_BINARY_DIR}/server/vvt-server")
vvt_test_relative(rel_agent "${PROJECT_BINARY_DIR}/agent/vvt-agent")
vvt_test_relative(rel_peer "${PROJECT_BINARY_DIR}/agent/vvt-bench-peer")
target_compile_definitions(vvt_test_support INTERFACE
  VVT_REFERENCE_DIR_REL="${rel_reference}" VVT_TEST_DATA_DIR_REL="${rel_data}"
  VVT_SOURCE_DIR_REL="${rel_source}" VVT_BINARY_DIR_REL="${rel_binary}")

# Its replacement operator new/delete must not be inlined into other tests (GCC's
# -Wmismatched-new-delete), so it stays a translation unit of its own in unity builds.
set_source_files_properties(unit/control/allocation_counter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

vvt_unit_test_area(linalg vvt_linalg)
vvt_unit_test_area(lti vvt_lti)
vvt_unit_test_area(loop vvt_loop)
vvt_unit_test_area(ident vvt_ident)
vvt_unit_test_area(control vvt_control)
vvt_unit_test_area(sim vvt_sim vvt_ident)
vvt_unit_test_area(api vvt_api)
vvt_unit_test_area(server vvt_server_lib vvt_http_client)
vvt_unit_test_area(agent vvt_agent_lib)

# The PostgreSQL backend's tests, against a private server that tests/support/postgres_server.cpp
# starts (they skip where PostgreSQL is not installed).
add_library(vvt_test_postgres STATIC support/postgres_server.cpp)
target_include_directories(vvt_test_postgres PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(vvt_test_postgres PRIVATE vvt_warnings)
vvt_unit_test_area(pg vvt_server_pg vvt_test_postgres)

# Command-line tests: run the real vvtctl binary (tests/unit/cli/*.cpp spawn it).
vvt_unit_test_area(cli vvt_api)
if(TARGET test_cli)
  add_dependencies(test_cli vvtctl)
  target_compile_definitions(test_cli PRIVATE VVTCTL_PATH_REL="${rel_vvtctl}")
endif()

if(VVT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE vvt_core vvt_api benchmark::benchmark vvt_warnings
                                          vvt_test_support)
  endforeach()
endif()

# Integration tests: the real vvt-server (and vvtctl) processes on loopback with a real database file.
file(GLOB integration_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cpp)
if(integration_sources)
  find_package(SQLite3 REQUIRED)
  add_executable(test_integration ${integration_sources})
  # vvt_test_postgres: the tests that run a server on PostgreSQL (test_database.hpp).
  target_link_libraries(test_integration PRIVATE vvt_http_client vvt_api SQLite::SQLite3 GTest::gtest
                                                 GTest::gtest_main vvt_warnings vvt_test_support
                                                 vvt_test_postgres)
  vvt_unity(test_integration)
  add_dependencies(test_integration vvt-server vvtctl vvt-agent vvt-bench-peer)
  target_compile_definitions(test_integration PRIVATE VVT_SERVER_PATH_REL="${rel_server}"
                                                      VVTCTL_PATH_REL="${rel_vvtctl}"
                                                      VVT_AGENT_PATH_REL="${rel_agent}"
                                                      VVT_BENCH_PEER_PATH_REL="${rel_peer}")
  gtest_discover_tests(test_integration DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS integration TIMEOUT 300 COST 50)
endif()

# Fuzz targets of the decoders and parsers (tests/fuzz/, label fuzz).
add_subdirectory(fuzz)

# Generator of the bundled example experiment (tests/data/example-prbs-1500rpm.csv).
add_executable(make_example_csv tools/make_example_csv.cpp)
target_link_libraries(make_example_csv PRIVATE vvt_ident vvt_api vvt_warnings)
# Generator of the fuzz targets' seed corpus (tests/fuzz/corpus/) from real encoded messages.
add_executable(make_fuzz_corpus tools/make_fuzz_corpus.cpp)
target_link_libraries(make_fuzz_corpus PRIVATE vvt_api vvt_sim vvt_warnings)

vvt_pch(test_linalg HEADERS <gtest/gtest.h> <Eigen/Dense> <nlohmann/json.hpp> <string> <vector>
        REUSERS test_lti test_ident test_control test_sim test_api test_cli test_server
                test_integration test_agent test_pg)
