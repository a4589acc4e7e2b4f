# Each bench/*.cpp is one benchmark program (Google Benchmark); none runs in ./test.sh.
# Run them with ./bench/run.sh; results go to bench/RESULTS.md with the command.
find_package(benchmark CONFIG REQUIRED)
file(GLOB VOLIO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${VOLIO_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE volio_internal benchmark::benchmark volio_warnings)
  add_dependencies(${name} volio_plugins)
endforeach()
target_compile_definitions(io_bench PRIVATE VOLIO_CLI="$<TARGET_FILE:volio-cli>")
add_dependencies(io_bench volio-cli)
# The DICOM benchmark writes its series with DCMTK (JPEG-LS encoder included).
find_package(DCMTK CONFIG REQUIRED)
target_link_libraries(dicom_bench PRIVATE DCMTK::dcmdata DCMTK::dcmjpls)
# The series of bench/dicom_series.sh (a plain program).
target_link_libraries(dicom_series_gen PRIVATE DCMTK::dcmdata)

# The renderer against its reference, VolPack and the floor (bench/RESULTS.md).
target_sources(render_bench PRIVATE ${PROJECT_SOURCE_DIR}/converters/bitmap_font.cpp)
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR}/converters)
target_link_libraries(render_bench PRIVATE volio_render volpack PkgConfig::OIIO)

# The perspective shear-warp on Marschner-Lobb 128^3 (bench/RESULTS.md); a plain timing program.
target_link_libraries(persp_bench PRIVATE volio_render)

# Accuracy for any transfer function (issue 18): the sweep against the reference and VolPack.
target_link_libraries(tf_sweep PRIVATE volio_render volpack)

# The many-page TIFF stacks of bench/tiff_pages.sh (a plain program).
find_package(TIFF REQUIRED)
target_link_libraries(tiff_pages_gen PRIVATE TIFF::TIFF)
# The texture modes (issue 19): time against error beside the shear-warp; a plain timing program.
target_link_libraries(texture_bench PRIVATE volio_render)
