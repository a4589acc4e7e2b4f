file(GLOB VOLIO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(volio-cli ${VOLIO_CLI_SOURCES})
set_target_properties(volio-cli PROPERTIES OUTPUT_NAME volio)
target_link_libraries(volio-cli PRIVATE volio volio_render ${CMAKE_DL_LIBS} volio_warnings)
install(TARGETS volio-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_compile_definitions(volio-cli PRIVATE VOLIO_VERSION="${PROJECT_VERSION}"
                           VOLIO_PLUGIN_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
# Start-up time is most of `volio info`: linking the C++ runtime statically
# saves the dynamic loader about a millisecond per run (bench/RESULTS.md).
if(NOT VOLIO_SANITIZE)
  target_link_options(volio-cli PRIVATE -static-libstdc++ -static-libgcc)
endif()

# PNG, TIFF and EXR output (thumb, render) through OpenImageIO, in a plugin the
# CLI loads only when it writes an image (OIIO brings ~260 shared libraries).
# OIIO's CMake config is broken on Debian 12 (shared/reference/toolchain.md);
# pkg-config works. GLOBAL: bench/render_bench draws its plot with it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
add_library(volio-oiio MODULE oiio/oiio_writer.cpp)
set_target_properties(volio-oiio PROPERTIES PREFIX "lib" OUTPUT_NAME volio-oiio
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(volio-oiio PRIVATE PkgConfig::OIIO volio_warnings)
add_dependencies(volio-cli volio-oiio)
install(TARGETS volio-oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/volio)
