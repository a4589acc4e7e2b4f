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

# The format plugins (libvolio/src/io/plugin.h): DICOM and TIFF, built from
# libvolio/src/formats/{dicom,tiff}. Each links the static library for the
# parts of volio it uses, kept private (--exclude-libs), and exports only its
# factories and build id (plugin_entry.h).
function(volio_format_plugin name)
  add_library(volio-${name} MODULE ${ARGN})
  set_target_properties(volio-${name} PROPERTIES PREFIX "lib" OUTPUT_NAME volio-${name}
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/volio
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(volio-${name} PRIVATE ${PROJECT_SOURCE_DIR}/libvolio/src)
  target_compile_definitions(volio-${name} PRIVATE VOLIO_PLUGIN_BUILD_ID="${VOLIO_PLUGIN_BUILD_ID}")
  target_link_libraries(volio-${name} PRIVATE volio volio_warnings)
  target_link_options(volio-${name} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  install(TARGETS volio-${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/volio)
endfunction()

# DICOM: DCMTK (RLE, JPEG, JPEG-LS decoders) and OpenJPEG for JPEG 2000.
find_package(DCMTK CONFIG REQUIRED)
# (OpenJPEG by path: Debian's OpenJPEG CMake configs name files that are not installed.)
find_path(VOLIO_OPENJPEG_INCLUDE_DIR openjpeg.h PATH_SUFFIXES openjpeg-2.5 REQUIRED)
find_library(VOLIO_OPENJPEG_LIBRARY openjp2 REQUIRED)
# DCMTK's data dictionary compiled in (dicom_dictionary/make_dictionary.cpp says why).
add_executable(volio_make_dicom_dictionary dicom_dictionary/make_dictionary.cpp)
target_link_libraries(volio_make_dicom_dictionary PRIVATE DCMTK::dcmdata)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/dicom_dictionary/dicom_dictionary.inc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/dicom_dictionary
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
          $<TARGET_FILE:volio_make_dicom_dictionary> ${CMAKE_CURRENT_BINARY_DIR}/dicom_dictionary/dicom_dictionary.inc
  DEPENDS volio_make_dicom_dictionary
  COMMENT "DCMTK's data dictionary as a C++ table")
add_custom_target(volio_dicom_dictionary DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/dicom_dictionary/dicom_dictionary.inc)
volio_format_plugin(dicom ${VOLIO_DICOM_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/dicom_dictionary/dicom_dictionary.inc)
target_include_directories(volio-dicom PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/dicom_dictionary)
add_dependencies(volio-dicom volio_dicom_dictionary)
target_include_directories(volio-dicom SYSTEM PRIVATE ${VOLIO_OPENJPEG_INCLUDE_DIR})
target_link_libraries(volio-dicom PRIVATE DCMTK::dcmdata DCMTK::dcmimgle DCMTK::dcmimage DCMTK::dcmjpeg
                      DCMTK::dcmjpls ${VOLIO_OPENJPEG_LIBRARY} ZLIB::ZLIB)

find_package(TIFF REQUIRED)
# libdeflate deflates the writer's strips (libtiff links it too on Debian).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET GLOBAL libdeflate)
volio_format_plugin(tiff ${VOLIO_TIFF_SOURCES})
target_link_libraries(volio-tiff PRIVATE TIFF::TIFF PkgConfig::LIBDEFLATE)

# Programs that read or write through the plugins depend on this target, so
# that the build tree has them before the programs run.
add_custom_target(volio_plugins)
add_dependencies(volio_plugins volio-oiio volio-dicom volio-tiff)
