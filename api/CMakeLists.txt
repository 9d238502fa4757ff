# vvt_api: the wire and file formats (DTOs, JSON mapping, CSV, protocol version).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(vvt_api STATIC ${sources})
target_include_directories(vvt_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vvt_api PUBLIC vvt_core nlohmann_json::nlohmann_json PRIVATE vvt_warnings)
vvt_unity(vvt_api)
