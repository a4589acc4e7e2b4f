cmake_minimum_required(VERSION 3.20)
project(volio VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "File-format and I/O core for volumetric data on regular grids")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOLIO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VOLIO_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(VOLIO_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(VOLIO_SANITIZE "Build everything with ASan+UBSan" OFF)

include(GNUInstallDirs)
find_package(ZLIB REQUIRED)

# Warnings as errors apply to our own targets only; dependencies come in
# through imported targets (-isystem) and never trip them.
add_library(volio_warnings INTERFACE)
target_compile_options(volio_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Werror)

if(VOLIO_SANITIZE)
  # ASan instrumentation makes GCC's flow analysis report false "maybe
  # uninitialized" and "stringop-overflow" (a memset of 2^64 - 2 bytes after
  # a vector's resize(size() - 1)) inside the standard library; keep them as
  # warnings there.
  target_compile_options(volio_warnings INTERFACE -Wno-error=maybe-uninitialized -Wno-error=stringop-overflow)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libvolio)
add_subdirectory(plugins)
add_subdirectory(render)
add_subdirectory(converters)
add_subdirectory(server)

if(VOLIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VOLIO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VOLIO_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Package: find_package(volio) -> volio::volio, and volio.pc for pkg-config.
include(CMakePackageConfigHelpers)
install(EXPORT volioTargets NAMESPACE volio:: FILE volioTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/volio)
configure_package_config_file(cmake/volioConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/volioConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/volio)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/volioConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/volioConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/volioConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/volio)
file(RELATIVE_PATH VOLIO_PC_PREFIX_REL
     "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
configure_file(cmake/volio.pc.in ${CMAKE_CURRENT_BINARY_DIR}/volio.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/volio.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
