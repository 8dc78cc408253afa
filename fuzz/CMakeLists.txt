# libFuzzer targets, one per reader of outside bytes: fuzz_<name>.cpp here, its seed corpus in
# corpus/<name>/. A new target is one more fuzz_<name>.cpp and a corpus/<name>/ folder: nothing to list.
# Built in its own tree with clang and the library instrumented (Makefile `fuzz`, scripts/fuzz.sh).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TIDEWATCH_FUZZ needs clang (configure with CXX=clang++-14; see `make fuzz`)")
endif()

file(GLOB TIDEWATCH_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(fuzz_targets)
foreach(src ${TIDEWATCH_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tidewatch)
  target_compile_options(${name} PRIVATE ${TIDEWATCH_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_dependencies(fuzz_targets ${name})
endforeach()

# Writes the seed corpora (valid files made by the project's own writers, and slightly broken copies).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE tidewatch)
target_compile_options(fuzz_make_seeds PRIVATE ${TIDEWATCH_WARNINGS})
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
