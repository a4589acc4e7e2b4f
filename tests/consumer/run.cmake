# ctest driver: install the build tree into a scratch prefix, then configure,
# build and run the consumer project against it (CMake package and pkg-config).
set(prefix "${WORK}/prefix")
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD}" --prefix "${prefix}"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
file(GLOB_RECURSE pcfiles "${prefix}/volio.pc")
get_filename_component(pcdir "${pcfiles}" DIRECTORY)
set(ENV{PKG_CONFIG_PATH} "${pcdir}")
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SRC}" -B "${WORK}/build" -G Ninja
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer configure failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK}/build" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer build failed: ${rc}")
endif()
# The TIFF round trip goes through the installed plugin (libvolio-tiff.so).
file(GLOB_RECURSE tiff_plugin "${prefix}/libvolio-tiff.so")
if(NOT tiff_plugin)
  message(FATAL_ERROR "the TIFF plugin was not installed")
endif()
get_filename_component(plugindir "${tiff_plugin}" DIRECTORY)
set(ENV{VOLIO_PLUGIN_DIR} "${plugindir}")
foreach(exe consumer consumer_pc)
  foreach(ext rvf tif)
    execute_process(COMMAND "${WORK}/build/${exe}" "${WORK}/out_${exe}.${ext}"
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(rc OR NOT out MATCHES "consumer ok")
      message(FATAL_ERROR "${exe} .${ext} failed: ${rc} ${out} ${err}")
    endif()
  endforeach()
endforeach()
message(STATUS "installed package works (CMake config and pkg-config)")
