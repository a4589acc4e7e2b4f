find_package(GTest CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)   # SHA-256 of decoded voxels, to compare with the corpus MANIFESTs
include(GoogleTest)

# The corpus is optional: tests that need it skip with a message when it is missing.
set(VOLIO_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus" CACHE PATH "shared test corpus")
get_filename_component(VOLIO_CORPUS_DIR "${VOLIO_CORPUS_DIR}" ABSOLUTE)

add_library(volio_test_support STATIC support/test_support.cpp)
target_include_directories(volio_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(volio_test_support PUBLIC volio_internal GTest::gtest OpenSSL::Crypto
                      PRIVATE volio_warnings)
target_compile_definitions(volio_test_support PUBLIC
  VOLIO_CORPUS_DIR="${VOLIO_CORPUS_DIR}"
  VOLIO_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  VOLIO_CLI="$<TARGET_FILE:volio-cli>")

# Library tests: one binary over every suite folder.
file(GLOB VOLIO_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/roundtrip/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/hostile/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/conformance/*.cpp)
# The renderer's suites are numerics over volumes the tests make themselves;
# the sanitizer pass of ./test.sh leaves them out (they were most of its time).
option(VOLIO_BUILD_RENDER_TESTS "Build the renderer's suites (tests/unit/render_*)" ON)
if(NOT VOLIO_BUILD_RENDER_TESTS)
  list(FILTER VOLIO_TEST_SOURCES EXCLUDE REGEX "/unit/render_[^/]*\\.cpp$")
endif()
add_executable(volio_tests ${VOLIO_TEST_SOURCES})
target_link_libraries(volio_tests PRIVATE volio_test_support GTest::gtest_main volio_warnings volio_render_internal
                      volio_render_server)
# The MPI server's tests (remote_mpi_test.cpp) run it under mpiexec.
if(TARGET volio-render-server)
  add_dependencies(volio_tests volio-render-server)
  target_compile_definitions(volio_tests PRIVATE VOLIO_RENDER_SERVER="$<TARGET_FILE:volio-render-server>"
                             VOLIO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(volio_tests volio_plugins)  # DICOM, TIFF and image stacks are read through plugins
target_include_directories(volio_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/oiio)
# The OME-XML parser is tested on its own too (it is in the TIFF plugin, and
# needs nothing of libtiff's).
target_sources(volio_tests PRIVATE ${PROJECT_SOURCE_DIR}/libvolio/src/formats/tiff/tiff_ome.cpp)
# The DICOM tests write their own series with DCMTK.
find_package(DCMTK CONFIG REQUIRED)
target_link_libraries(volio_tests PRIVATE DCMTK::dcmdata)
gtest_discover_tests(volio_tests DISCOVERY_MODE PRE_TEST)

# The texture modes and the GL warp (tests/gl): their own binary, small enough
# for the sanitizer pass too. Without the GL plugin its tests skip.
file(GLOB VOLIO_GL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl/*.cpp)
add_executable(volio_gl_tests ${VOLIO_GL_TEST_SOURCES})
target_link_libraries(volio_gl_tests PRIVATE volio_test_support GTest::gtest_main volio_warnings volio_render_internal)
add_dependencies(volio_gl_tests volio_plugins)
if(VOLIO_HAVE_GL_PLUGIN)
  target_compile_definitions(volio_gl_tests PRIVATE VOLIO_HAVE_GL_PLUGIN=1)
endif()
gtest_discover_tests(volio_gl_tests DISCOVERY_MODE PRE_TEST)

# Command-line tests: run the built `volio` binary and check output and exit codes.
file(GLOB VOLIO_CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
option(VOLIO_BUILD_CLI_TESTS "Build the command-line tests (tests/cli)" ON)
if(VOLIO_CLI_TEST_SOURCES AND VOLIO_BUILD_CLI_TESTS)
  add_executable(volio_cli_tests ${VOLIO_CLI_TEST_SOURCES})
  add_dependencies(volio_cli_tests volio-cli)
  target_link_libraries(volio_cli_tests PRIVATE volio_test_support GTest::gtest_main volio_warnings)
  # PNG is read back with libpng, and png_write.cpp (the CLI's encoder) is
  # tested directly; TIFF/EXR through the CLI's OIIO plugin (dlopen).
  find_package(PNG REQUIRED)
  target_sources(volio_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/converters/png_write.cpp)
  target_include_directories(volio_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/converters)
  target_link_libraries(volio_cli_tests PRIVATE PNG::PNG)
  target_compile_definitions(volio_cli_tests PRIVATE VOLIO_DESKTOP_DIR="${PROJECT_SOURCE_DIR}/converters/desktop")
  add_dependencies(volio_cli_tests volio_plugins)
  target_link_libraries(volio_cli_tests PRIVATE ${CMAKE_DL_LIBS})
  target_compile_definitions(volio_cli_tests PRIVATE VOLIO_OIIO_PLUGIN_PATH="$<TARGET_FILE:volio-oiio>"
    VOLIO_PLUGIN_BUILD_DIR="$<TARGET_FILE_DIR:volio-tiff>" VOLIO_PLUGIN_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
    VOLIO_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/volio")
  if(VOLIO_HAVE_GL_PLUGIN)
    target_compile_definitions(volio_cli_tests PRIVATE VOLIO_HAVE_GL_PLUGIN=1)
  endif()
  gtest_discover_tests(volio_cli_tests DISCOVERY_MODE PRE_TEST)
endif()

# The installed package (CMake config + pkg-config) works for a consumer project.
# (Not in the sanitizer build: the consumer is built without the sanitizer runtime.)
if(NOT VOLIO_SANITIZE)
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES RUN_SERIAL ON)
endif()

# ./run.sh then ./test.sh in one tree configures the whole suite (issue 14).
if(NOT VOLIO_SANITIZE)
  add_test(NAME setup_run_then_test_configures_all
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/setup/reconfigure_test.sh
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/reconfigure-work)
  set_tests_properties(setup_run_then_test_configures_all PROPERTIES TIMEOUT 300)
endif()

# The fuzz target replayed over its seed corpus and samples/ (any compiler).
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay.cmake)
