# vvtctl: offline jobs on files, and (later) every REST call online.
file(GLOB vvtctl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vvtctl/*.cpp)
add_executable(vvtctl ${vvtctl_sources})
target_link_libraries(vvtctl PRIVATE vvt_core vvt_api vvt_warnings)
