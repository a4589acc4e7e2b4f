file(GLOB VOLIO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(volio-cli ${VOLIO_CLI_SOURCES})
set_target_properties(volio-cli PROPERTIES OUTPUT_NAME volio)
target_link_libraries(volio-cli PRIVATE volio volio_render ${CMAKE_DL_LIBS} volio_warnings)
install(TARGETS volio-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_compile_definitions(volio-cli PRIVATE VOLIO_VERSION="${PROJECT_VERSION}")

# PNG output (thumb, render, sheets) through libpng, linked: it loads in well
# under a millisecond. TIFF and EXR images go through the OpenImageIO plugin
# (plugins/), loaded only when one is written.
find_package(PNG REQUIRED)
target_link_libraries(volio-cli PRIVATE PNG::PNG)
add_dependencies(volio-cli volio_plugins)
target_link_libraries(volio-cli PRIVATE volio_internal)
target_include_directories(volio-cli PRIVATE ${PROJECT_SOURCE_DIR}/plugins/oiio)

# The file manager: a freedesktop thumbnailer entry (volio thumb %i -o %o
# --size %s) and MIME types for the formats the system has none for.
install(FILES desktop/volio.thumbnailer DESTINATION ${CMAKE_INSTALL_DATADIR}/thumbnailers)
install(FILES desktop/volio-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages RENAME volio.xml)
