cmake_minimum_required(VERSION 3.25)
project(fpsflow VERSION 0.1.0 LANGUAGES CXX)

# Release by default: this is a numerical engine and every number we report is from an optimised build.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FPS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FPS_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Off by default: results must not depend on which machine built the binary.
option(FPS_NATIVE "Compile with -march=native" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-copy)
if(FPS_NATIVE)
  add_compile_options(-march=native)
endif()
# No -ffast-math: IEEE semantics keep serial and parallel runs bit-identical. No contraction of a*b+c
# into fused multiply-adds either: the vectorised kernels (engine/environment/airy_kernels.h) are
# compiled for several instruction sets, some with FMA instructions, and must give the same bits.
add_compile_options(-ffp-contract=off)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

configure_file(engine/core/version.h.in ${CMAKE_BINARY_DIR}/generated/fps/version.h @ONLY)

# --- fps_engine: numerics and physics; never TBB -------------------------------------------------
file(GLOB_RECURSE FPS_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/*.cc)
add_library(fps_engine STATIC ${FPS_ENGINE_SOURCES})
# The truss kernel's square roots (engine/line/truss_element.cc, SqrtLanes) as the vector sqrt of
# each instruction set it is compiled for: without errno semantics GCC vectorises std::sqrt instead
# of calling libm per lane (no function attribute or pragma turns errno off in GCC 12). sqrt is
# correctly rounded in every width: the same bits. Nothing in that file reads errno.
set_source_files_properties(${CMAKE_SOURCE_DIR}/engine/line/truss_element.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_include_directories(fps_engine PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated
                                             ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(fps_engine PUBLIC Eigen3::Eigen yaml-cpp ${CHOLMOD_LIBRARY}
                                        ${SUITESPARSECONFIG_LIBRARY})

# --- fps_tasks: the oneTBB runtime and the CLI's commands --------------------------------------
file(GLOB_RECURSE FPS_TASKS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tasks/*.cc)
list(FILTER FPS_TASKS_SOURCES EXCLUDE REGEX ".*/tasks/cli/main\\.cc$")
add_library(fps_tasks STATIC ${FPS_TASKS_SOURCES})
target_link_libraries(fps_tasks PUBLIC fps_engine TBB::tbb)

# --- optional MPI: `mpirun -np K fpsflow ensemble|batch` (tasks/mpi); without it all still builds ---
option(FPS_WITH_MPI "Use MPI for ensembles and batches when it is found" ON)
if(FPS_WITH_MPI)
  # FindMPI's C component needs the C language; only MPI's C API is used (from C++).
  include(CheckLanguage)
  check_language(C)
  if(CMAKE_C_COMPILER)
    enable_language(C)
    find_package(MPI COMPONENTS C QUIET)
  endif()
endif()
if(MPI_C_FOUND)
  message(STATUS "fpsflow: MPI found (${MPI_C_LIBRARIES}); mpiexec: ${MPIEXEC_EXECUTABLE}")
  target_compile_definitions(fps_tasks PUBLIC FPS_HAVE_MPI)
  target_link_libraries(fps_tasks PUBLIC MPI::MPI_C)
else()
  message(STATUS "fpsflow: building without MPI (ensembles and batches run in one process)")
endif()

add_executable(fpsflow tasks/cli/main.cc)
target_link_libraries(fpsflow PRIVATE fps_tasks)

# --- tests: one executable per *_test.cc, discovered by CTest ----------------------------------
if(FPS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB FPS_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/support/*.cc)
  add_library(fps_test_support STATIC ${FPS_TEST_SUPPORT} ${CMAKE_SOURCE_DIR}/tests/support/empty.cc)
  target_link_libraries(fps_test_support PUBLIC fps_tasks GTest::gtest)
  file(GLOB_RECURSE FPS_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cc)
  foreach(src ${FPS_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE fps_test_support GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE FPS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               FPS_CLI_PATH="$<TARGET_FILE:fpsflow>")
    add_dependencies(${name} fpsflow)
    # Tests that compare a simulated schedule with measured step times need the machine to
    # themselves: run them one at a time, never beside another test (ctest -j2).
    if(name MATCHES "^(schedule_sim|partitioned_runner|task_recorder)_test$")
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endif()

# --- ThreadSanitizer checks of the lock-free runtimes (off by default: a build of their own) ------
option(FPS_TSAN_CHECKS "Build and register the ThreadSanitizer checks in tests/tsan" OFF)
if(FPS_TSAN_CHECKS AND FPS_BUILD_TESTS)
  add_executable(wavefront_lanes_tsan tests/tsan/wavefront_lanes_tsan.cc tasks/graph/wavefront_lanes.cc
                                      tasks/graph/help_first_phase.cc engine/core/error.cc)
  target_include_directories(wavefront_lanes_tsan PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_options(wavefront_lanes_tsan PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(wavefront_lanes_tsan PRIVATE -fsanitize=thread)
  add_test(NAME WavefrontLanesTsan COMMAND wavefront_lanes_tsan)
  set_tests_properties(WavefrontLanesTsan PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1 exitcode=66")
endif()

# --- benchmarks ---------------------------------------------------------------------------------
if(FPS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB FPS_BENCHES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*_bench.cc)
  if(FPS_BENCHES)
    add_executable(fps_bench ${FPS_BENCHES})
    target_link_libraries(fps_bench PRIVATE fps_tasks benchmark::benchmark benchmark::benchmark_main)
  endif()
endif()
