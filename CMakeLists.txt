cmake_minimum_required(VERSION 3.18)
project(multicontact VERSION 0.1.0 LANGUAGES CXX)

# multicontact: C++17 core (Eigen + Pinocchio) with optional nanobind module.
#   Python wheel:   pip install .                (scikit-build-core sets MULTICONTACT_PYTHON=ON)
#   C++ only:       cmake -S . -B build -DCMAKE_PREFIX_PATH=<cmeel.prefix> && cmake --build build
option(MULTICONTACT_PYTHON "Build the nanobind Python module" OFF)
option(MULTICONTACT_CPP_TESTS "Build the C++ tests and benchmarks" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Never a host-specific -march flag (native): the prebuilt libpinocchio's Eigen alignment must match ours.

# A compiler cache, so that a second `pip install` does not compile everything again. Each pip
# build runs in a new isolated environment, so every include path changes; sccache (a build
# requirement) strips the Python environments' folders from the paths (SCCACHE_BASEDIRS) and
# hits across them; its server, one per build environment (port from the folder's hash), stops
# 60 s after the build. Without sccache: ccache if installed (a developer's incremental builds).
find_program(SCCACHE_PROGRAM sccache)
find_program(CCACHE_PROGRAM ccache)
if(SCCACHE_PROGRAM AND NOT MULTICONTACT_NO_SCCACHE)
  find_package(Python 3.11 COMPONENTS Interpreter QUIET)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
      "import sys,os,zlib;d=[p for p in sys.path if p.endswith('site-packages') and os.path.isdir(p)];print(':'.join(d)+';'+str(20000+zlib.crc32(':'.join(d).encode())%20000))"
    OUTPUT_VARIABLE _sc OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(GET _sc 0 _sc_base)
  list(GET _sc 1 _sc_port)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CMAKE_COMMAND};-E;env;SCCACHE_BASEDIRS=${_sc_base};SCCACHE_SERVER_PORT=${_sc_port};SCCACHE_IDLE_TIMEOUT=60;${SCCACHE_PROGRAM}")
  message(STATUS "compiler cache: sccache (base dirs ${_sc_base}, port ${_sc_port})")
elseif(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Pinocchio from PyPI (libpinocchio) lives under <site-packages>/cmeel.prefix: ask the
# interpreter for every such prefix on sys.path.
find_package(Python 3.11 COMPONENTS Interpreter Development.Module QUIET)
if(Python_Interpreter_FOUND)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
      "import sys,os;print(';'.join(p+'/cmeel.prefix' for p in sys.path if os.path.isdir(p+'/cmeel.prefix')))"
    OUTPUT_VARIABLE _cmeel_prefixes OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(PREPEND CMAKE_PREFIX_PATH ${_cmeel_prefixes})
endif()
set(CMAKE_FIND_PACKAGE_PREFER_CONFIG ON)
find_package(pinocchio 4.1 REQUIRED)
find_package(Eigen3 REQUIRED)

# --- the core library -------------------------------------------------------------
# Only robot_model.cpp and robot_parsers.cpp include Pinocchio (slow to compile);
# everything else sees Eigen only.
set(MULTICONTACT_FORCE_SOURCES
  cpp/src/force_control/aob.cpp
  cpp/src/force_control/pi_force.cpp
  cpp/src/force_control/stiffness_estimator.cpp
)
add_library(multicontact STATIC
  cpp/src/robot_model.cpp
  cpp/src/robot_parsers.cpp
  cpp/src/linalg.cpp
  cpp/src/tree_factorization.cpp
  cpp/src/contacts.cpp
  cpp/src/contact_space.cpp
  cpp/src/motion_tasks.cpp
  cpp/src/null_space_motion.cpp
  cpp/src/controller.cpp
  cpp/src/control_cycle.cpp
  cpp/src/supports.cpp
  cpp/src/actuation.cpp
  cpp/src/inspection.cpp
  cpp/src/torque_limits.cpp
  cpp/src/contact_lifecycle.cpp
  cpp/src/joint_friction.cpp
  cpp/src/friction_extraction.cpp
  cpp/src/tangential_friction.cpp
  ${MULTICONTACT_FORCE_SOURCES}
)
add_library(multicontact::multicontact ALIAS multicontact)
target_include_directories(multicontact PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(multicontact
  PUBLIC Eigen3::Eigen
  PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers)
target_compile_options(multicontact PRIVATE -Wall -Wextra -Wno-unused-parameter)

# --- Python module ------------------------------------------------------------------
if(MULTICONTACT_PYTHON)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(nanobind CONFIG REQUIRED)
  # MuJoCo's C API for the simulation loop (cpp/simulation/, Python module only: the core
  # library stays free of it): the headers and the library of the mujoco-core wheel (pinned in
  # pyproject.toml; the run-time mujoco==4.0.1 depends on that very wheel) in the build environment.
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c "import mujoco, os; print(os.path.dirname(mujoco.__file__))"
    OUTPUT_VARIABLE _mujoco_dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _mujoco_rc)
  file(GLOB _mujoco_lib "${_mujoco_dir}/libmujoco.so.*")
  if(NOT _mujoco_rc EQUAL 0 OR NOT EXISTS "${_mujoco_dir}/include/mujoco/mujoco.h" OR NOT _mujoco_lib)
    message(FATAL_ERROR "the Python module needs MuJoCo's headers and library from the mujoco-core wheel "
                        "(pip install mujoco-core==4.0.1 into the build environment); looked in '${_mujoco_dir}'")
  endif()
  list(GET _mujoco_lib 0 _mujoco_lib)
  message(STATUS "MuJoCo: ${_mujoco_lib}")
  add_library(multicontact_simulation STATIC
    cpp/simulation/contact_geometry.cpp
    cpp/simulation/mujoco_errors.cpp
    cpp/simulation/plant.cpp
    cpp/simulation/sensing.cpp
    cpp/simulation/closed_loop.cpp)
  target_include_directories(multicontact_simulation PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/cpp/simulation "${_mujoco_dir}/include")
  target_link_libraries(multicontact_simulation PUBLIC multicontact "${_mujoco_lib}")
  target_compile_options(multicontact_simulation PRIVATE -Wall -Wextra -Wno-unused-parameter)

  nanobind_add_module(_core NOMINSIZE
    cpp/bindings/module.cpp
    cpp/bindings/bind_core.cpp
    cpp/bindings/bind_force_control.cpp
    cpp/bindings/bind_friction.cpp
    cpp/bindings/bind_simulation.cpp)
  target_link_libraries(_core PRIVATE multicontact multicontact_simulation)
  # libpinocchio's shared libraries sit in site-packages/cmeel.prefix/lib and libmujoco in
  # site-packages/mujoco: relative to the installed module; the build tree (developer loop)
  # points at the build env's copies.
  set(_build_rpath "")
  foreach(_p ${_cmeel_prefixes})
    list(APPEND _build_rpath "${_p}/lib" "${_p}/lib64")
  endforeach()
  list(APPEND _build_rpath "${_mujoco_dir}")
  set_target_properties(_core PROPERTIES
    INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../cmeel.prefix/lib64;$ORIGIN/../mujoco"
    BUILD_RPATH "${_build_rpath}")
  install(TARGETS _core LIBRARY DESTINATION multicontact COMPONENT python)
endif()

# --- C++ tests and benchmarks (plain executables, no Python) --------------------------
if(MULTICONTACT_CPP_TESTS)
  enable_testing()
  foreach(_t test_no_alloc)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/${_t}.cpp)
      add_executable(${_t} tests/cpp/${_t}.cpp)
      target_link_libraries(${_t} PRIVATE multicontact)
      target_include_directories(${_t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
      target_compile_definitions(${_t} PRIVATE MULTICONTACT_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/python/multicontact/models")
      add_test(NAME ${_t} COMMAND ${_t})
    endif()
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_cycle.cpp)
    add_executable(bench_cycle bench/bench_cycle.cpp)
    target_link_libraries(bench_cycle PRIVATE multicontact pinocchio::pinocchio_default)
    target_compile_definitions(bench_cycle PRIVATE MULTICONTACT_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/python/multicontact/models")
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_threads.cpp)
    find_package(Threads REQUIRED)
    add_executable(bench_threads bench/bench_threads.cpp)
    target_link_libraries(bench_threads PRIVATE multicontact Threads::Threads)
    target_compile_definitions(bench_threads PRIVATE MULTICONTACT_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/python/multicontact/models")
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_inverse.cpp)
    add_executable(bench_inverse bench/bench_inverse.cpp)
    target_link_libraries(bench_inverse PRIVATE multicontact)
    target_compile_definitions(bench_inverse PRIVATE MULTICONTACT_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/python/multicontact/models")
  endif()
endif()

# --- installed C++ package (headers, static library, CMake config) --------------------
if(NOT MULTICONTACT_PYTHON)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY cpp/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT devel)
  install(TARGETS multicontact EXPORT multicontactTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel)
  install(EXPORT multicontactTargets NAMESPACE multicontact::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/multicontact COMPONENT devel)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/multicontactConfig.cmake.in
"@PACKAGE_INIT@\ninclude(CMakeFindDependencyMacro)\nfind_dependency(Eigen3)\nfind_dependency(pinocchio)\ninclude(\"\${CMAKE_CURRENT_LIST_DIR}/multicontactTargets.cmake\")\n")
  configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/multicontactConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/multicontactConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/multicontact)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/multicontactConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/multicontactConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/multicontactConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/multicontact COMPONENT devel)
endif()
