cmake_minimum_required(VERSION 3.25)
project(bblib VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BBLIB_WERROR "Treat warnings as errors" OFF)
option(BBLIB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BBLIB_TSAN "Build with ThreadSanitizer" OFF)

# Warnings for the project's own code (STYLE.md), as one interface target.
add_library(bblib_warnings INTERFACE)
target_compile_options(bblib_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${BBLIB_WERROR}>:-Werror>)

if(BBLIB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(BBLIB_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(BBLIB_SANITIZE OR BBLIB_TSAN)
  # The scan's ifunc clones (query/scan.cc) resolve before the sanitizer runtime starts and
  # crash it: sanitized builds use the baseline kernels.
  add_compile_definitions(BBLIB_NO_CLONES)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
find_package(Eigen3 3.4 QUIET NO_MODULE)

include(CTest)

# Components, linked only along the arrows of docs/architecture.md.
foreach(component core storage protocol query graph report server clients/cpp clients/cli bench evolution sim_runner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
