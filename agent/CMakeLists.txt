# vvt-agent: the bench agent (control loop thread, drivers, WebSocket link). Depends on core and
# api, never on server.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
file(GLOB vvt_agent_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(vvt_agent_lib STATIC ${vvt_agent_sources})
target_include_directories(vvt_agent_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vvt_agent_lib PUBLIC vvt_core vvt_api Boost::headers Boost::system
                                           Threads::Threads PRIVATE vvt_warnings)
if(VVT_FAULT_INJECTION)
  target_compile_definitions(vvt_agent_lib PRIVATE VVT_FAULT_INJECTION)
endif()
vvt_unity(vvt_agent_lib)

add_executable(vvt-agent ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(vvt-agent PRIVATE vvt_agent_lib vvt_warnings)

# The simulated phaser as a UDP real-time target, to test the udp driver end to end.
add_executable(vvt-bench-peer ${CMAKE_CURRENT_SOURCE_DIR}/peer/main.cpp)
target_link_libraries(vvt-bench-peer PRIVATE vvt_core vvt_api vvt_warnings)
