# Always built (any compiler): the fuzz target linked with a plain main() that
# replays the seed corpus, the samples and any reproducers. Included from
# tests/CMakeLists.txt; the libFuzzer build itself is tests/fuzz/CMakeLists.txt.
add_executable(fuzz_replay
  ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fuzz_readers.cpp)
target_link_libraries(fuzz_replay PRIVATE volio volio_warnings)
add_dependencies(fuzz_replay volio_plugins)
add_test(NAME fuzz_replay_corpus
         COMMAND fuzz_replay ${CMAKE_CURRENT_LIST_DIR}/corpus ${PROJECT_SOURCE_DIR}/samples)
set_tests_properties(fuzz_replay_corpus PROPERTIES TIMEOUT 300)

add_executable(fuzz_codecs_replay
  ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fuzz_codecs.cpp)
target_link_libraries(fuzz_codecs_replay PRIVATE volio_internal volio_warnings)
add_test(NAME fuzz_codecs_replay_corpus
         COMMAND fuzz_codecs_replay ${CMAKE_CURRENT_LIST_DIR}/corpus_codecs)
set_tests_properties(fuzz_codecs_replay_corpus PROPERTIES TIMEOUT 300)
# The shared Virvo corpus too, when it is there (valid files of every format).
# Not in the sanitizer build: there every reader forced onto each of its 30 MB
# took three minutes, and the conformance suites decode the same files under
# the sanitizers anyway.
if(DEFINED VOLIO_CORPUS_DIR AND IS_DIRECTORY "${VOLIO_CORPUS_DIR}" AND NOT VOLIO_SANITIZE)
  add_test(NAME fuzz_replay_shared_corpus COMMAND fuzz_replay ${VOLIO_CORPUS_DIR})
  set_tests_properties(fuzz_replay_shared_corpus PROPERTIES TIMEOUT 300)
endif()

# The DICOM fuzz target over its seeds (files made with dcmtk's dump2dcm, dcmcrle, dcmcjpls).
add_executable(fuzz_dicom_replay
  ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fuzz_dicom.cpp)
target_link_libraries(fuzz_dicom_replay PRIVATE volio volio_warnings)
add_dependencies(fuzz_dicom_replay volio_plugins)
add_test(NAME fuzz_dicom_replay_corpus
         COMMAND fuzz_dicom_replay ${CMAKE_CURRENT_LIST_DIR}/corpus/dicom)
set_tests_properties(fuzz_dicom_replay_corpus PROPERTIES TIMEOUT 300)

# DICOM, TIFF and image stacks are read through the build tree's plugins.
get_property(VOLIO_REPLAY_TESTS DIRECTORY PROPERTY TESTS)
foreach(t ${VOLIO_REPLAY_TESTS})
  if(t MATCHES "^fuzz_")
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
                 "VOLIO_PLUGIN_DIR=${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/volio")
  endif()
endforeach()
