# The preview renderer (spec/render.md): every mode behind volio::render::Renderer.
find_package(Threads REQUIRED)
# src/ by concern: common/ (camera, field, tables, pool, memory, warp, cut face),
# shearwarp/, reference/, and beside them the mode table (modes.cpp) and the
# Renderer; a new mode is a folder of its own (spec/render.md "Adding a mode").
file(GLOB_RECURSE VOLIO_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# remote/: the protocol and the client are the library's (RemoteRenderer); the
# server's root half is volio_render_server below, for server/ and the tests.
list(FILTER VOLIO_RENDER_SOURCES EXCLUDE REGEX "/remote/server[^/]*\\.cpp$")
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # HMAC-SHA256 of the remote renderer's authentication
# src/texture/gl/ is the GL plugin (below), never part of the library.
file(GLOB VOLIO_GL_PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/texture/gl/*.cpp)
list(REMOVE_ITEM VOLIO_RENDER_SOURCES ${VOLIO_GL_PLUGIN_SOURCES})
add_library(volio_render ${VOLIO_RENDER_SOURCES})
add_library(volio::render ALIAS volio_render)
set_target_properties(volio_render PROPERTIES EXPORT_NAME render POSITION_INDEPENDENT_CODE ON)
target_include_directories(volio_render
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(volio_render PUBLIC volio Threads::Threads PRIVATE OpenSSL::Crypto $<BUILD_INTERFACE:volio_warnings>)
# The texture modes: GLM for the camera's matrices (header-only); the plugin
# loader of libvolio (io/plugin.h) opens libvolio-gl.so.
find_package(glm CONFIG REQUIRED)
target_link_libraries(volio_render PRIVATE $<BUILD_INTERFACE:glm::glm>)
target_include_directories(volio_render PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/libvolio/src>)
target_compile_features(volio_render PUBLIC cxx_std_20)
# The renderer never reads errno or the floating-point exception flags: without
# them the compiler may inline sqrt and turn float selects into vector code
# (the per-frame opacity tables, render/src/shearwarp/slice_stacks.cpp). Results are the
# same bits; this is not -ffast-math.
target_compile_options(volio_render PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math>)

install(TARGETS volio_render EXPORT volioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/volio DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Internal headers (slice stacks, tables) for the tests.
add_library(volio_render_internal INTERFACE)
target_include_directories(volio_render_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(volio_render_internal INTERFACE volio_render)

# The root's half of volio-render-server (src/remote/server.cpp): MPI-free, so
# the tests serve through it in one process; server/ adds the MPI ranks.
add_library(volio_render_server STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/remote/server.cpp)
target_link_libraries(volio_render_server PUBLIC volio_render_internal volio_internal OpenSSL::Crypto
                      PRIVATE volio_warnings)
target_compile_options(volio_render_server PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math>)
# libvolio-gl.so, the GL plugin (src/texture/gl_plugin.h): OSMesa alone (never
# libGL beside it; shared/reference/toolchain.md), loaded by the texture modes
# on first use and built where the other plugins are. Without OSMesa (or in
# the libFuzzer build) it is not built: the texture modes then report GL
# rendering unavailable.
option(VOLIO_BUILD_GL_PLUGIN "Build the GL plugin (OSMesa) for the texture modes" ON)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
if(VOLIO_BUILD_GL_PLUGIN AND OSMESA_FOUND AND NOT VOLIO_BUILD_FUZZ)
  add_library(volio-gl MODULE ${VOLIO_GL_PLUGIN_SOURCES})
  set_target_properties(volio-gl PROPERTIES PREFIX "lib" OUTPUT_NAME volio-gl
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/volio
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(volio-gl PRIVATE PkgConfig::OSMESA volio_warnings)
  target_link_options(volio-gl PRIVATE -Wl,--no-undefined)
  install(TARGETS volio-gl LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/volio)
  add_dependencies(volio_plugins volio-gl)
  set(VOLIO_HAVE_GL_PLUGIN ON CACHE INTERNAL "")
else()
  set(VOLIO_HAVE_GL_PLUGIN OFF CACHE INTERNAL "")
endif()
