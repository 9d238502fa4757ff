# Unity (jumbo) builds for the CI and release presets: a target's .cpp files are compiled in
# batches of VVT_UNITY_BATCH, each batch one translation unit that #includes its sources. Eigen's
# kernels and GoogleTest's machinery are then instantiated and optimised once per batch instead of
# once per file, which saves about a third of the compile time (measured on the test_lti batch: 192 s of CPU for
# the six files alone, 125 s as one batch).
#
# CMake's own UNITY_BUILD writes absolute paths into the batch files, so a clone in another folder
# never hits the compiler cache; these batch files name their sources relative to the source root
# (found through -I${PROJECT_SOURCE_DIR}, which ccache's base_dir makes relative in turn).
#
# A source file with the SKIP_UNITY_BUILD_INCLUSION property stays a translation unit of its own.
option(VVT_UNITY "Compile each target's sources in batches (unity build)" OFF)
set(VVT_UNITY_BATCH 8 CACHE STRING "Source files per unity batch")

function(vvt_unity target)
  if(NOT VVT_UNITY)
    return()
  endif()
  get_target_property(sources ${target} SOURCES)
  get_target_property(source_dir ${target} SOURCE_DIR)
  set(batched "")
  set(kept "")
  foreach(src IN LISTS sources)
    get_filename_component(abs "${src}" ABSOLUTE BASE_DIR "${source_dir}")
    get_source_file_property(skip "${abs}" SKIP_UNITY_BUILD_INCLUSION)
    file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${abs}")
    if(abs MATCHES "\\.cpp$" AND NOT skip AND NOT rel MATCHES "^\\.\\.")
      list(APPEND batched "${rel}")
    else()
      list(APPEND kept "${src}")
    endif()
  endforeach()
  list(LENGTH batched count)
  if(count LESS 2)
    return()
  endif()
  list(SORT batched)
  set(unity_sources "")
  set(index 0)
  set(text "")
  set(in_batch 0)
  foreach(rel IN LISTS batched)
    string(APPEND text "#include \"${rel}\"\n")
    math(EXPR in_batch "${in_batch} + 1")
    if(in_batch EQUAL VVT_UNITY_BATCH)
      set(file "${CMAKE_CURRENT_BINARY_DIR}/unity/${target}_${index}.cpp")
      file(CONFIGURE OUTPUT "${file}" CONTENT "${text}")
      list(APPEND unity_sources "${file}")
      math(EXPR index "${index} + 1")
      set(text "")
      set(in_batch 0)
    endif()
  endforeach()
  if(in_batch GREATER 0)
    set(file "${CMAKE_CURRENT_BINARY_DIR}/unity/${target}_${index}.cpp")
    file(CONFIGURE OUTPUT "${file}" CONTENT "${text}")
    list(APPEND unity_sources "${file}")
  endif()
  list(APPEND kept ${unity_sources})
  set_target_properties(${target} PROPERTIES SOURCES "${kept}")
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}")
endfunction()

# Precompiled headers: the third-party headers that most translation units parse (Eigen,
# nlohmann-json, GoogleTest). One PCH per family of targets compiled with the same flags, reused by
# the others of the family (REUSE_FROM): the core libraries (position-independent code), the
# api/server/vvtctl code, and the test binaries.
option(VVT_PCH "Precompile the common third-party headers" OFF)

function(vvt_pch owner)
  if(NOT VVT_PCH)
    return()
  endif()
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "HEADERS;REUSERS")
  target_precompile_headers(${owner} PRIVATE ${arg_HEADERS})
  foreach(target IN LISTS arg_REUSERS)
    if(TARGET ${target})
      target_precompile_headers(${target} REUSE_FROM ${owner})
    endif()
  endforeach()
endfunction()
