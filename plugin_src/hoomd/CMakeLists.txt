# hoomd.confsusp: a HOOMD-blue external component built against an installed HOOMD-blue
# (4.0 or later, found through its CMake package). It installs next to HOOMD-blue as the Python
# package hoomd.confsusp. The physics is the header-only core in ../core.
cmake_minimum_required(VERSION 3.15...3.30)
project(confsusp LANGUAGES C CXX)

# HOOMD-blue's package version file accepts only its own major version, so a versioned
# find_package(HOOMD 4.0) would refuse 5.x and later: find any version, then check it.
set(CONFSUSP_HOOMD_MINIMUM 4.0)
set(CONFSUSP_HOOMD_TESTED 4.8.2) # newest release the component has been tested against
find_package(HOOMD REQUIRED)
if(HOOMD_VERSION VERSION_LESS CONFSUSP_HOOMD_MINIMUM)
  message(FATAL_ERROR "hoomd.confsusp needs HOOMD-blue ${CONFSUSP_HOOMD_MINIMUM} or later; "
                      "found ${HOOMD_VERSION} (${HOOMD_DIR}). Install a newer HOOMD-blue "
                      "(conda-forge) or point CMAKE_PREFIX_PATH at one.")
endif()
if(HOOMD_VERSION VERSION_GREATER CONFSUSP_HOOMD_TESTED)
  message(WARNING "HOOMD-blue ${HOOMD_VERSION} is newer than the newest release "
                  "hoomd.confsusp was tested against (${CONFSUSP_HOOMD_TESTED}); run its "
                  "tests (python -m pytest --pyargs hoomd.confsusp) before trusting results.")
endif()
message(STATUS "Found HOOMD ${HOOMD_VERSION}: ${HOOMD_INSTALL_PREFIX}/${PYTHON_SITE_INSTALL_DIR}")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Install into the HOOMD-blue package unless told otherwise.
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX "${HOOMD_INSTALL_PREFIX}" CACHE PATH "Installation prefix" FORCE)
endif()

set(CONFSUSP_CORE_PARENT "${CMAKE_CURRENT_SOURCE_DIR}/.." CACHE PATH
    "Directory that contains the physics core (core/pair_physics.hpp)")
if(NOT EXISTS "${CONFSUSP_CORE_PARENT}/core/pair_physics.hpp")
  message(FATAL_ERROR "physics core not found under ${CONFSUSP_CORE_PARENT}/core")
endif()

set(COMPONENT_NAME confsusp)

set(_confsusp_sources
    module.cc
    PairForces.cc
    HeyesMelroseUpdater.cc
    OscillatoryWall.cc
    LeesEdwards.cc
    ImplicitSqueeze.cc)

hoomd_add_module(_${COMPONENT_NAME} SHARED ${_confsusp_sources} NO_EXTRAS)
add_library(HOOMD::_${COMPONENT_NAME} ALIAS _${COMPONENT_NAME})
target_include_directories(_${COMPONENT_NAME} PRIVATE "${CONFSUSP_CORE_PARENT}"
                                                      "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(_${COMPONENT_NAME} PUBLIC HOOMD::_hoomd HOOMD::_md)
if(ENABLE_MPI)
  target_link_libraries(_${COMPONENT_NAME} PUBLIC MPI::MPI_CXX)
endif()

if(APPLE)
  set_target_properties(_${COMPONENT_NAME} PROPERTIES INSTALL_RPATH "@loader_path/..;@loader_path/../md;@loader_path")
else()
  set_target_properties(_${COMPONENT_NAME} PROPERTIES INSTALL_RPATH "\$ORIGIN/..;\$ORIGIN/../md;\$ORIGIN")
endif()

install(TARGETS _${COMPONENT_NAME}
        LIBRARY DESTINATION ${PYTHON_SITE_INSTALL_DIR}/${COMPONENT_NAME})

set(files __init__.py force.py update.py methods.py)
install(FILES ${files} DESTINATION ${PYTHON_SITE_INSTALL_DIR}/${COMPONENT_NAME})
copy_files_to_build("${files}" "${COMPONENT_NAME}" "*.py")

add_subdirectory(pytest)
