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
add_library(volio_render ${VOLIO_RENDER_SOURCES})
add_library(volio::render ALIAS volio_render)
set_target_properties(volio_render PROPERTIES EXPORT_NAME render POSITION_INDEPENDENT_CODE ON)
target_include_directories(volio_render
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(volio_render PUBLIC volio Threads::Threads PRIVATE OpenSSL::Crypto $<BUILD_INTERFACE:volio_warnings>)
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
