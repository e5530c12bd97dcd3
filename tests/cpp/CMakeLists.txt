# A C++-only consumer of the installed multicontact package (headers, static library,
# CMake config): builds the zero-allocation test against it. Driven by tests/test_cpp_core.py.
cmake_minimum_required(VERSION 3.18)
project(multicontact_cpp_tests LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_FIND_PACKAGE_PREFER_CONFIG ON)
find_package(multicontact REQUIRED)
add_executable(test_no_alloc test_no_alloc.cpp)
target_link_libraries(test_no_alloc PRIVATE multicontact::multicontact)
target_include_directories(test_no_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../bench)
target_compile_definitions(test_no_alloc PRIVATE MULTICONTACT_MODELS_DIR="${MODELS_DIR}")

# the README's C++ example
add_executable(cpp_quickstart ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/cpp_quickstart.cpp)
target_link_libraries(cpp_quickstart PRIVATE multicontact::multicontact)
