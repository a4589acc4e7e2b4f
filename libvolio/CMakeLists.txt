find_package(TIFF REQUIRED)  # TIFF::TIFF (formats/tiff)
file(GLOB_RECURSE VOLIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(volio ${VOLIO_SOURCES})
add_library(volio::volio ALIAS volio)
target_include_directories(volio
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(BZip2 REQUIRED)  # Nrrd bzip2 encoding
target_link_libraries(volio PRIVATE ZLIB::ZLIB BZip2::BZip2 $<BUILD_INTERFACE:volio_warnings>)
target_link_libraries(volio PRIVATE TIFF::TIFF)
# OpenImageIO (image stacks) is a plugin loaded on first use (io/plugin.h).
target_link_libraries(volio PRIVATE ${CMAKE_DL_LIBS})
target_include_directories(volio PRIVATE ${PROJECT_SOURCE_DIR}/plugins/oiio)
set_source_files_properties(src/io/plugin.cpp PROPERTIES COMPILE_DEFINITIONS
  "VOLIO_PLUGIN_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\";VOLIO_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/volio\"")
# DICOM: DCMTK (RLE, JPEG, JPEG-LS decoders) and OpenJPEG for JPEG 2000.
find_package(DCMTK CONFIG REQUIRED)
# (OpenJPEG by path: Debian's OpenJPEG CMake configs name files that are not installed.)
find_path(VOLIO_OPENJPEG_INCLUDE_DIR openjpeg.h PATH_SUFFIXES openjpeg-2.5 REQUIRED)
find_library(VOLIO_OPENJPEG_LIBRARY openjp2 REQUIRED)
target_include_directories(volio SYSTEM PRIVATE ${VOLIO_OPENJPEG_INCLUDE_DIR})
target_link_libraries(volio PRIVATE DCMTK::dcmdata DCMTK::dcmimgle DCMTK::dcmimage DCMTK::dcmjpeg DCMTK::dcmjpls
                      ${VOLIO_OPENJPEG_LIBRARY})
target_compile_features(volio PUBLIC cxx_std_20)
set_target_properties(volio PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Internal headers (codecs, format internals) for tests, fuzzers and benchmarks.
add_library(volio_internal INTERFACE)
target_include_directories(volio_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(volio_internal INTERFACE volio ZLIB::ZLIB BZip2::BZip2)
target_link_libraries(volio_internal INTERFACE TIFF::TIFF)  # tests and benches write TIFF with libtiff

install(TARGETS volio EXPORT volioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/volio DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
