# OpenImageIO, in a module volio loads only when it reads or writes an image
# (plugins/oiio/oiio_plugin.h says why). It is built where the installed layout
# puts it relative to the programs (BUILD/LIBDIR/volio next to BUILD/converters,
# BUILD/tests ...), so the build tree runs as it is.
# OIIO's CMake config is broken on Debian 12 (shared/reference/toolchain.md);
# pkg-config works. GLOBAL: benchmarks draw their plots with it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
add_library(volio-oiio MODULE oiio/oiio_write.cpp oiio/oiio_read.cpp)
set_target_properties(volio-oiio PROPERTIES PREFIX "lib" OUTPUT_NAME volio-oiio
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/volio)
target_link_libraries(volio-oiio PRIVATE PkgConfig::OIIO volio_warnings)
install(TARGETS volio-oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/volio)
