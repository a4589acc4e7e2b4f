# The fuzz targets, one row each: NAME SOURCE FORMAT. A target's seeds are
# corpus/NAME (crash reproducers go there too: scripts/fuzz.sh adds them), its
# dictionary dict/NAME.dict; FORMAT ("-": none) is the reader fuzz_format.cpp
# drives. `readers` (every reader on every input) takes all of corpus/ and
# samples/. Included by replay.cmake (any compiler) and CMakeLists.txt
# (libFuzzer, clang): a target added here is built and replayed by both.
set(VOLIO_FUZZ_TABLE
  rvf         fuzz_format.cpp   rvf
  avf         fuzz_format.cpp   avf
  xvf_binary  fuzz_format.cpp   xvf
  xvf_text    fuzz_format.cpp   xvf
  nrrd        fuzz_format.cpp   nrrd
  pnm         fuzz_format.cpp   pnm
  raw         fuzz_raw.cpp      -
  tiff        fuzz_format.cpp   tiff
  dicom       fuzz_dicom.cpp    -
  imagestack  fuzz_format.cpp   imagestack
  nifti       fuzz_format.cpp   nifti
  metaimage   fuzz_format.cpp   metaimage
  rle         fuzz_rle.cpp      -
  inflate     fuzz_inflate.cpp  -
  vtf         fuzz_vtf.cpp      -
  remote      fuzz_remote.cpp   -
  readers     fuzz_readers.cpp  -)

# The table as three lists, for `foreach(row IN ZIP_LISTS VOLIO_FUZZ_NAMES
# VOLIO_FUZZ_SOURCES VOLIO_FUZZ_FORMATS)` (row_0, row_1, row_2).
set(VOLIO_FUZZ_NAMES "")
set(VOLIO_FUZZ_SOURCES "")
set(VOLIO_FUZZ_FORMATS "")
list(LENGTH VOLIO_FUZZ_TABLE n)
math(EXPR last "${n} - 1")
foreach(i RANGE 0 ${last} 3)
  math(EXPR j "${i} + 1")
  math(EXPR k "${i} + 2")
  list(GET VOLIO_FUZZ_TABLE ${i} name)
  list(GET VOLIO_FUZZ_TABLE ${j} source)
  list(GET VOLIO_FUZZ_TABLE ${k} format)
  list(APPEND VOLIO_FUZZ_NAMES ${name})
  list(APPEND VOLIO_FUZZ_SOURCES ${source})
  list(APPEND VOLIO_FUZZ_FORMATS ${format})
endforeach()

# volio_fuzz_target(NAME SOURCE FORMAT EXE [SOURCES...]): the executable EXE
# of one row, its sources and definitions, without the libraries it links
# (those differ between the two builds; each links harness.cpp built once).
# A row's sources outside tests/fuzz (built into its executable): VOLIO_FUZZ_EXTRA_<NAME>.
set(VOLIO_FUZZ_EXTRA_remote ${PROJECT_SOURCE_DIR}/render/src/remote/protocol.cpp
                            ${PROJECT_SOURCE_DIR}/render/src/remote/image_codec.cpp)

function(volio_fuzz_target name source format exe)
  set(dir ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  add_executable(${exe} ${dir}/${source} ${VOLIO_FUZZ_EXTRA_${name}} ${ARGN})
  target_include_directories(${exe} PRIVATE ${dir} ${PROJECT_SOURCE_DIR}/libvolio/src
                             ${PROJECT_SOURCE_DIR}/render/src ${PROJECT_SOURCE_DIR}/render/include)
  if(NOT format STREQUAL "-")
    target_compile_definitions(${exe} PRIVATE VOLIO_FUZZ_FORMAT="${format}")
  endif()
endfunction()

# The folders a target's replay and runs start from.
function(volio_fuzz_seeds name out)
  set(dir ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  if(name STREQUAL "readers")
    set(${out} ${dir}/corpus ${PROJECT_SOURCE_DIR}/samples PARENT_SCOPE)
  else()
    set(${out} ${dir}/corpus/${name} PARENT_SCOPE)
  endif()
endfunction()
