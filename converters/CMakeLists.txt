file(GLOB VOLIO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(volio-cli ${VOLIO_CLI_SOURCES})
set_target_properties(volio-cli PROPERTIES OUTPUT_NAME volio)
target_link_libraries(volio-cli PRIVATE volio volio_render ${CMAKE_DL_LIBS} volio_warnings)
install(TARGETS volio-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_compile_definitions(volio-cli PRIVATE VOLIO_VERSION="${PROJECT_VERSION}")

# PNG, TIFF and EXR output (thumb, render) goes through the OpenImageIO plugin
# (plugins/), loaded only when an image is written.
add_dependencies(volio-cli volio_plugins)
target_link_libraries(volio-cli PRIVATE volio_internal)
target_include_directories(volio-cli PRIVATE ${PROJECT_SOURCE_DIR}/plugins/oiio)
