# libFuzzer targets (VOLIO_BUILD_FUZZ=ON, clang only):
#   scripts/configure.sh fuzz build-fuzz
#   ninja -C build-fuzz fuzz_all        (or one: fuzz_nrrd)
# scripts/fuzz.sh builds and runs them (new inputs outside the tree, crashes
# minimised into the target's corpus).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VOLIO_BUILD_FUZZ needs clang (CC=clang CXX=clang++); "
                      "with other compilers use the fuzz_replay target of the test build")
endif()

set(VOLIO_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The library again, instrumented for coverage and sanitizers (the `volio`
# target itself stays as configured, since the CLI links it too).
file(GLOB_RECURSE VOLIO_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libvolio/src/*.cpp)
# Every format linked in (not loaded as plugins), so that all of it is instrumented.
list(FILTER VOLIO_FUZZ_LIB_SOURCES EXCLUDE REGEX "_plugin\\.cpp$")
add_library(volio_fuzz_lib STATIC ${VOLIO_FUZZ_LIB_SOURCES})
# OpenImageIO's glue, as objects every target links whole: nothing calls it by
# name (the image-stack reader looks its functions up in the program:
# io/plugin.cpp, and ENABLE_EXPORTS on the targets below).
add_library(volio_fuzz_oiio OBJECT ${PROJECT_SOURCE_DIR}/plugins/oiio/oiio_read.cpp
            ${PROJECT_SOURCE_DIR}/plugins/oiio/oiio_write.cpp)
target_compile_options(volio_fuzz_oiio PRIVATE ${VOLIO_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(volio_fuzz_oiio PRIVATE PkgConfig::OIIO volio_warnings)
target_include_directories(volio_fuzz_lib
  PUBLIC ${PROJECT_SOURCE_DIR}/libvolio/include
  PRIVATE ${PROJECT_SOURCE_DIR}/libvolio/src ${PROJECT_SOURCE_DIR}/plugins/oiio)
target_compile_options(volio_fuzz_lib PRIVATE ${VOLIO_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_compile_definitions(volio_fuzz_lib PRIVATE VOLIO_FORMATS_LINKED_IN)
find_package(BZip2 REQUIRED)  # the Nrrd bzip2 encoding
target_link_libraries(volio_fuzz_lib PUBLIC ZLIB::ZLIB BZip2::BZip2 PkgConfig::OIIO ${CMAKE_DL_LIBS} PRIVATE volio_warnings)
find_package(TIFF REQUIRED)
target_link_libraries(volio_fuzz_lib PUBLIC TIFF::TIFF PkgConfig::LIBDEFLATE)
find_package(DCMTK CONFIG REQUIRED)
find_path(VOLIO_OPENJPEG_INCLUDE_DIR openjpeg.h PATH_SUFFIXES openjpeg-2.5 REQUIRED)
find_library(VOLIO_OPENJPEG_LIBRARY openjp2 REQUIRED)
target_include_directories(volio_fuzz_lib SYSTEM PRIVATE ${VOLIO_OPENJPEG_INCLUDE_DIR})
# The DICOM reader's compiled-in dictionary (plugins/CMakeLists.txt makes it).
target_include_directories(volio_fuzz_lib PRIVATE ${PROJECT_BINARY_DIR}/plugins/dicom_dictionary)
add_dependencies(volio_fuzz_lib volio_dicom_dictionary)
target_link_libraries(volio_fuzz_lib PUBLIC DCMTK::dcmdata DCMTK::dcmimgle DCMTK::dcmimage DCMTK::dcmjpeg
                      DCMTK::dcmjpls ${VOLIO_OPENJPEG_LIBRARY})

# One libFuzzer executable per row of targets.cmake (fuzz_NAME), and a list of
# them with their seeds and dictionaries for scripts/fuzz.sh and test.sh.
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
add_library(volio_fuzz_harness STATIC harness.cpp)
target_compile_options(volio_fuzz_harness PRIVATE ${VOLIO_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(volio_fuzz_harness PUBLIC volio_fuzz_lib PRIVATE volio_warnings)
set(manifest "")
foreach(row IN ZIP_LISTS VOLIO_FUZZ_NAMES VOLIO_FUZZ_SOURCES VOLIO_FUZZ_FORMATS)
  set(name ${row_0})
  volio_fuzz_target(${name} ${row_1} ${row_2} fuzz_${name})
  target_compile_options(fuzz_${name} PRIVATE ${VOLIO_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE volio_fuzz_harness volio_warnings)
  target_sources(fuzz_${name} PRIVATE $<TARGET_OBJECTS:volio_fuzz_oiio>)
  set_target_properties(fuzz_${name} PROPERTIES ENABLE_EXPORTS ON)
  volio_fuzz_seeds(${name} seeds)
  list(JOIN seeds " " seeds)
  set(dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict)
  if(NOT EXISTS ${dict})
    set(dict -)
  endif()
  string(APPEND manifest "fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${dict} ${seeds}\n")
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/fuzz_targets.txt "${manifest}")
add_custom_target(fuzz_all)
foreach(name IN LISTS VOLIO_FUZZ_NAMES)
  add_dependencies(fuzz_all fuzz_${name})
endforeach()
