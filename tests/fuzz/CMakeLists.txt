# libFuzzer targets (VOLIO_BUILD_FUZZ=ON, clang only):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DVOLIO_BUILD_FUZZ=ON \
#       -DVOLIO_BUILD_TESTS=OFF -DVOLIO_BUILD_BENCH=OFF
#   ninja -C build-fuzz fuzz_readers
#   mkdir -p /tmp/fuzz-work   # new inputs go to the FIRST folder: keep it out of git
#   ./build-fuzz/tests/fuzz/fuzz_readers -max_total_time=60 /tmp/fuzz-work tests/fuzz/corpus samples
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VOLIO_BUILD_FUZZ needs clang (CC=clang CXX=clang++); "
                      "with other compilers use the fuzz_replay target of the test build")
endif()

set(VOLIO_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

# The library again, instrumented for coverage and sanitizers (the `volio`
# target itself stays as configured, since the CLI links it too).
file(GLOB_RECURSE VOLIO_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libvolio/src/*.cpp)
# Every format linked in (not loaded as plugins), so that all of it is instrumented.
list(FILTER VOLIO_FUZZ_LIB_SOURCES EXCLUDE REGEX "_plugin\\.cpp$")
add_library(volio_fuzz_lib STATIC ${VOLIO_FUZZ_LIB_SOURCES})
target_include_directories(volio_fuzz_lib
  PUBLIC ${PROJECT_SOURCE_DIR}/libvolio/include
  PRIVATE ${PROJECT_SOURCE_DIR}/libvolio/src ${PROJECT_SOURCE_DIR}/plugins/oiio)
target_compile_options(volio_fuzz_lib PRIVATE ${VOLIO_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_compile_definitions(volio_fuzz_lib PRIVATE VOLIO_FORMATS_LINKED_IN)
find_package(BZip2 REQUIRED)  # the Nrrd bzip2 encoding
target_link_libraries(volio_fuzz_lib PUBLIC ZLIB::ZLIB BZip2::BZip2 ${CMAKE_DL_LIBS} PRIVATE volio_warnings)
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

# fuzz_readers: every reader through the registry; fuzz_codecs: RLE, zlib and
# the transfer-function text parsers; fuzz_dicom: the DICOM reader with its options.
foreach(target fuzz_readers fuzz_codecs fuzz_dicom)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE ${VOLIO_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/libvolio/src)
  target_link_libraries(${target} PRIVATE volio_fuzz_lib volio_warnings)
endforeach()
