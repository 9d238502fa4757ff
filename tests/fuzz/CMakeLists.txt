# Fuzz targets: each <name>_fuzzer.cpp defines LLVMFuzzerTestOneInput. With clang they link
# libFuzzer (-fsanitize=fuzzer; tests/fuzz/run.sh builds them with the libraries instrumented, see
# VVT_LIBFUZZER, and fuzzes each for a while). With GCC they link standalone_main.cpp, which
# replays the seed corpus (corpus/<name>/) plus a fixed number of seeded mutations. Either way
# ctest runs them (label fuzz), under ASan + UBSan in the asan preset.
set(VVT_FUZZ_MUTATIONS 20000 CACHE STRING "Seeded mutations per fuzz target in ctest")

set(vvt_fuzz_libs_agent_message vvt_api)
set(vvt_fuzz_libs_udp_frame vvt_api)
set(vvt_fuzz_libs_experiment_csv vvt_api)
set(vvt_fuzz_libs_json_body vvt_server_lib)
set(vvt_fuzz_libs_http_request vvt_server_lib)

foreach(name agent_message udp_frame experiment_csv json_body http_request)
  set(target fuzz_${name})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzzer.cpp)
  target_link_libraries(${target} PRIVATE ${vvt_fuzz_libs_${name}} vvt_warnings)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    # New inputs go to the build tree; the checked-in corpus is only read.
    set(found ${CMAKE_CURRENT_BINARY_DIR}/found/${name})
    file(MAKE_DIRECTORY ${found})
    add_test(NAME ${target} COMMAND ${target} -runs=${VVT_FUZZ_MUTATIONS} -seed=1 ${found}
                                    ${corpus})
  else()
    target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/standalone_main.cpp)
    add_test(NAME ${target} COMMAND ${target} --mutations ${VVT_FUZZ_MUTATIONS} --seed 1 ${corpus})
  endif()
  set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT 300 WORKING_DIRECTORY
                                            ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
