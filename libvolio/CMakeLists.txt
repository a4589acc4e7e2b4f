file(GLOB_RECURSE VOLIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# DICOM and TIFF are plugins (io/plugin.h): only their descriptors and sniffers
# are in the library; plugins/CMakeLists.txt builds the rest.
file(GLOB VOLIO_DICOM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/formats/dicom/*.cpp)
file(GLOB VOLIO_TIFF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/formats/tiff/*.cpp)
list(FILTER VOLIO_DICOM_SOURCES EXCLUDE REGEX "/dicom_format\\.cpp$")
list(FILTER VOLIO_TIFF_SOURCES EXCLUDE REGEX "/tiff_format\\.cpp$")
list(REMOVE_ITEM VOLIO_SOURCES ${VOLIO_DICOM_SOURCES} ${VOLIO_TIFF_SOURCES})
set(VOLIO_DICOM_SOURCES ${VOLIO_DICOM_SOURCES} PARENT_SCOPE)
set(VOLIO_TIFF_SOURCES ${VOLIO_TIFF_SOURCES} PARENT_SCOPE)

# A plugin must come from the same build as the program that loads it (its
# Reader/Writer objects cross as C++ objects): version, compiler, headers.
set(VOLIO_HEADER_TEXT "")
file(GLOB VOLIO_PUBLIC_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/include/volio/*.h)
foreach(h ${VOLIO_PUBLIC_HEADERS})
  file(READ ${h} text)
  string(APPEND VOLIO_HEADER_TEXT "${text}")
endforeach()
string(SHA256 VOLIO_HEADER_HASH "${VOLIO_HEADER_TEXT}")
string(SUBSTRING ${VOLIO_HEADER_HASH} 0 12 VOLIO_HEADER_HASH)
set(VOLIO_PLUGIN_BUILD_ID "volio ${PROJECT_VERSION} ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${VOLIO_HEADER_HASH}"
    CACHE INTERNAL "")

add_library(volio ${VOLIO_SOURCES})
add_library(volio::volio ALIAS volio)
target_include_directories(volio
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(BZip2 REQUIRED)  # Nrrd bzip2 encoding
target_link_libraries(volio PRIVATE ZLIB::ZLIB BZip2::BZip2 $<BUILD_INTERFACE:volio_warnings>)
# OpenImageIO, DCMTK and libtiff are plugins loaded on first use (io/plugin.h).
target_link_libraries(volio PRIVATE ${CMAKE_DL_LIBS})
target_include_directories(volio PRIVATE ${PROJECT_SOURCE_DIR}/plugins/oiio)
set_source_files_properties(src/io/plugin.cpp PROPERTIES COMPILE_DEFINITIONS
  "VOLIO_PLUGIN_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\";VOLIO_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/volio\";VOLIO_PLUGIN_BUILD_ID=\"${VOLIO_PLUGIN_BUILD_ID}\"")
target_compile_features(volio PUBLIC cxx_std_20)
set_target_properties(volio PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Internal headers (codecs, format internals) for tests, fuzzers and benchmarks.
add_library(volio_internal INTERFACE)
target_include_directories(volio_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(volio_internal INTERFACE volio ZLIB::ZLIB BZip2::BZip2)
find_package(TIFF REQUIRED)
target_link_libraries(volio_internal INTERFACE TIFF::TIFF)  # tests and benches write TIFF with libtiff

install(TARGETS volio EXPORT volioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/volio DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
