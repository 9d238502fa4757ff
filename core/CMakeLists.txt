# vvt_core: pure numerics and models. Eigen in, Eigen out: no I/O, threads, JSON or clocks.
# One static library per area so that work on one area never breaks the build of another;
# vvt_core links them all.

function(vvt_core_area name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)  # an area that has no code yet still yields a (empty) library
    set(sources ${CMAKE_CURRENT_BINARY_DIR}/empty_${name}.cpp)
    file(WRITE ${sources} "// no sources yet\n")
  endif()
  add_library(vvt_${name} STATIC ${sources})
  target_include_directories(vvt_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(vvt_${name} PUBLIC Eigen3::Eigen PRIVATE vvt_warnings)
  set_target_properties(vvt_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  vvt_unity(vvt_${name})
endfunction()

vvt_core_area(linalg)
vvt_core_area(lti)
vvt_core_area(loop)
vvt_core_area(ident)
vvt_core_area(control)
vvt_core_area(sim)

target_link_libraries(vvt_lti PUBLIC vvt_linalg)
target_link_libraries(vvt_loop PUBLIC vvt_lti)
target_link_libraries(vvt_ident PUBLIC vvt_lti vvt_loop)
target_link_libraries(vvt_control PUBLIC vvt_lti vvt_loop)
target_link_libraries(vvt_sim PUBLIC vvt_lti vvt_loop vvt_control vvt_ident)

add_library(vvt_core INTERFACE)
target_link_libraries(vvt_core INTERFACE vvt_linalg vvt_lti vvt_loop vvt_ident vvt_control vvt_sim)

vvt_pch(vvt_linalg HEADERS <Eigen/Dense> <string> <vector>
        REUSERS vvt_lti vvt_loop vvt_ident vvt_control vvt_sim)
