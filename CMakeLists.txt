cmake_minimum_required(VERSION 3.18)
project(tidewatch VERSION 0.1.0 LANGUAGES CXX)

# No forced build type: the Makefile passes Release; a bare cmake gets whatever the user asks for.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TIDEWATCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TIDEWATCH_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(TIDEWATCH_WITH_PCL "Build the PCL side-by-side benchmark (needs libpcl-dev)" OFF)
option(TIDEWATCH_FUZZ "Build the libFuzzer targets of fuzz/ (clang; its own tree, see scripts/fuzz.sh)" OFF)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d ximgproc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

# Warnings as errors on the project's own targets only.
set(TIDEWATCH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Werror)
# GCC 12 with -fsanitize reports -Wmaybe-uninitialized inside libstdc++'s <regex> (a false positive).
option(TIDEWATCH_SANITIZED "The build is instrumented by sanitizers (make test-asan)" OFF)
if(TIDEWATCH_SANITIZED)
  list(APPEND TIDEWATCH_WARNINGS -Wno-maybe-uninitialized)
endif()

# ---- the library: one static library per module -------------------------------------------------
# Each module is src/tidewatch/<name>/ and declares the modules it may include. A module sees only the
# headers of what it declares (and what those declare in turn), so an undeclared include fails to
# compile; tests/core/test_module_layering.cpp also checks that every include is declared directly.
# The layering, bottom up: core; image, io; underwater, baseline, surface, tracking; eval, viz; link;
# sim (the test worlds); courses (the closed-loop benchmark); then the front ends.
set(TIDEWATCH_MODULE_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/module_include)
set(TIDEWATCH_MODULE_DEPS_FILE ${PROJECT_BINARY_DIR}/module_deps.txt)
file(WRITE ${TIDEWATCH_MODULE_DEPS_FILE} "")
set(TIDEWATCH_MODULES "")

function(tidewatch_module name)
  cmake_parse_arguments(M "" "" "DEPS;LIBS" ${ARGN})
  set(dir ${PROJECT_SOURCE_DIR}/src/tidewatch/${name})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  # The module's headers, reachable as tidewatch/<name>/... only through this include root.
  set(include_root ${TIDEWATCH_MODULE_INCLUDE_ROOT}/${name})
  file(MAKE_DIRECTORY ${include_root}/tidewatch)
  if(NOT EXISTS ${include_root}/tidewatch/${name})
    file(CREATE_LINK ${dir} ${include_root}/tidewatch/${name} SYMBOLIC)
  endif()
  add_library(tidewatch_${name} STATIC ${sources})
  target_include_directories(tidewatch_${name} PUBLIC ${include_root})
  foreach(dep ${M_DEPS})
    target_link_libraries(tidewatch_${name} PUBLIC tidewatch_${dep})
  endforeach()
  target_link_libraries(tidewatch_${name} PUBLIC ${M_LIBS})
  target_compile_options(tidewatch_${name} PRIVATE ${TIDEWATCH_WARNINGS})
  file(APPEND ${TIDEWATCH_MODULE_DEPS_FILE} "${name}: ${M_DEPS}\n")
  set(TIDEWATCH_MODULES ${TIDEWATCH_MODULES} ${name} PARENT_SCOPE)
endfunction()

tidewatch_module(core LIBS ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp Threads::Threads)
target_include_directories(tidewatch_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
tidewatch_module(image DEPS core)
tidewatch_module(io DEPS core LIBS PkgConfig::MATIO ZLIB::ZLIB)
tidewatch_module(underwater DEPS core image)
tidewatch_module(baseline DEPS core io underwater)
tidewatch_module(surface DEPS core)
tidewatch_module(tracking DEPS core surface)
tidewatch_module(eval DEPS core io surface tracking)
tidewatch_module(viz DEPS core underwater)
tidewatch_module(link DEPS core io)
tidewatch_module(sim DEPS core io link)
tidewatch_module(courses DEPS core baseline link sim underwater)

# Every module, for the front ends, the tests and the benchmarks.
add_library(tidewatch INTERFACE)
foreach(module ${TIDEWATCH_MODULES})
  target_link_libraries(tidewatch INTERFACE tidewatch_${module})
endforeach()

# ---- the CLI -----------------------------------------------------------------------------------
# The subcommands (cmd_*.cpp, each registers itself from a static initialiser) and main.cpp make the
# executable; the pieces they share (config loading, inputs, output files, interrupts) are a library the
# CLI tests link too.
file(GLOB TIDEWATCH_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/tidewatch/*.cpp)
set(TIDEWATCH_APP_COMMANDS ${TIDEWATCH_APP_SOURCES})
list(FILTER TIDEWATCH_APP_COMMANDS INCLUDE REGEX "/(cmd_[a-z_]+|main)\\.cpp$")
set(TIDEWATCH_APP_SUPPORT ${TIDEWATCH_APP_SOURCES})
list(REMOVE_ITEM TIDEWATCH_APP_SUPPORT ${TIDEWATCH_APP_COMMANDS})
add_library(tidewatch_cli_support STATIC ${TIDEWATCH_APP_SUPPORT})
target_include_directories(tidewatch_cli_support PUBLIC ${PROJECT_SOURCE_DIR}/apps/tidewatch)
target_link_libraries(tidewatch_cli_support PUBLIC tidewatch)
target_compile_options(tidewatch_cli_support PRIVATE ${TIDEWATCH_WARNINGS})
add_executable(tidewatch_cli ${TIDEWATCH_APP_COMMANDS})
set_target_properties(tidewatch_cli PROPERTIES OUTPUT_NAME tidewatch)
target_link_libraries(tidewatch_cli PRIVATE tidewatch_cli_support)
target_compile_options(tidewatch_cli PRIVATE ${TIDEWATCH_WARNINGS})

# ---- tests: one executable per source module, tests/<module>/*.cpp --------------------------------
if(TIDEWATCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB TIDEWATCH_TEST_DIRS LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/tests/*)
  foreach(dir ${TIDEWATCH_TEST_DIRS})
    if(IS_DIRECTORY ${dir})
      get_filename_component(module ${dir} NAME)
      file(GLOB module_tests CONFIGURE_DEPENDS ${dir}/*.cpp)
      if(module_tests)
        add_executable(test_${module} ${module_tests})
        target_link_libraries(test_${module} PRIVATE tidewatch GTest::gtest GTest::gtest_main)
        if(module STREQUAL "cli")
          target_link_libraries(test_${module} PRIVATE tidewatch_cli_support)
        endif()
        target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
        target_compile_options(test_${module} PRIVATE ${TIDEWATCH_WARNINGS})
        target_compile_definitions(test_${module} PRIVATE
          TIDEWATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
          TIDEWATCH_CLI_PATH="$<TARGET_FILE:tidewatch_cli>"
          TIDEWATCH_MODULE_DEPS_FILE="${TIDEWATCH_MODULE_DEPS_FILE}")
        add_dependencies(test_${module} tidewatch_cli)
        gtest_discover_tests(test_${module} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
      endif()
    endif()
  endforeach()
endif()

# ---- benchmarks --------------------------------------------------------------------------------
if(TIDEWATCH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB TIDEWATCH_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${TIDEWATCH_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE tidewatch benchmark::benchmark)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_options(${name} PRIVATE ${TIDEWATCH_WARNINGS})
  endforeach()
  # PCL side by side: only on request, the default build and CI need no PCL.
  if(TIDEWATCH_WITH_PCL)
    # pkg-config rather than PCLConfig.cmake: Debian's PCL config drags in VTK, whose targets need MPI.
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(PCL REQUIRED IMPORTED_TARGET pcl_common pcl_filters pcl_sample_consensus pcl_segmentation
                      pcl_search pcl_kdtree)
    add_executable(bench_surface_pcl ${PROJECT_SOURCE_DIR}/bench/pcl/bench_surface_pcl.cpp)
    target_include_directories(bench_surface_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(bench_surface_pcl PRIVATE tidewatch benchmark::benchmark PkgConfig::PCL)
    target_compile_options(bench_surface_pcl PRIVATE ${TIDEWATCH_WARNINGS})
  endif()
endif()

# ---- fuzz targets (libFuzzer, clang only) ------------------------------------------------------
if(TIDEWATCH_FUZZ)
  add_subdirectory(fuzz)
endif()
