cmake_minimum_required(VERSION 3.18...3.30)
project(hoomd_confsusp LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)
# std::thread (plugin_src/core/parallel.hpp): -pthread where the platform needs it
find_package(Threads REQUIRED)

# The physics core is header-only and shared with the HOOMD-blue component.
add_library(confsusp_core INTERFACE)
target_include_directories(confsusp_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/plugin_src)

nanobind_add_module(_core NB_STATIC
  plugin_src/embedded/module.cpp
  plugin_src/embedded/brownian_bindings.cpp
  plugin_src/embedded/dynamics_bindings.cpp
  plugin_src/embedded/stokesian_bindings.cpp)
target_link_libraries(_core PRIVATE confsusp_core Threads::Threads)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_core PRIVATE -O3 -Wall -Wextra)
endif()
install(TARGETS _core LIBRARY DESTINATION hoomd_confsusp)
