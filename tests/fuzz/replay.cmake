# Built by any compiler: every fuzz target of targets.cmake linked with a
# plain main() that replays its seeds and reproducers (fuzz_replay_NAME); the
# libFuzzer build itself is tests/fuzz/CMakeLists.txt. Not in the sanitizer
# tree: test.sh's libFuzzer pass replays the same seeds under ASan+UBSan
# before it fuzzes.
if(VOLIO_SANITIZE)
  return()
endif()
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)
add_library(volio_fuzz_replay_harness STATIC ${CMAKE_CURRENT_LIST_DIR}/harness.cpp)
target_link_libraries(volio_fuzz_replay_harness PUBLIC volio_internal PRIVATE volio_warnings)
foreach(row IN ZIP_LISTS VOLIO_FUZZ_NAMES VOLIO_FUZZ_SOURCES VOLIO_FUZZ_FORMATS)
  set(name ${row_0})
  volio_fuzz_target(${name} ${row_1} ${row_2} fuzz_${name}_replay ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp)
  target_link_libraries(fuzz_${name}_replay PRIVATE volio_fuzz_replay_harness volio_warnings)
  add_dependencies(fuzz_${name}_replay volio_plugins)
  volio_fuzz_seeds(${name} seeds)
  add_test(NAME fuzz_replay_${name} COMMAND fuzz_${name}_replay ${seeds})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300)
endforeach()

# The shared Virvo corpus too, when it is there (valid files of every format).
if(DEFINED VOLIO_CORPUS_DIR AND IS_DIRECTORY "${VOLIO_CORPUS_DIR}")
  add_test(NAME fuzz_replay_shared_corpus COMMAND fuzz_readers_replay ${VOLIO_CORPUS_DIR})
  set_tests_properties(fuzz_replay_shared_corpus PROPERTIES TIMEOUT 300)
endif()

# DICOM, TIFF and image stacks are read through the build tree's plugins.
get_property(VOLIO_REPLAY_TESTS DIRECTORY PROPERTY TESTS)
foreach(t ${VOLIO_REPLAY_TESTS})
  if(t MATCHES "^fuzz_")
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
                 "VOLIO_PLUGIN_DIR=${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/volio")
  endif()
endforeach()
