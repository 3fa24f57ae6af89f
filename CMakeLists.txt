cmake_minimum_required(VERSION 3.20)
# C is enabled because idlc emits C sources for the wire types.
project(mader_dds VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MADER_BUILD_TESTS "Build the tests" ON)

include(GNUInstallDirs)

add_compile_options(-Wall -Wextra)

# Sanitizer builds (launcher/mader tsan): MADER_SANITIZE=thread or address.
set(MADER_SANITIZE "" CACHE STRING "Build with -fsanitize=<value> (thread, address or empty)")
if(MADER_SANITIZE)
  add_compile_options(-fsanitize=${MADER_SANITIZE} -g -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${MADER_SANITIZE})
endif()

# --- dependencies (all from Debian packages; nothing is downloaded) ---------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(NOT NLopt_DIR AND EXISTS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx)
  set(NLopt_DIR /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx)
endif()
find_package(NLopt CONFIG REQUIRED)
if(NOT TARGET NLopt::nlopt_cxx)
  message(FATAL_ERROR "NLopt C++ build not found (install libnlopt-cxx-dev; "
                      "set NLopt_DIR to its cmake/nlopt_cxx folder)")
endif()
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
add_library(GLPK::glpk UNKNOWN IMPORTED)
set_target_properties(GLPK::glpk PROPERTIES IMPORTED_LOCATION "${GLPK_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${GLPK_INCLUDE_DIR}")
find_package(Qhull CONFIG REQUIRED)
find_package(octomap CONFIG REQUIRED)
find_package(CycloneDDS CONFIG REQUIRED)  # used by the runtime (broker-free/)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(cli)
add_subdirectory(broker-free)
add_subdirectory(agent)
add_subdirectory(obstacles)
add_subdirectory(scenario)
add_subdirectory(monitor)

# The benchmark and its problem generator (the planner property tests use the generator).
add_subdirectory(bench)

# --- the installed package -------------------------------------------------------------------
# `cmake --install build --prefix P`, then find_package(mader_dds) with P on CMAKE_PREFIX_PATH
# gives mader::core, mader::sim, mader::planner and mader::dds (tests/consumer/ is a project that does so).
include(CMakePackageConfigHelpers)
set(MADER_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mader_dds)
get_filename_component(GLPK_LIBRARY_DIR "${GLPK_LIBRARY}" DIRECTORY)
install(EXPORT mader_ddsTargets NAMESPACE mader:: DESTINATION ${MADER_CMAKE_DIR})
configure_package_config_file(cmake/mader_ddsConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/mader_ddsConfig.cmake
                              INSTALL_DESTINATION ${MADER_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mader_ddsConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mader_ddsConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/mader_ddsConfigVersion.cmake
        DESTINATION ${MADER_CMAKE_DIR})

if(MADER_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
